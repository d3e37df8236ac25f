"""One scenario run, as data flows: scenario → network → SUMO (+ controller) → passes → outputs.

SUMO steps with its native Parquet FCD output on while the controller commands the plugin trucks
and logs their flags; then :class:`~hvsumo.passes.RunPasses` turns the FCD and the log, chunk by
chunk, into the trace, the point-source stream, the map and the per-vehicle statistics. After the
passes (also after an interruption: Ctrl-C, SIGTERM stop the stepping, and the passes run over
what SUMO had written) the map, summary and figures are written whole.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from hvsumo import __version__
from hvsumo.allocator import release_free_memory, return_large_blocks
from hvsumo.control_log import ControlLogReader, ids_path
from hvsumo.errors import InputError
from hvsumo.fcd import fcd_options
from hvsumo.figure_process import FigureProcess
from hvsumo.files import check_writable, write_json, write_table
from hvsumo.interrupts import stop_on_signals
from hvsumo.layout import NetworkLayout
from hvsumo.network import network_for_profile
from hvsumo.profile import GradeProfile, noise_profiles
from hvsumo.scenario import OutputSpec, Scenario
from hvsumo.simulation import sumo_command, write_demand
from hvsumo.stepping import StepChild, StepJob, Stepped, step_sumo
from hvsumo.sumo_install import sumo_version

if TYPE_CHECKING:
    import pandas as pd

    from hvsumo.passes import RunPasses
    from hvsumo.trace import TraceWriter

#: FCD rows per pass chunk (an eighth of it with bands): bounds the passes' memory.
PASS_CHUNK_ROWS = 50_000
#: The paper's figures: drawn into ``sumo/`` (Figure 1 while SUMO steps, Figures 2-3 once their
#: reference trucks have left the road, during the passes), then moved beside the rest.
FIGURE_1, FIGURE_2, FIGURE_3 = ("fig1_levels_vs_speed.png", "fig2_grade_speed.png",
                                "fig3_contributions.png")
#: SUMO's FCD and the controller's log, in ``sumo/`` while the run reads them.
FCD_FILE, CONTROL_LOG_FILE = "fcd.parquet", "control.log"
#: The passes' glibc mmap threshold [bytes] and how often their heaps' free pages go back to the
#: OS [chunks] (:mod:`hvsumo.allocator`): the mixed hour's passes took 4.8 s with 1 MiB and a
#: trim after every chunk, 4.3 s with these, 4.2 s with neither (the fastest of 4 rounds each,
#: the same FCD), and the day's peak memory stays bounded (README, Performance).
PASSES_MMAP_THRESHOLD_BYTES = 16 << 20
TRIM_EVERY_CHUNKS = 8
#: Truck modes of a run: plugin-driven, or left to SUMO's car-following (speed-limit model).
TRUCK_MODES = ("plugin", "sumo")


@dataclass(frozen=True)
class RunResult:
    """What a run wrote: the output folder, the summary and the per-vehicle statistics."""

    out_dir: Path
    summary: dict
    vehicles: pd.DataFrame
    point_source_map: pd.DataFrame
    reference_trucks: dict[str, pd.DataFrame]


def resolve_network(scenario: Scenario, cache_dir: Path | None = None) -> Path:
    """The scenario's .net.xml: as given, or built from its profile (cached)."""
    if scenario.network is not None:
        return scenario.network
    cache = cache_dir or Path.home() / ".cache" / "hvsumo" / "networks"
    return network_for_profile(scenario.profile, cache, lanes=scenario.lanes,
                               speed_limit=scenario.speed_limit_kmh / 3.6,
                               two_way=scenario.two_way)


def scenario_profile(scenario: Scenario, layout: NetworkLayout) -> GradeProfile:
    """The grade profile of the scenario (its file, or the network's own elevations)."""
    if scenario.profile is not None:
        return GradeProfile.from_csv(scenario.profile)
    return layout.grade_profile()


