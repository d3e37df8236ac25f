"""The figures of a run, drawn in the figures' process (:mod:`hvsumo.run.figure_process`): the
paper's Figures 1-3, the point-source map and the descent, the receivers' figures.

Each function here is a job for :meth:`FigureProcess.submit
<hvsumo.run.figure_process.FigureProcess.submit>`: module-level, picklable arguments, returning the
names (or path) of what it drew.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from hvsumo.profile import GradeProfile, noise_profiles
from hvsumo.scenario import Scenario

if TYPE_CHECKING:
    import pandas as pd

#: The paper's figures: drawn into ``sumo/`` (Figure 1 while SUMO steps, Figures 2-3 after the
#: passes, or during them once the trucks they show have left: :mod:`hvsumo.run.figure_jobs`),
#: then moved beside the rest.
FIGURE_1, FIGURE_2, FIGURE_3 = ("fig1_levels_vs_speed.png", "fig2_grade_speed.png",
                                "fig3_contributions.png")


#: Time-history figures drawn at most (one per receiver off the receiver lines; with none, the
#: loudest receiver's).
MAX_HISTORY_FIGURES = 8


def receiver_series(path: Path, names: list[str]) -> pd.DataFrame:
    """The step levels of the receivers *names*, read batch by batch (a day of every receiver's
    steps is not held at once)."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    columns = ["time_s", "receiver", "LAeq_dBA", "heavy_LAeq_dBA", "engine_LAeq_dBA"]
    wanted = pa.array(names, pa.string())
    parts = [batch.filter(pc.is_in(batch.column("receiver"), value_set=wanted))
             for batch in pq.ParquetFile(path).iter_batches(batch_size=65536, columns=columns)]
    table = pa.Table.from_batches(parts) if parts else pa.table({c: [] for c in columns})
    return table.to_pandas()


def history_receivers(receivers: pd.DataFrame) -> list[str]:
    """The receivers whose time histories are drawn: those off the receiver lines (at most
    :data:`MAX_HISTORY_FIGURES`), with none the loudest receiver."""
    alone = receivers[receivers.line == ""]
    chosen = alone if len(alone) else receivers.nlargest(1, "LAeq_dBA")
    return chosen.name.tolist()[:MAX_HISTORY_FIGURES]


def write_receiver_histories(out: Path, scenario: Scenario, names: list[str],
                             events: pd.DataFrame, metadata: dict[str, str],
                             note: str) -> list:
    """The time histories of the receivers *names* (``receiver_<name>.png``), their step
    levels read from ``receiver_levels.parquet``; *note* what the propagation models."""
    from hvsumo import plots

    levels = receiver_series(out / "receiver_levels.parquet", names)
    return [plots.figure_receiver_history(
        out / f"receiver_{name}.png", levels, events, name,
        title=f"{scenario.name}: {name}", metadata=metadata, note=note).name
        for name in names]


def write_receiver_lines(out: Path, scenario: Scenario, receivers: pd.DataFrame,
                         metadata: dict[str, str], note: str, barriers=()) -> list:
    """The receiver lines' level against distance (``receiver_lines.png``), CoRTN's L10
    beside it, the *barriers* across the lines (:func:`hvsumo.run.site.barriers_on_lines`)."""
    from hvsumo import plots

    cortn = "cortn_LA10_18h_dBA" if receivers.cortn_LA10_18h_dBA.notna().all() \
        else "cortn_LA10_1h_dBA"
    return [plots.figure_level_against_distance(
        out / "receiver_lines.png", receivers.assign(cortn_LA10_dBA=receivers[cortn]),
        title=scenario.name, metadata=metadata, note=note, barriers=barriers).name]


def draw_figure_1(directory: Path, scenario: Scenario, metadata: dict[str, str]) -> list:
    """The paper's Figure 1 (levels against speed, :data:`FIGURE_1` in *directory*) for the
    scenario's first truck type's axles (9 without trucks)."""
    from hvsumo import plots

    first_type = next(iter(scenario.trucks), None)
    axles = scenario.trucks[first_type].axles if first_type else 9
    return [plots.figure_levels_vs_speed(directory / FIGURE_1, axles, metadata=metadata).name]


def write_paper_figures(directory: Path, scenario: Scenario, profile: GradeProfile | None,
                        reference_trucks: dict[str, pd.DataFrame],
                        metadata: dict[str, str]) -> list:
    """The paper's Figures 2-3 (:data:`FIGURE_2`, :data:`FIGURE_3`) in *directory*, from the
    reference trucks' point sources (each PNG carrying the run's *metadata*): the climbs of
    every truck type against the analytic ones on *profile*, and the first type's rolling and
    engine levels; none without trucks."""
    from hvsumo import plots

    if not reference_trucks:
        return []
    specs = [scenario.trucks[type_id] for type_id in reference_trucks]
    v0 = [min(df.speed_kmh.iloc[0] if len(df) else spec.max_speed_kmh, 200) / 3.6
          for spec, df in zip(specs, reference_trucks.values(), strict=True)]
    analytic = noise_profiles(specs, profile, v0, emission=scenario.emission)  # solved together
    runs = {}
    for (type_id, df), solved in zip(reference_trucks.items(), analytic, strict=True):
        runs[f"{type_id}: analytic"] = solved
        runs[f"{type_id}: SUMO ({df.vehicle_id.iloc[0]})"] = df.rename(
            columns={"source_m": "chainage_m"})
    plots.figure_grade_speed(directory / FIGURE_2, runs, metadata=metadata)
    type_id, df = next(iter(reference_trucks.items()))
    plots.figure_contributions(
        directory / FIGURE_3, df,
        title=f"{scenario.name}: {df.vehicle_id.iloc[0]} ({scenario.trucks[type_id].name})",
        metadata=metadata)
    return [FIGURE_2, FIGURE_3]


