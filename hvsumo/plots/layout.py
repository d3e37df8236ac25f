"""The frame every figure shares: its canvas, axes styling, legend, titles and saving.

A figure is a :class:`~matplotlib.figure.Figure` on a
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg` (:func:`new_figure`; no pyplot, so it
works headless and in worker processes), its axes styled alike (:func:`style_axes`, one legend
below the axes by :func:`outside_legend`), its titles wrapped to fit the figure
(:func:`fit_titles`), written as PNG atomically with the run's metadata in its text chunks
(:func:`save`). Also the colours of the quantities and runs, the axis labels several figures
share, and the checks of a figure's tables (:func:`require`, :func:`distance_column`).
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

from hvsumo.errors import InputError, require_columns
from hvsumo.files import atomic_path

#: Resolution of the written PNGs [dots per inch].
DPI = 150
#: zlib level of the PNGs: 1 instead of Pillow's 6 (the same pixels; a figure is written in
#: 0.17-0.26 s instead of 0.30-0.37 s, and its file is about 10 % larger)
PNG_COMPRESS_LEVEL = 1

#: One colour per quantity, the same in every figure.
COLORS = {
    "rolling": "tab:blue",
    "engine": "tab:red",
    "total": "black",
    "grade": "tab:green",
    "max": "tab:orange",
    "heavy": "tab:brown",
    "engine_shade": "tab:red",
    "difference_shade": "tab:orange",
    "engine_brake": "tab:purple",
}
#: Colours of the runs of one figure (no green: that is the grade's).
RUN_COLORS = ("tab:blue", "tab:orange", "tab:purple", "tab:red", "tab:brown", "tab:pink",
              "tab:gray", "tab:olive", "tab:cyan")

LWA_LABEL = "Sound power level $L_{WA}$ [dB(A) re 1 pW]"
DISTANCE_LABEL = "Distance along the road [m]"

#: Space kept free between a title and the figure's left and right edges [inches].
_TITLE_MARGIN_IN = 0.05
#: Titles are not wrapped narrower than this [characters].
_MIN_TITLE_CHARS = 12
#: How far the constrained layout may move an axes' centre from the centre of its grid column:
#: half the difference of its left and right decorations (tick labels and axis label on the
#: left, about 0.8 in, against nearly none on the right) [inches].
_MAX_AXES_SHIFT_IN = 0.5


def new_figure(nrows: int = 1, ncols: int = 1, *, size: tuple[float, float] = (8.0, 4.5),
            height_ratios: Sequence[float] | None = None,
            sharex: bool = True) -> tuple[Figure, np.ndarray]:
    """A new figure on an Agg canvas with a grid of axes (always returned as a flat array)."""
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False,
                        gridspec_kw={"height_ratios": height_ratios} if height_ratios else None)
    return fig, axes.ravel()


def style_axes(ax: Axes, xlabel: str | None = None, ylabel: str | None = None,
               title: str | None = None, legend: bool = True, legend_loc: str = "best") -> None:
    """Labels, a light grid and (if anything is labelled) a legend for *ax*.

    *legend_loc* is a matplotlib location, or ``"outside"`` for a legend of *ax*'s entries
    below the whole figure (for panels whose lines fill the axes).
    """
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, color="0.85", linewidth=0.6)
    ax.set_axisbelow(True)
    handles, labels = ax.get_legend_handles_labels()
    if not (legend and handles):
        return
    if legend_loc == "outside":
        outside_legend(ax.get_figure(), handles, labels)
    else:
        ax.legend(loc=legend_loc, fontsize="small", framealpha=0.9)


def outside_legend(fig: Figure, handles: Sequence, labels: Sequence[str]) -> None:
    """One legend of *handles*, *labels* below all axes of *fig*, three entries a row.

    If *fig* has such a legend already, the new entries are added to it (labels it has are not
    repeated): two legends in the same place would print over each other.
    """
    handles, labels = list(handles), list(labels)
    for old in list(fig.legends):
        old_labels = [t.get_text() for t in old.texts]
        new = [(h, s) for h, s in zip(handles, labels, strict=True) if s not in old_labels]
        handles = [*old.legend_handles, *(h for h, _ in new)]
        labels = [*old_labels, *(s for _, s in new)]
        old.remove()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(3, len(handles)),
               fontsize="small", frameon=False)


def _title_room(fig: Figure) -> list[tuple[Text, float]]:
    """Each non-empty title of *fig* with the width it may take [px]: twice the distance from
    where it is centred to the nearer edge of the figure, less the margins. A suptitle is
    centred at its own x; an axes' title over its axes, which the layout keeps within
    :data:`_MAX_AXES_SHIFT_IN` of its grid column's centre."""
    width, dpi = fig.bbox.width, fig.dpi
    room = []
    for text in fig.texts:
        if text.get_text():
            x = text.get_position()[0]
            room.append((text, 2 * min(x, 1 - x) * width - 2 * _TITLE_MARGIN_IN * dpi))
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        if not ax.title.get_text() or spec is None:
            continue
        columns = spec.get_gridspec().ncols
        x = (spec.colspan.start + spec.colspan.stop) / 2 / columns
        room.append((ax.title, 2 * (min(x, 1 - x) * width
                                    - (_MAX_AXES_SHIFT_IN + _TITLE_MARGIN_IN) * dpi)))
    return room