def run_metadata(scenario: Scenario, trucks: str) -> dict[str, str]:
    """What every output records about the run that made it."""
    return {
        "scenario_file": str(scenario.path), "scenario": scenario.text,
        "scenario_sha256": hashlib.sha256(scenario.text.encode()).hexdigest(),
        "seed": str(scenario.seed), "trucks": trucks,
        "hvsumo_version": __version__, "sumo_version": sumo_version(),
    }


def run_scenario(scenario: Scenario, out_dir: str | Path, trucks: str = "plugin",
                 gui: bool = False, progress: bool | None = None,
                 cache_dir: Path | None = None) -> RunResult:
    """Run *scenario* in SUMO and write its outputs into *out_dir*.

    Parameters
    ----------
    scenario : Scenario
    out_dir : path
        Output folder (made if missing).
    trucks : {"plugin", "sumo"}
        "plugin": trucks follow the full-throttle equation of motion; "sumo": SUMO's own
        car-following drives them (slope ignored: the speed-limit model).
    gui : bool
        Run sumo-gui through traci.
    progress : bool or None
        Progress bar (None: only on a terminal; it appears after 2 s).
    """
    if trucks not in TRUCK_MODES:
        raise InputError(f"--trucks: expected one of {', '.join(TRUCK_MODES)}, got {trucks!r}")
    out = Path(out_dir)
    check_writable(out)
    try:
        # SUMO's stepping process starts now: its imports while this one prepares the run
        with contextlib.nullcontext() if gui else StepChild(out / "sumo") as step_child:
            return _run(scenario, out, trucks, gui, progress, cache_dir, step_child)
    finally:  # read by the passes, or left by a stop or an error: not outputs
        for path in (out / "sumo" / FCD_FILE, out / "sumo" / CONTROL_LOG_FILE,
                     ids_path(out / "sumo" / CONTROL_LOG_FILE),
                     *(out / "sumo" / name for name in (FIGURE_1, FIGURE_2, FIGURE_3))):
            path.unlink(missing_ok=True)