def route_figure_names(type_id: str, first: bool) -> tuple[str, str]:
    """Figures 2-3 of one truck type on a network that is not one road: the first type's are
    :data:`FIGURE_2` and :data:`FIGURE_3`, another's carry its vType id
    (``fig2_grade_speed_<type>.png``: its own route)."""
    if first:
        return FIGURE_2, FIGURE_3
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in type_id)
    return tuple(name.replace(".png", f"_{safe}.png") for name in (FIGURE_2, FIGURE_3))


def write_route_figures(directory: Path, scenario: Scenario, type_id: str, trace: pd.DataFrame,
                        crossed: pd.DataFrame, metadata: dict[str, str], first: bool) -> list:
    """Figures 2-3 of one truck type on a network that is not one road, in *directory*: its
    first vehicle along its own route (x: the distance along its route,
    :func:`~hvsumo.run.routes.distance_along_route`; names by :func:`route_figure_names`).
    Figure 2: the grade and the speed it drove, beside the analytic full-throttle speed on the
    grade profile of its route (its front's z, :func:`~hvsumo.run.routes.route_profile`: what
    the truck could do with no traffic, lights or speed limit other than its own max speed);
    Figure 3: its rolling, engine and total levels at each point source it crossed
    (*crossed*)."""
    from hvsumo import plots
    from hvsumo.run.routes import route_profile

    label = "Distance along its route [m]"
    spec, vid = scenario.trucks[type_id], trace.vehicle_id.iloc[0]
    fig2, fig3 = route_figure_names(type_id, first)
    route = (f"{vid}'s route ({trace.route_m.iloc[-1]:,.0f} m: "
             f"{trace.edge.iloc[0]} to {trace.edge.iloc[-1]})")
    runs = {}
    profile = route_profile(trace.route_m.to_numpy(), trace.z_m.to_numpy(), f"{vid}'s route")
    if profile is not None:
        v0 = min(float(trace.speed_kmh.iloc[0]), spec.max_speed_kmh) / 3.6
        solved = noise_profiles([spec], profile, [v0], emission=scenario.emission)[0]
        runs[f"{type_id}: analytic full throttle"] = solved
    runs[f"{type_id}: SUMO ({vid})"] = trace.rename(columns={"route_m": "chainage_m"})
    plots.figure_grade_speed(directory / fig2, runs,
                             title=f"{scenario.name}: grade and speed along {route}",
                             xlabel=label, metadata=metadata)
    plots.figure_contributions(
        directory / fig3, crossed.drop(columns="pos_m").rename(
            columns={"route_m": "chainage_m"}),
        title=f"{scenario.name}: {vid} ({spec.name}) along its route", xlabel=label,
        metadata=metadata)
    return [fig2, fig3]


#: The emission map on the plan of a network that is not one road.
NETWORK_MAP = "network_map.png"


def write_network_map_figure(out: Path, scenario: Scenario, map_df: pd.DataFrame,
                             lines: list, metadata: dict[str, str]) -> list:
    """The emission map on the network's plan (:data:`NETWORK_MAP`, a network that is not one
    road): every lane element coloured by its L_W'eq per metre and heavy share; none without
    rows."""
    from hvsumo import plots

    if not len(map_df):
        return []
    return [plots.figure_network_map(out / NETWORK_MAP, map_df, lines,
                                     title=f"{scenario.name}: emission map",
                                     metadata=metadata).name]


def write_map_figures(out: Path, scenario: Scenario, map_df: pd.DataFrame,
                      metadata: dict[str, str], descent: pd.DataFrame | None = None) -> list:
    """The point-source map of the stream (northbound, where driven) and, with a descent, its
    first heavy vehicle's levels down it."""
    from hvsumo import plots

    written = []
    if len(map_df):
        north = map_df[map_df.direction == "north"]
        written.append(plots.figure_point_source_map(out / "point_source_map.png",
                                                     north if len(north) else map_df,
                                                     metadata=metadata))
    if descent is not None and len(descent) > 1:
        written.append(plots.figure_descent(
            out / "fig_descent.png", descent,
            title=f"{scenario.name}: {descent.vehicle_id.iloc[0]} down the descent",
            metadata=metadata))
    return [p.name for p in written]


def write_noise_map_figures(out: Path, scenario: Scenario, maps: list, roads: list,
                            receivers, metadata: dict[str, str], barriers=(),
                            buildings=()) -> list:
    """A noise map per grid and period: *maps* holds per grid (name, xs, ys, {metric: image}),
    the images as :func:`hvsumo.run.noise_maps.raster` without its flip (row i at ys[i]);
    *roads* the roads' centre lines, *receivers* (n, 2) their x, y [m] or None, *barriers*
    their tops and *buildings* their footprints. Written as ``noise_map_<grid>_<metric>.png``."""
    from hvsumo import plots

    written = []
    for name, xs, ys, images in maps:
        for metric, image in images.items():
            unit = "dB" if metric.startswith("L") and not metric.startswith("LAeq") else "dB(A)"
            written.append(plots.figure_noise_map(
                out / f"noise_map_{name}_{metric}.png", xs, ys, image, roads, receivers,
                barriers, buildings, label=f"{metric} [{unit}]",
                title=f"{scenario.name}: grid {name}", metadata=metadata).name)
    return written
