"""Levels at the receivers (sound pressure, ISO 9613-2 propagation).

* :func:`figure_receiver_history` — a receiver's step levels with the heavy-vehicle pass-bys;
* :func:`figure_level_against_distance` — LAeq, LA10, LAmax against offset along receiver lines.

Both state the propagation assumptions (:data:`~hvsumo.plots.panels.PROPAGATION_NOTE`) under
their axes.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from hvsumo.errors import InputError, near_match
from hvsumo.plots.layout import (
    COLORS,
    RUN_COLORS,
    new_figure,
    outside_legend,
    require,
    save,
    sort_by,
    style_axes,
)
from hvsumo.plots.panels import PROPAGATION_NOTE, footnote

_SPL_STEP_LABEL = "Sound pressure level $L_{Aeq,\\mathrm{step}}$ [dB(A)]"
_SPL_LABEL = "Sound pressure level [dB(A)]"
#: Step levels at or below this are the floor (0 dB(A): no vehicle within reach, plus at most a
#: 3 dB façade correction) and are drawn as gaps [dB(A)].
_QUIET_DBA = 3.0
#: A time series longer than twice this is drawn as the minimum and maximum of each of this many
#: time buckets (about two per pixel column of the axes at :data:`DPI`).
_HISTORY_BUCKETS = 1500
#: Category, marker, colour and legend text of the pass-by events of a receiver's history.
_EVENT_STYLES = (
    ("rolling", "o", COLORS["rolling"], "rolling-dominated (engine share ≤ 50 %)"),
    ("engine", "^", COLORS["engine"], "engine-dominated (engine share > 50 %)"),
    ("engine_brake", "X", COLORS["engine_brake"], "loud engine brake worked"),
)
#: Line style and marker of each metric in :func:`figure_level_against_distance`.
_METRIC_STYLES = (
    ("LAeq_dBA", "-", "o", "$L_{Aeq}$"),
    ("LA10_dBA", "-.", "s", "$L_{A10}$"),
    ("LAmax_dBA", ":", "^", "$L_{Amax}$"),
    ("cortn_LA10_dBA", "--", None, "$L_{A10}$, CoRTN estimate"),
)


def _flags(values: pd.Series) -> np.ndarray:
    """Booleans from a column of booleans, 0/1 or "true"/"false" labels (missing: False)."""
    if values.dtype == bool:
        return values.to_numpy()
    if pd.api.types.is_numeric_dtype(values):
        return values.fillna(0).to_numpy(float) != 0
    return values.astype(str).str.strip().str.lower().isin(("true", "1", "yes")).to_numpy()


def _decimate(t: np.ndarray, y: np.ndarray,
              buckets: int = _HISTORY_BUCKETS) -> tuple[np.ndarray, np.ndarray]:
    """*t*, *y* (sorted by *t*) thinned to the minimum and maximum of each of (at most)
    *buckets* runs of equal numbers of points, in time order; NaN (gaps) kept where a whole run
    is NaN.

    The line drawn through them covers the same pixels as the full series at figure resolution.
    Series of at most ``2 * buckets`` points are returned as they are.
    """
    n = len(t)
    if n <= 2 * buckets:
        return t, y
    size = -(-n // buckets)
    buckets = -(-n // size)  # no bucket of padding only
    pad = size * buckets - n
    tt = np.concatenate([t, np.full(pad, t[-1])]).reshape(buckets, size)
    yy = np.concatenate([y, np.full(pad, np.nan)]).reshape(buckets, size)
    i_min = np.argmin(np.where(np.isnan(yy), np.inf, yy), axis=1)
    i_max = np.argmax(np.where(np.isnan(yy), -np.inf, yy), axis=1)
    first, second = np.minimum(i_min, i_max), np.maximum(i_min, i_max)
    rows = np.arange(buckets)
    t_out = np.column_stack([tt[rows, first], tt[rows, second]]).ravel()
    y_out = np.column_stack([yy[rows, first], yy[rows, second]]).ravel()
    return t_out, y_out


def _time_axis(span_s: float) -> tuple[float, str]:
    """(seconds per unit, x label): minutes for spans up to 3 h, else hours."""
    if span_s <= 3 * 3600.0:
        return 60.0, "Simulation time [min]"
    return 3600.0, "Simulation time [h]"


def figure_receiver_history(path: str | Path, levels: pd.DataFrame, events: pd.DataFrame,
                            receiver: str, title: str | None = None,
        *, metadata: Mapping[str, str] | None = None, note: str = PROPAGATION_NOTE) -> Path:
    """A receiver's time history with the heavy-vehicle pass-bys marked.

    Draws the total step level L_Aeq,step at *receiver* as a black line, the heavy vehicles'
    part lighter (brown) and the engines' part thin (red), and marks each heavy-vehicle pass-by
    event at (time of its maximum, L_Amax): rolling-dominated events (engine share ≤ 50 %) as
    blue circles, engine-dominated ones (> 50 %) as red triangles, events during which a loud
    engine brake worked (whatever the share) as purple crosses; the legend gives the count of
    each. Time is in minutes for spans up to 3 h, else in hours (the x label says which). What
    the propagation models (*note*, default :data:`PROPAGATION_NOTE`) is stated under the axes.

    Levels at the floor (≤ 3 dB(A): no vehicle within reach) are drawn as gaps. A series of more
    than 3000 steps (a day at 0.5 s is 172 800) is decimated for speed: the minimum and maximum
    of each of 1500 equal runs of steps (about two per pixel column), so every peak and trough
    still shows; the markers are never thinned.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG to write.
    levels : pandas.DataFrame
        Step levels at one or more receivers (:file:`receiver_levels.parquet`): ``time_s`` [s],
        ``receiver`` (name), ``LAeq_dBA`` (the step's total), ``heavy_LAeq_dBA`` (the heavy
        vehicles' part) [dB(A)] and optionally ``engine_LAeq_dBA`` (the engines' part) [dB(A)];
        other columns (``<type>_LAeq_dBA``) are ignored. Only the rows of *receiver* are drawn.
    events : pandas.DataFrame
        Heavy-vehicle pass-by events (may be empty): ``receiver``, ``vehicle_id``,
        ``vehicle_type``, ``time_s`` (time of the event's maximum) [s], ``LAmax_dBA`` and
        ``SEL_dBA`` [dB(A)], ``engine_share`` (the engines' share of the event's energy) [-,
        0-1], ``engine_brake`` (bool: a loud engine brake worked during the event). Only the
        events of *receiver* are marked.
    receiver : str
        Name of the receiver to draw.
    title : str, optional
        First title line; default names the receiver. The number of pass-bys is added below.

    Returns
    -------
    pathlib.Path
        *path*.

    Raises
    ------
    InputError
        (a :class:`ValueError`) if a column is missing, *levels* is empty or *receiver* is not
        in it (the message names the receivers available).
    """
    name = "figure_receiver_history"
    require(levels, ("time_s", "receiver", "LAeq_dBA", "heavy_LAeq_dBA"), f"{name}, levels")
    require(events, ("receiver", "vehicle_id", "vehicle_type", "time_s", "LAmax_dBA",
                      "SEL_dBA", "engine_share", "engine_brake"), f"{name}, events",
             allow_empty=True)
    receiver = str(receiver)
    names = levels["receiver"].astype(str)
    if not names.eq(receiver).any():
        available = sorted(names.unique())
        shown = ", ".join(available[:30]) + (f", … ({len(available)} in all)"
                                             if len(available) > 30 else "")
        raise InputError(f"{name}: receiver {receiver!r} not in the levels; have {shown}"
                         f"{near_match(receiver, available)}")
    lv = sort_by(levels[names.eq(receiver).to_numpy()], "time_s")
    ev = events[events["receiver"].astype(str).eq(receiver).to_numpy()]
    t = lv["time_s"].to_numpy(float)
    t_ev = ev["time_s"].to_numpy(float)
    t_all = np.concatenate([t, t_ev])
    span = float(np.nanmax(t_all) - np.nanmin(t_all))
    unit, xlabel = _time_axis(span)

    fig, (ax,) = new_figure(size=(10.0, 5.0))
    parts = [("LAeq_dBA", COLORS["total"], 1.0, 1.0, 2.2, "total $L_{Aeq,\\mathrm{step}}$"),
             ("heavy_LAeq_dBA", COLORS["heavy"], 1.2, 0.6, 2.1, "heavy vehicles' part")]
    if "engine_LAeq_dBA" in lv.columns:
        parts.append(("engine_LAeq_dBA", COLORS["engine"], 0.7, 0.6, 2.0, "engines' part"))
    for column, color, width, alpha, z, label in parts:
        y = lv[column].to_numpy(float)
        y = np.where(y > _QUIET_DBA, y, np.nan)
        tx, yx = _decimate(t / unit, y)
        ax.plot(tx, yx, color=color, linewidth=width, alpha=alpha, label=label, zorder=z)

    brake = _flags(ev["engine_brake"])
    engine = ev["engine_share"].to_numpy(float) > 0.5
    category = np.where(brake, "engine_brake", np.where(engine, "engine", "rolling"))
    lmax = ev["LAmax_dBA"].to_numpy(float)
    for key, marker, color, text in _EVENT_STYLES:
        sel = category == key
        ax.scatter(t_ev[sel] / unit, lmax[sel], marker=marker, s=36, color=color,
                   edgecolor="black", linewidth=0.4, zorder=3, gid=f"passby_{key}",
                   label=f"{text}: {int(sel.sum()):,}")
    if len(t_all) > 1 and span > 0:
        ax.set_xlim(float(np.nanmin(t_all)) / unit, float(np.nanmax(t_all)) / unit)
    total = lv["LAeq_dBA"].to_numpy(float)
    total = total[np.isfinite(total) & (total > _QUIET_DBA)]
    if total.size:  # the parts far below the total run out of the bottom
        ax.set_ylim(bottom=max(0.0, float(np.percentile(total, 1)) - 15.0))
    n = len(ev)
    summary = (f"{n:,} heavy-vehicle pass-by{'s' if n != 1 else ''}, "
               f"{int(engine[~brake].sum()):,} engine-dominated, {int(brake.sum()):,} with a "
               "loud engine brake")
    heading = title or f"Receiver {receiver}: step levels and heavy-vehicle pass-bys"
    style_axes(ax, xlabel, _SPL_STEP_LABEL, f"{heading}\n{summary}", legend_loc="outside")
    footnote(ax, note)
    return save(fig, path, metadata)


def figure_level_against_distance(path: str | Path, receivers: pd.DataFrame,
                                  title: str | None = None,
        *, metadata: Mapping[str, str] | None = None, note: str = PROPAGATION_NOTE,
        barriers=()) -> Path:
    """Level against lateral offset from the road along each receiver line.

    One panel: per receiver line (one colour each), L_Aeq (solid, circles), L_A10 (dash-dot,
    squares) and L_Amax (dotted, triangles) against the signed lateral offset, so both sides
    of the road show, and CoRTN's L_A10 estimate (dashed, no markers) where given. The road's
    centre line (offset 0) and the barriers across each line are marked; receivers not on a
    line are left out. What the propagation models (*note*) is stated under the axes.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG to write.
    receivers : pandas.DataFrame
        One row per receiver (:file:`receivers.csv`): ``name``, ``line`` (the receiver line's
        name; NaN or empty for receivers not on a line), ``offset_m`` (signed lateral offset
        from the northbound centre line, positive to the left of northbound travel) [m],
        ``LAeq_dBA``, ``LA10_dBA``, ``LAmax_dBA`` [dB(A)] and optionally ``cortn_LA10_dBA``
        (CoRTN's L_A10 estimate) [dB(A)].
    title : str, optional
        First title line; the numbers of lines and receivers are added below.
    note : str
        What the propagation models, stated under the axes (default :data:`PROPAGATION_NOTE`).
    barriers : sequence of (line, offset_m, name, height_m)
        Barriers where they cross a receiver line (:func:`hvsumo.run.site.barriers_on_lines`):
        each drawn as a thick vertical bar at its offset in its line's colour, named with its
        height.

    Returns
    -------
    pathlib.Path
        *path*.

    Raises
    ------
    InputError
        (a :class:`ValueError`) if a column is missing or no receiver is on a line.
    """
    name = "figure_level_against_distance"
    require(receivers, ("name", "line", "offset_m", "LAeq_dBA", "LA10_dBA", "LAmax_dBA"), name)
    line = receivers["line"]
    on_line = (line.notna() & line.astype(str).str.strip().ne("")).to_numpy()
    if not on_line.any():
        raise InputError(f"{name}: no receiver lines: the line column is empty for every "
                         f"receiver ({', '.join(receivers['name'].astype(str))})")
    df = receivers[on_line].assign(line=line[on_line].astype(str).str.strip())
    metrics = [m for m in _METRIC_STYLES if m[0] in df.columns]

    fig, (ax,) = new_figure(size=(8.0, 5.5))
    ax.axvline(0.0, color="0.5", linewidth=0.8, zorder=0)
    ax.annotate("road centre line", (0.0, 0.99), xycoords=("data", "axes fraction"),
                xytext=(3, 0), textcoords="offset points", ha="left", va="top",
                fontsize="x-small", color="0.4")
    handles, labels = [], []
    groups = list(df.groupby("line", sort=False))
    for i, (line_name, group) in enumerate(groups):
        group = sort_by(group, "offset_m")
        color = RUN_COLORS[i % len(RUN_COLORS)]
        x = group["offset_m"].to_numpy(float)
        for column, dash, marker, _ in metrics:
            y = group[column].to_numpy(float)
            if not np.isfinite(y).any():
                continue
            ax.plot(x, y, color=color, linestyle=dash, marker=marker, markersize=4,
                    linewidth=1.2 if marker is None else 1.6, gid=f"{line_name}:{column}")
        handles.append(Line2D([], [], color=color, linewidth=2.5))
        labels.append(f"line {line_name} ({len(group)} receivers)")
        for line, offset, wall, height in barriers:
            if line != line_name:
                continue
            ax.axvline(offset, color=color, linewidth=4, alpha=0.35, zorder=0,
                       gid=f"barrier:{wall}")
            ax.annotate(f"{wall} ({height:.3g} m)", (offset, 0.01 + 0.05 * i),
                        xycoords=("data", "axes fraction"), xytext=(4, 0),
                        textcoords="offset points", ha="left", va="bottom",
                        fontsize="x-small", color=color)
    for column, dash, marker, text in metrics:
        if np.isfinite(df[column].to_numpy(float)).any():
            handles.append(Line2D([], [], color="0.25", linestyle=dash, marker=marker,
                                  markersize=4, linewidth=1.4))
            labels.append(text)
    summary = (f"{len(groups)} receiver line{'s' if len(groups) != 1 else ''}, "
               f"{len(df)} receivers")
    style_axes(ax, "Lateral offset from the northbound centre line [m] (+: left of northbound)",
               _SPL_LABEL, f"{title or 'Levels against distance from the road'}\n{summary}",
               legend=False)
    outside_legend(fig, handles, labels)
    footnote(ax, note)
    return save(fig, path, metadata)