def _run(scenario: Scenario, out: Path, trucks: str, gui: bool, progress: bool | None,
         cache_dir: Path | None, step_child: StepChild | None) -> RunResult:
    """:func:`run_scenario` once its stepping process has started (None for the GUI)."""
    net = resolve_network(scenario, cache_dir)
    layout = NetworkLayout.from_net(net)
    sumo_dir = out / "sumo"
    routes = write_demand(scenario, dict(layout.routes), sumo_dir / "routes.rou.xml",
                          trucks_by_sumo=trucks == "sumo")
    spec = scenario.output
    metadata = run_metadata(scenario, trucks)
    fcd_path, log_path = sumo_dir / FCD_FILE, sumo_dir / CONTROL_LOG_FILE
    for stale in (fcd_path, log_path, ids_path(log_path)):
        stale.unlink(missing_ok=True)

    receivers = None
    if scenario.receivers:  # placed (and checked) before SUMO runs; pandas only for them
        from hvsumo.receivers import ReceiverPass

        receivers = ReceiverPass(scenario.receivers, scenario.propagation, layout,
                                 scenario.step_s, (*scenario.trucks, *scenario.cars),
                                 scenario.trucks, scenario.start_clock_s, str(scenario.path))
    job = StepJob(
        command=sumo_command(scenario, net, routes, sumo_dir / "sumo.log", gui)
        + fcd_options(fcd_path),
        route_edges=layout.route_edges, heavy_vehicle_lanes=scenario.heavy_vehicle_lanes,
        source=str(scenario.path), trucks=dict(scenario.trucks) if trucks == "plugin" else None,
        step_s=scenario.step_s, ballistic=scenario.step_method == "ballistic",
        descent_speed=(scenario.heavy_descent_speed_kmh or math.inf) / 3.6,
        duration_s=scenario.duration_s, log_path=log_path, progress=progress, gui=gui)

    with (stop_on_signals() as stop,
          FigureProcess(sumo_dir) if spec.figures else contextlib.nullcontext() as figures):
        if figures is not None:  # Figure 1 needs nothing of the run: drawn while SUMO steps
            figures.submit(draw_figure_1, sumo_dir / FIGURE_1, scenario, metadata)
        started = time.perf_counter()
        # while SUMO steps, this process imports what the passes and the outputs need
        warm_up = threading.Thread(target=_import_outputs, args=(scenario, receivers),
                                   name="hvsumo imports", daemon=True)
        warm_up.start()
        # libsumo steps in a child process, whose memory (SUMO's FCD writer) is freed before
        # the passes; sumo-gui runs in its own process already (traci)
        stepped = step_sumo(job, stop) if gui else step_child.run(job, stop)
        sumo_s = time.perf_counter() - started
        warm_up.join()
        import pyarrow.compute as pc
        from threadpoolctl import threadpool_limits

        from hvsumo.fcd import read_fcd
        from hvsumo.passes import EngineBrakeNoise, RunPasses
        from hvsumo.trace import POINT_SOURCE_COLUMNS, TraceWriter

        return_large_blocks(PASSES_MMAP_THRESHOLD_BYTES)  # large blocks back to the OS
        partial = stepped.partial
        paper_figures = False  # Figures 2-3 handed to the figures' process during the passes
        try:
            # one BLAS thread: the passes' matrix products are small, and OpenBLAS's second
            # thread spins on the core that writes the Parquet files (the mixed hour's passes:
            # 3.0 s with two, 2.7 s with one)
            with (threadpool_limits(limits=1, user_api="blas"),
                  TraceWriter(out / spec.trace, metadata) as trace,
                  TraceWriter(out / spec.point_sources, metadata,
                              columns=POINT_SOURCE_COLUMNS) as sources,
                  _receiver_stream(out, metadata, receivers) as receiver_stream):
                passes = RunPasses(scenario.trucks, trucks == "plugin", layout, scenario.step_s,
                                   spec, trace, sources, (*scenario.trucks, *scenario.cars),
                                   scenario.emission, EngineBrakeNoise(
                                       scenario.engine_brake_share,
                                       scenario.engine_brake_delta_db, scenario.seed),
                                   receivers, receiver_stream)
                log = ControlLogReader(log_path)
                chunks = read_fcd(fcd_path, PASS_CHUNK_ROWS // (8 if spec.bands else 1)) \
                    if fcd_path.exists() else ()
                for k, chunk in enumerate(chunks, 1):
                    # a first stop during the passes ends them here; after a stop of the
                    # stepping they run over what SUMO wrote (a second stop interrupts them)
                    if stop.is_set() and not stepped.partial:
                        partial = True
                        break
                    last = round(pc.max(chunk.column("timestep_time")).as_py()
                                 / scenario.step_s)
                    passes.add(chunk, log.until(last), log.ids)
                    if figures is not None and not paper_figures and passes.references_done():
                        # their trucks have left: drawn while the passes go on
                        _submit_paper_figures(figures, sumo_dir, scenario, layout, passes,
                                              metadata)
                        paper_figures = True
                    if k % TRIM_EVERY_CHUNKS == 0:
                        release_free_memory()  # the chunks' pages, not a heap that grows
                if partial:
                    for stream in (trace, sources, receiver_stream):
                        if stream is not None:
                            stream.close(partial=True)
        except KeyboardInterrupt:  # a second stop: the streams closed as partial on the way out
            partial = True
        outputs = _write_outputs(out, scenario, net, layout, trucks, metadata, stepped, passes,
                                 trace, sources, partial, started, sumo_s, figures,
                                 paper_figures)
    if partial:
        raise KeyboardInterrupt
    return outputs


def _import_outputs(scenario: Scenario, receivers) -> None:
    """Import the modules of the passes and of the run's outputs (a thread, while SUMO steps
    in its own process: the imports cost about a second that is then not waited for)."""
    import pyarrow.parquet  # noqa: F401

    import hvsumo.passes  # noqa: F401  (pandas)

    if _writes_geopackage(scenario.output, receivers is not None):
        import geopandas  # noqa: F401  (imported by hvsumo.gis where used)
    if receivers is not None:
        import hvsumo.cortn_estimate  # noqa: F401


def _writes_geopackage(spec: OutputSpec, with_receivers: bool) -> bool:
    """Whether the run writes ``run.gpkg``: as ``[output] geopackage`` says, by default only
    with receivers."""
    return spec.geopackage or (spec.geopackage is None and with_receivers)


def _write_outputs(out: Path, scenario: Scenario, net: Path, layout: NetworkLayout, trucks: str,
                   metadata: dict[str, str], stepped: Stepped, passes: RunPasses,
                   trace: TraceWriter, sources: TraceWriter, partial: bool, started: float,
                   sumo_s: float, figures: FigureProcess | None = None,
                   paper_figures: bool = False) -> RunResult:
    """The tables, figures and summary of a run (each written whole, then renamed); the run's
    figures are drawn in *figures* (:class:`~hvsumo.figure_process.FigureProcess`) meanwhile
    (Figures 2-3 already handed to it during the passes if *paper_figures*)."""
    spec = scenario.output
    heavy_types = set(scenario.trucks)
    wall = time.perf_counter() - started
    vehicles = passes.stats.frame()
    map_df = passes.point_source_map()
    reference_trucks = passes.reference_trucks()
    summary = {
        "status": "partial" if partial else "complete",
        "scenario": {"name": scenario.name, "file": str(scenario.path),
                     "sha256": metadata["scenario_sha256"], "text": scenario.text},
        "seed": scenario.seed, "trucks": trucks,
        "start_time": f"{int(scenario.start_clock_s // 3600):02d}:"
                      f"{int(scenario.start_clock_s % 3600 // 60):02d}",
        "versions": {"hvsumo": __version__, "sumo": metadata["sumo_version"]},
        "network": str(net), "step_s": scenario.step_s, "steps": stepped.steps,
        "simulated_s": stepped.steps * scenario.step_s, "wall_s": round(wall, 3),
        "wall_sumo_s": round(sumo_s - stepped.control_s, 3),
        "wall_control_s": round(stepped.control_s, 3), "wall_passes_s": round(wall - sumo_s, 3),
        "trace_rows": trace.rows_written, "point_source_rows": sources.rows_written,
        "collisions": int(stepped.collisions), "teleports": int(stepped.teleports),
        # a run ends when its last vehicle has left; duration_s is a cap
        "ended": "stopped" if partial else (
            "duration_s cap" if stepped.left_in_network else "all vehicles left"),
        "vehicles_left_at_cap": int(stepped.left_in_network) if not partial else 0,
        "vehicles": {"seen": len(vehicles), "heavy": int(vehicles.vehicle_type.isin(
            heavy_types).sum()) if len(vehicles) else 0,
            "stalled": vehicles.vehicle_id[vehicles.stalled].tolist() if len(vehicles) else []},
        "outputs": {"trace": spec.trace, "point_sources": spec.point_sources,
                    "point_source_map": "point_source_map.csv", "vehicles": "vehicles.csv"},
    }
    drawing = spec.figures and not partial
    profile = scenario_profile(scenario, layout) if passes.receivers is not None else None
    if drawing:  # drawn in the figures' process while the tables are written here
        if not paper_figures:
            _submit_paper_figures(figures, out / "sumo", scenario, layout, passes, metadata)
        figures.submit(write_map_figures, out, scenario, map_df, metadata,
                       passes.descent_reference)
    write_table(out / "vehicles.csv", vehicles, metadata)
    write_table(out / "point_source_map.csv", map_df, metadata)
    receivers = events = None
    if passes.receivers is not None:
        from hvsumo.cortn_estimate import cortn_at_receivers

        receivers = passes.receivers.metrics().merge(cortn_at_receivers(
            scenario, layout, profile, passes.receivers.sites), on="name")
        events = passes.receivers.events()
        write_table(out / "receivers.csv", receivers, metadata)
        write_table(out / "receiver_hours.csv", passes.receivers.hours(), metadata)
        write_table(out / "receiver_events.csv", events, metadata)
        summary["outputs"].update(receivers="receivers.csv", receiver_hours="receiver_hours.csv",
                                  receiver_events="receiver_events.csv",
                                  receiver_levels="receiver_levels.parquet")
    if _writes_geopackage(spec, receivers is not None):
        from hvsumo.gis import write_geopackage  # geopandas: only for the runs that write it

        write_geopackage(out / "run.gpkg", receivers, map_df, layout, net)
        summary["outputs"]["geopackage"] = "run.gpkg"
    if drawing:
        if receivers is not None:
            figures.submit(write_receiver_figures, out, scenario, receivers, events, metadata)
        # Figure 1's path, Figures 2-3 (in sumo/), the maps' and the receivers' figures
        _, paper, *others = figures.result()
        for name in (FIGURE_1, *paper):
            os.replace(out / "sumo" / name, out / name)
        summary["figures"] = [FIGURE_1, *paper, *sum(others, [])]
    write_json(out / "summary.json", summary)
    return RunResult(out, summary, vehicles, map_df, reference_trucks)


@contextlib.contextmanager
def _receiver_stream(out: Path, metadata: dict[str, str], receivers):
    """The stream of the receivers' step levels (None without receivers)."""
    if receivers is None:
        yield None
        return
    from hvsumo.trace import TraceWriter

    with TraceWriter(out / "receiver_levels.parquet", metadata,
                     columns=receivers.level_columns) as stream:
        yield stream


#: Time-history figures drawn at most (one per receiver off the receiver lines; with none, the
#: loudest receiver's).
MAX_HISTORY_FIGURES = 8


def _receiver_series(path: Path, names: list[str]) -> pd.DataFrame:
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


def write_receiver_figures(out: Path, scenario: Scenario, receivers: pd.DataFrame,
                           events: pd.DataFrame, metadata: dict[str, str]) -> list:
    """The receivers' time histories (:data:`MAX_HISTORY_FIGURES`) and, with receiver lines,
    their level against distance, CoRTN's L10 beside it."""

    from hvsumo import plots

    written = []
    alone = receivers[receivers.line == ""]
    chosen = (alone if len(alone) else receivers.nlargest(1, "LAeq_dBA")).name.tolist()
    levels = _receiver_series(out / "receiver_levels.parquet", chosen[:MAX_HISTORY_FIGURES])
    for name in chosen[:MAX_HISTORY_FIGURES]:
        written.append(plots.figure_receiver_history(
            out / f"receiver_{name}.png", levels, events, name,
            title=f"{scenario.name}: {name}", metadata=metadata))
    if (receivers.line != "").any():
        cortn = "cortn_LA10_18h_dBA" if receivers.cortn_LA10_18h_dBA.notna().all() \
            else "cortn_LA10_1h_dBA"
        written.append(plots.figure_level_against_distance(
            out / "receiver_lines.png", receivers.assign(cortn_LA10_dBA=receivers[cortn]),
            title=scenario.name, metadata=metadata))
    return [p.name for p in written]


def draw_figure_1(path: Path, scenario: Scenario, metadata: dict[str, str]) -> Path:
    """The paper's Figure 1 (levels against speed) for the scenario's first truck type's axles
    (9 without trucks)."""
    from hvsumo import plots

    first_type = next(iter(scenario.trucks), None)
    axles = scenario.trucks[first_type].axles if first_type else 9
    return plots.figure_levels_vs_speed(path, axles, metadata=metadata)


def _submit_paper_figures(figures: FigureProcess, directory: Path, scenario: Scenario,
                          layout: NetworkLayout, passes: RunPasses,
                          metadata: dict[str, str]) -> None:
    """Have *figures* draw Figures 2-3 of the run's reference trucks into *directory*."""
    reference_trucks = passes.reference_trucks()
    profile = scenario_profile(scenario, layout) if reference_trucks else None
    figures.submit(write_paper_figures, directory, scenario, profile, reference_trucks,
                   metadata)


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
    analytic = noise_profiles(specs, profile, v0)  # all types solved together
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