def _wrap_to_fit(text: Text, available: float, renderer: RendererBase) -> None:
    """Wrap *text* (a centred title) to lines at most *available* [px] wide, keeping its line
    breaks. A line too wide is broken after its first ": " if both parts fit (titles are mostly
    "<scenario>: <what>"), else at word boundaries onto as few lines as fit, as even in length
    as those lines allow (no word left alone)."""
    lines = text.get_text().split("\n")

    def width(s: str) -> float:
        text.set_text(s)
        return text.get_window_extent(renderer).width

    def fit(line: str) -> str:
        if width(line) <= available:
            return line
        head, colon, tail = line.partition(": ")
        if colon and tail and max(width(head + ":"), width(tail)) <= available:
            return f"{head}:\n{tail}"
        chars = len(line) - 1
        while chars > _MIN_TITLE_CHARS and width(_fill(line, chars)) > available:
            chars -= 1
        n_lines = _fill(line, chars).count("\n")
        while chars > _MIN_TITLE_CHARS and _fill(line, chars - 1).count("\n") == n_lines:
            chars -= 1  # the same number of lines, shorter: evener
        return _fill(line, chars)

    text.set_text("\n".join([fit(line) for line in lines]))


def _fill(line: str, chars: int) -> str:
    """*line* wrapped at word boundaries to lines of at most *chars* characters."""
    return textwrap.fill(line, chars, break_long_words=False)


def fit_titles(fig: Figure) -> None:
    """Wrap every title of *fig* that could run past the figure's left or right edge.

    Where a title sits is known exactly only after the layout, which costs as much as drawing
    the figure; so each title's room is bounded from where its axes' grid column puts it
    (:func:`_title_room`), and only its own text is measured. The layout at saving then makes
    room for the extra lines.
    """
    renderer = fig.canvas.get_renderer()
    for text, available in _title_room(fig):
        if text.get_window_extent(renderer).width > available:
            _wrap_to_fit(text, available, renderer)


def save(fig: Figure, path: str | Path, metadata: Mapping[str, str] | None = None) -> Path:
    """Write *fig* as PNG to *path* atomically and return the path; *metadata* (the run's seed,
    scenario, versions) goes into the PNG's text chunks. Titles too wide for the figure are
    wrapped first (:func:`fit_titles`)."""
    path = Path(path)
    fit_titles(fig)
    engine = fig.get_layout_engine()
    if engine is not None:
        # the layout once, without a draw, then none: savefig would draw the figure twice (a
        # draw without rendering to lay it out, then the draw that renders); the same pixels
        engine.execute(fig)
        fig.set_layout_engine(None)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, format="png", metadata=dict(metadata or {}),
                    pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    return path


def require(df: pd.DataFrame, columns: Iterable[str], figure: str, *,
             allow_empty: bool = False) -> None:
    """:func:`~hvsumo.errors.require_columns`, a figure's tables non-empty by default."""
    require_columns(df, columns, figure, allow_empty=allow_empty)


def distance_column(df: pd.DataFrame, figure: str) -> str:
    """``source_m`` if present, else ``chainage_m``."""
    for name in ("source_m", "chainage_m"):
        if name in df.columns:
            return name
    raise InputError(f"{figure}: missing a distance column; expected source_m or chainage_m, "
                     f"have {', '.join(map(str, df.columns)) or 'none'}")


def sort_by(df: pd.DataFrame, column: str) -> pd.DataFrame:
    return df.sort_values(column, kind="stable").reset_index(drop=True)
