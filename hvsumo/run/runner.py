"""One scenario run, as data flows: scenario → network → SUMO (+ controller) → passes → outputs.

SUMO steps with its native Parquet FCD output on while the controller commands the plugin trucks
and logs their flags; then :class:`~hvsumo.run.passes.RunPasses` turns the FCD and the log, chunk by
chunk, into the record of vehicle-steps and feeds it to the run's sinks
(:class:`~hvsumo.run.sinks.RunSinks`: the trace, the point-source stream, the map, the per-vehicle
statistics, the reference trucks, the receivers). After the passes (also after an interruption:
Ctrl-C, SIGTERM stop the stepping, and the passes run over what SUMO had written) the tables,
summary and figures are written whole.
:class:`RunContext` is what every part of a run shares.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import math
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hvsumo import __version__
from hvsumo.allocator import release_free_memory, return_large_blocks
from hvsumo.errors import InputError
from hvsumo.files import check_writable, write_json, write_table
from hvsumo.interrupts import stop_on_signals
from hvsumo.processes import yield_to_sumo
from hvsumo.profile import GradeProfile
from hvsumo.run.early_references import EarlyReferences, watch_references
from hvsumo.run.figure_jobs import EARLY_DIR, RunFigures
from hvsumo.run.figure_process import FIGURE_WORKERS, FigureProcess
from hvsumo.run.figures import (
    FIGURE_1,
    FIGURE_2,
    FIGURE_3,
    history_receivers,
    write_map_figures,
    write_network_map_figure,
    write_receiver_histories,
    write_receiver_lines,
)
from hvsumo.scenario import OutputSpec, Scenario
from hvsumo.sumo.control_log import ControlLogReader, ids_path
from hvsumo.sumo.fcd import fcd_options
from hvsumo.sumo.install import sumo_version
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.network import network_for_profile
from hvsumo.sumo.simulation import sumo_command, write_demand
from hvsumo.sumo.stepping import StepChild, StepJob, Stepped, step_sumo
from hvsumo.sumo_inputs import VehicleTypes, read_vtypes, resolve_vehicle_types

if TYPE_CHECKING:
    import pandas as pd

    from hvsumo.run.receivers import ReceiverPass
    from hvsumo.run.sinks import RunSinks
    from hvsumo.run.vehicle_steps import FcdDecoder

#: FCD rows per pass chunk (an eighth of it with bands): bounds the passes' memory.
PASS_CHUNK_ROWS = 50_000
#: SUMO's FCD and the controller's log, in ``sumo/`` while the run reads them.
FCD_FILE, CONTROL_LOG_FILE = "fcd.parquet", "control.log"
#: The passes' glibc mmap threshold [bytes] and how often their heaps' free pages go back to the
#: OS [chunks] (:mod:`hvsumo.allocator`): the mixed hour's passes took 4.8 s with 1 MiB and a
#: trim after every chunk, 4.3 s with these, 4.2 s with neither (the fastest of 4 rounds each,
#: the same FCD), and the day's peak memory stays bounded (README, Performance).
PASSES_MMAP_THRESHOLD_BYTES = 16 << 20
TRIM_EVERY_CHUNKS = 8
#: The emitted energy of every road element per source, octave band and period
#: (:class:`~hvsumo.run.sinks.ElementEmissionSink`).
ELEMENT_EMISSION_FILE = "element_emission.parquet"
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


@dataclass(frozen=True)
class RunContext:
    """What every part of one run shares: the scenario, where its outputs go, the network and
    its layout, how the trucks are driven and what each output records of the run.

    Attributes
    ----------
    scenario : Scenario
    out : pathlib.Path
        The output folder (SUMO's own files in its ``sumo/``).
    net : pathlib.Path
        The network SUMO runs.
    layout : NetworkLayout
    trucks : {"plugin", "sumo"}
        Driven by hvsumo, or by SUMO's car-following (the speed-limit model).
    metadata : dict
        :func:`run_metadata`.
    types : VehicleTypes
        How the run treats every vType (:func:`vehicle_types`); the scenario's ``trucks`` are
        then its driven vTypes (vType id → TruckSpec).
    """

    scenario: Scenario
    out: Path
    net: Path
    layout: NetworkLayout
    trucks: str
    metadata: dict[str, str]
    types: VehicleTypes

    @property
    def sumo_dir(self) -> Path:
        return self.out / "sumo"

    @property
    def vehicle_types(self) -> tuple[str, ...]:
        """Every vehicle type of the run: hvsumo's trucks, its cars, then the user's vTypes."""
        return self.types.all_types

    @property
    def heavy_types(self) -> tuple[str, ...]:
        """The heavy vTypes: driven ones and the user's heavy vClasses."""
        return tuple(self.types.heavy_axles)

    @property
    def source_heights(self) -> dict[str, tuple[float, float]]:
        """The one mapping of the run's noise-source heights: vType id → (rolling_m,
        engine_m), the heights above the road surface [m] at which the propagation puts the
        rolling and the engine part of a vehicle of that type (every type of
        :attr:`vehicle_types`). Driven trucks from their TruckSpec (``rolling_source_height_m``,
        ``engine_source_height_m``), SUMO's vehicles by vClass from ``[emission.source_heights]``
        over :mod:`hvsumo.emission.heights`' defaults
        (:meth:`~hvsumo.sumo_inputs.VehicleTypes.source_heights`)."""
        return self.types.source_heights(self.scenario.emission)


def source_heights(ctx: RunContext) -> tuple[np.ndarray, np.ndarray]:
    """Per vehicle type of the run (:attr:`RunContext.vehicle_types`), the height of its rolling
    and of its engine part above the road [m] (:attr:`RunContext.source_heights`), as arrays
    for the element emission and the noise maps."""
    heights = np.array([ctx.source_heights[t] for t in ctx.vehicle_types], float).reshape(-1, 2)
    return heights[:, 0], heights[:, 1]


def vehicle_types(scenario: Scenario) -> VehicleTypes:
    """How a run of *scenario* treats every vType: its truck tables resolved against the vTypes
    of its SUMO files (:func:`~hvsumo.sumo_inputs.resolve_vehicle_types`)."""
    catalogue = read_vtypes(scenario.user_files, str(scenario.path)) \
        if scenario.user_files else None
    return resolve_vehicle_types(scenario.trucks, scenario.selections, scenario.cars, catalogue,
                                 str(scenario.path))


def _notices(scenario: Scenario, types: VehicleTypes) -> list[str]:
    """The lines a run prints (on stderr) before SUMO starts: a warning per selection that
    matches nothing, and a note when hvsumo's FCD replaces the one the .sumocfg asks for."""
    lines = [f"warning: {w}" for w in types.warnings]
    cfg = scenario.sumocfg
    if cfg is not None and cfg.fcd_output:
        lines.append(f"note: {cfg.path}: its fcd-output '{cfg.fcd_output}' is replaced by "
                     "hvsumo's own FCD (read into the trace, then removed)")
    return lines


@dataclass(frozen=True)
class RunTiming:
    """Where a run's wall time went [s]: since its start, and SUMO's stepping (the controller's
    part in :attr:`Stepped.control_s <hvsumo.sumo.stepping.Stepped>`)."""

    started: float
    sumo_s: float


def run_scenario(scenario: Scenario, out_dir: str | Path, trucks: str = "plugin",
                 gui: bool = False, progress: bool | None = None,
                 cache_dir: Path | None = None, step_child: StepChild | None = None,
                 ) -> RunResult:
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
    step_child : StepChild, optional
        SUMO's stepping process, started by the caller (``hvsumo run``: before it reads the
        scenario); by default started here. Not for the GUI.
    """
    if trucks not in TRUCK_MODES:
        raise InputError(f"--trucks: expected one of {', '.join(TRUCK_MODES)}, got {trucks!r}")
    out = Path(out_dir)
    check_writable(out)
    try:
        # SUMO's stepping process starts now (unless it has): its imports while this one
        # prepares the run
        with contextlib.nullcontext(step_child) if gui or step_child else StepChild() as child:
            return _run(scenario, out, trucks, gui, progress, cache_dir, child)
    finally:  # read by the passes, or left by a stop or an error: not outputs
        _remove_scratch(out / "sumo")
        for path in (*(out / "sumo" / name for name in (FIGURE_1, FIGURE_2, FIGURE_3)),
                     *(out / "sumo").glob("fig[23]_*_*.png")):  # (other trucks' routes)
            path.unlink(missing_ok=True)


def _remove_scratch(sumo_dir: Path) -> None:
    """What SUMO's stepping leaves for the passes in *sumo_dir*: the FCD, the controller's log,
    the reference trucks' records and their early figures (:mod:`hvsumo.run.early_references`;
    a stale one is never read as this run's)."""
    early = sumo_dir / EARLY_DIR
    for path in (sumo_dir / FCD_FILE, sumo_dir / CONTROL_LOG_FILE,
                 ids_path(sumo_dir / CONTROL_LOG_FILE), *sumo_dir.glob("reference_*.npz*"),
                 *(early.iterdir() if early.is_dir() else ())):
        path.unlink(missing_ok=True)
    with contextlib.suppress(OSError):
        early.rmdir()


def _run(scenario: Scenario, out: Path, trucks: str, gui: bool, progress: bool | None,
         cache_dir: Path | None, step_child: StepChild | None) -> RunResult:
    """:func:`run_scenario` once its stepping process has started (None for the GUI)."""
    net = resolve_network(scenario, cache_dir)
    types = vehicle_types(scenario)
    notices = _notices(scenario, types)
    for line in notices:
        print(f"hvsumo: {line}", file=sys.stderr)
    layout = NetworkLayout.from_net(net)
    placed = scenario.receivers if layout.corridor else _anywhere(scenario.receivers)
    # placed (and checked, with their site) before anything is written; their pass (pandas,
    # the tables) is built while SUMO steps
    receiver_pass = _receiver_pass(scenario, types, layout, net, placed) if placed else None
    # the receiver grids and façade receivers placed (and checked) before anything is written
    maps = _place_maps(scenario, layout, net) \
        if scenario.receiver_grids or scenario.facade_receivers else None
    routes = write_demand(scenario, dict(layout.routes), out / "sumo" / "routes.rou.xml",
                          trucks_by_sumo=trucks == "sumo")
    # from here on the scenario's trucks are the driven vTypes (vType id → TruckSpec)
    user_files = tuple(str(p) for p in (
        *((scenario.sumocfg.path,) if scenario.sumocfg is not None else ()),
        *scenario.user_files))
    scenario = replace(scenario, trucks=types.driven)
    ctx = RunContext(scenario, out, net, layout, trucks, run_metadata(scenario, trucks), types)
    sumo_dir = ctx.sumo_dir
    spec = scenario.output
    fcd_path, log_path = sumo_dir / FCD_FILE, sumo_dir / CONTROL_LOG_FILE
    _remove_scratch(sumo_dir)

    _say_corridor_only(ctx)
    job = StepJob(
        command=sumo_command(scenario, net, routes, sumo_dir / "sumo.log", gui)
        + fcd_options(fcd_path),
        route_edges=ctx.layout.route_edges or tuple(
            e for e in ctx.layout.roads if not e.startswith(":")),
        heavy_vehicle_lanes=scenario.heavy_vehicle_lanes,
        source=str(scenario.path), trucks=dict(scenario.trucks) if trucks == "plugin" else None,
        step_s=scenario.step_s, ballistic=scenario.step_method == "ballistic",
        descent_speed=(scenario.heavy_descent_speed_kmh or math.inf) / 3.6,
        duration_s=scenario.duration_s, log_path=log_path, progress=progress, gui=gui,
        begin_s=scenario.begin_s, user_files=user_files, adopted=types.adopted,
        # the reference trucks of a network that is not one road: recorded by SUMO's stepping
        # process, their figures drawn while it steps (hvsumo.run.early_references)
        reference_dir=sumo_dir if _early_references(ctx, gui) else None)

    # with noise maps this process computes them after the passes for longer than one figures'
    # worker draws: one worker then
    workers = 1 if maps is not None else FIGURE_WORKERS
    with (stop_on_signals() as stop,
          FigureProcess(sumo_dir, workers) if spec.figures else contextlib.nullcontext()
          as process):
        # Figure 1 needs nothing of the run: drawn while SUMO steps
        figures = None if process is None else RunFigures(
            process, sumo_dir, out, scenario, ctx.metadata,
            scenario_profile(scenario, layout) if layout.corridor else None)
        started = time.perf_counter()
        # while SUMO steps, this process imports what the passes and the outputs need, builds
        # the receivers' pass and feeds the figures the reference trucks SUMO's stepping
        # process recorded
        built: Future = Future()
        done = threading.Event()
        early = None if job.reference_dir is None or figures is None else EarlyReferences(
            sumo_dir, log_path, layout, scenario.step_s, functools.partial(_stages, ctx),
            figures.references)
        warm_up = threading.Thread(target=_while_sumo_steps,
                                   args=(scenario, receiver_pass, built, early, done),
                                   name="hvsumo imports", daemon=True)
        warm_up.start()
        # libsumo steps in a child process, whose memory (SUMO's FCD writer) is freed before
        # the passes; sumo-gui runs in its own process already (traci)
        try:
            stepped = step_sumo(job, stop) if gui else step_child.run(job, stop, sumo_dir)
        finally:
            done.set()
        timing = RunTiming(started, time.perf_counter() - started)
        warm_up.join()
        receivers = built.result()
        return_large_blocks(PASSES_MMAP_THRESHOLD_BYTES)  # large blocks back to the OS
        sinks, partial = None, stepped.partial
        try:
            sinks, partial, decoder = _passes(ctx, receivers, stepped, stop, fcd_path, log_path,
                                              None if partial else figures)
        except KeyboardInterrupt:  # a second stop: the streams closed as partial on the way out
            partial = True
        if sinks is None:  # stopped while the streams were being opened: nothing to sum up
            raise KeyboardInterrupt
        if figures is not None:
            figures.process.draw_on_all()  # the passes have ended: both cores for the figures
        outputs = _write_outputs(ctx, stepped, sinks, partial, timing, figures,
                                 decoder.silent_vehicles, notices, maps)
    if partial:
        raise KeyboardInterrupt
    return outputs


def _receiver_pass(scenario: Scenario, types: VehicleTypes, layout: NetworkLayout, net: Path,
                   placed: tuple) -> Callable[[], ReceiverPass]:
    """The receivers placed and their site built (:func:`~hvsumo.run.site.build_site`: the
    DEM, barriers, buildings and ground areas), which raise what is wrong with them; and what
    builds their pass (pandas only for it) once SUMO has its job."""
    from hvsumo.run.receiver_placement import receiver_columns
    from hvsumo.run.site import build_site

    source = str(scenario.path)
    spec = scenario.propagation
    sites = receiver_columns(placed, layout, source, spec.cutoff_m)
    site = build_site(spec, layout, net, np.column_stack([sites["x_m"], sites["y_m"]]),
                      sites["name"], source)

    def build() -> ReceiverPass:
        from hvsumo.run.receivers import ReceiverPass

        return ReceiverPass(placed, spec, layout, scenario.step_s, types.all_types,
                            tuple(types.heavy_axles), scenario.start_clock_s, source,
                            source_heights=types.source_heights(scenario.emission), site=site)

    return build


def _insertion_loss(ctx: RunContext, sinks: RunSinks, receivers) -> pd.DataFrame:
    """The barriers' and buildings' insertion loss at the receivers, by the energy path
    (:func:`~hvsumo.run.insertion_loss.insertion_loss`)."""
    from hvsumo.run.insertion_loss import insertion_loss

    elements = sinks.elements
    keys = np.arange(elements.emission.n_elements)
    if elements.elements is None:  # a corridor: road r's stretch i, its middle's chainage
        run, lane = keys // elements.per_road, None
        position = (keys % elements.per_road + 0.5) * elements.spacing_m
    else:  # a lane element's middle, plan distance along its lane
        e = elements.elements
        run = lane = e.lane
        position = e.start_m + 0.5 * e.element_m

    def factors(open_site):
        return lambda used: receivers.factors(run[used], position[used],
                                              None if lane is None else lane[used], open_site)

    return insertion_loss(elements.emission, elements.height_m, ctx.scenario.start_clock_s,
                          receivers.sites.name, factors(True), factors(False),
                          receivers.source_heights_m)


def _place_maps(scenario: Scenario, layout: NetworkLayout, net: Path) -> NoiseMapPlan:
    """The scenario's receiver grids and façade receivers placed on *layout* and the run's
    site (:func:`~hvsumo.run.noise_maps.place_grids`, :func:`~hvsumo.run.noise_maps.
    place_facades`; the DEM, barriers, buildings and ground areas of
    :func:`~hvsumo.run.site.build_site`), and the road elements the energy path takes."""
    from hvsumo.run.noise_maps import place_facades, place_grids
    from hvsumo.run.sinks import ElementEmissionSink
    from hvsumo.run.site import build_site

    spec, source = scenario.output, str(scenario.path)
    elements = ElementEmissionSink(layout, spec.point_spacing_m, spec.period_s, scenario.step_s,
                                   [0.0], [0.0])
    xyz = elements.element_keys(np.arange(elements.emission.n_elements))[
        ["x_m", "y_m", "z_m"]].to_numpy(float)

    def site_of(xy, names):
        return build_site(scenario.propagation, layout, net, xy, names, source)

    pr = scenario.propagation
    screened = pr.screened or pr.terrain is not None or bool(pr.ground_areas) or \
        pr.ground_areas_file is not None or pr.ground_method != "general"
    grids, site = place_grids(scenario.receiver_grids, layout, len(xyz), source, site_of,
                              screened)
    facades = place_facades(scenario.facade_receivers, site, layout, source)
    return NoiseMapPlan(grids, facades, site, xyz, elements.runs)


@dataclass(frozen=True)
class NoiseMapPlan:
    """A run's receiver grids and façade receivers, placed before SUMO starts
    (:func:`_place_maps`): the grids and façades, the site, and every road element's middle
    (x, y, z) [m] and run."""

    grids: list
    facades: list
    site: object
    element_xyz: np.ndarray
    element_runs: np.ndarray


def _noise_maps(ctx: RunContext, sinks: RunSinks, plan: NoiseMapPlan, receivers,
                summary: dict, draw=None) -> object:
    """The receiver grids' and façade receivers' levels by the energy path:
    ``grid_levels.parquet``, the GeoTIFFs, ``facade_levels.parquet`` and (with *draw*, which
    submits a figure job) a figure per grid and period; returns the contour layer for
    ``run.gpkg`` (None without grids; :mod:`hvsumo.run.noise_maps`)."""
    from hvsumo.run.figures import write_noise_map_figures
    from hvsumo.run.noise_maps import (
        LEVEL_COLUMNS,
        contours,
        facade_table,
        level_table,
        point_levels,
        raster,
        write_noise_maps,
    )

    started = time.perf_counter()
    scenario, layout, out = ctx.scenario, ctx.layout, ctx.out
    emission, site = sinks.elements.emission, plan.site

    def levels_at(xyz, height_m):
        return point_levels(xyz, height_m, emission.energy, emission.covered_s,
                            plan.element_xyz, plan.element_runs, sinks.elements.height_m,
                            scenario.propagation, emission.period_s, scenario.start_clock_s,
                            site, cutoff=not layout.corridor)

    if plan.facades:
        at_facades = [levels_at(f.xyz, f.spec.height_m) for f in plan.facades]
        write_table(out / "facade_levels.parquet", facade_table(plan.facades, at_facades),
                    ctx.metadata)
        summary["outputs"]["facade_levels"] = "facade_levels.parquet"
    placed = plan.grids
    if not placed:
        summary["wall_noise_maps_s"] = round(time.perf_counter() - started, 3)
        return None
    levels = [levels_at(g.xyz, g.spec.height_m) for g in placed]
    write_table(out / "grid_levels.parquet", level_table(placed, levels), ctx.metadata)
    summary["outputs"].update(grid_levels="grid_levels.parquet",
                              noise_maps=write_noise_maps(out, placed, levels, ctx.net,
                                                          ctx.metadata))
    summary["wall_noise_maps_s"] = round(time.perf_counter() - started, 3)  # (after wall_s)
    if draw is not None:  # a job per grid and period
        roads = [layout.centre_lines[d][:, 1:3] for d in layout.roads] if layout.corridor \
            else [s[:, :2] for s in layout.network.shapes]
        at = None if receivers is None else receivers[["x_m", "y_m"]].to_numpy(float)
        for g, got in zip(placed, levels, strict=True):
            for m in (m for m in LEVEL_COLUMNS if m in got):  # row i at ys[i], for contourf
                draw(False, write_noise_map_figures, out, scenario,
                     [(g.name, g.xs, g.ys, {m: raster(g, got[m])[::-1]})], roads, at,
                     ctx.metadata, list(site.barriers), [f for f, _ in site.buildings])
    from hvsumo.run.gis import network_projection

    return contours(placed, levels, *network_projection(ctx.net))


def _anywhere(receivers) -> tuple:
    """The receivers that work on any network: by coordinates, not on a receiver line."""
    return tuple(r for r in receivers if r.xyz_m is not None and not r.line)


def _say_corridor_only(ctx: RunContext) -> None:
    """On a network that is not one road, one line (stderr) naming what is corridor-only and
    skipped; on a network without z, one warning line (its grades are 0)."""
    name = ctx.net.name
    if not ctx.layout.has_elevation:
        print(f"hvsumo: warning: {name} has no elevation (z = 0 everywhere): every grade is 0",
              file=sys.stderr)
    if ctx.layout.corridor:
        return
    skipped = []
    if len(_anywhere(ctx.scenario.receivers)) < len(ctx.scenario.receivers):
        skipped.append("receivers by chainage and receiver lines")
    if ctx.scenario.receivers:
        skipped.append("CoRTN's estimate")
    if ctx.scenario.output.figures:
        skipped.append("point_source_map.png and fig_descent.png (along the chainage; "
                       "network_map.png maps the network)")
    if skipped:
        print(f"hvsumo: {name} is not one road: {'; '.join(skipped)} need a corridor "
              "network and are skipped", file=sys.stderr)


def _passes(ctx: RunContext, receivers, stepped: Stepped, stop: threading.Event,
            fcd_path: Path, log_path: Path, figures: RunFigures | None = None,
            ) -> tuple[RunSinks, bool, FcdDecoder]:
    """The passes over SUMO's FCD and the controller's log (:mod:`hvsumo.run.passes`), their
    streams open while they run; returns the sinks, whether the run is partial and the decoder
    (its count of the vehicles left out of the noise). With *figures* and plugin trucks,
    Figures 2-3 of the reference trucks that have left are submitted on the way
    (:class:`~hvsumo.run.figure_jobs.ReferenceFigureFeed`; the rest after the passes)."""
    import pyarrow.compute as pc
    from threadpoolctl import threadpool_limits

    from hvsumo.run.passes import RunPasses
    from hvsumo.run.sinks import (
        ElementEmissionSink,
        PointSourceMapSink,
        PointSourceSink,
        ReceiverSink,
        ReferenceSink,
        RunSinks,
        TraceSink,
        VehicleStatsSink,
    )
    from hvsumo.sumo.fcd import read_fcd
    from hvsumo.trace import (
        NETWORK_POINT_SOURCE_COLUMNS,
        NETWORK_TRACE_COLUMNS,
        POINT_SOURCE_COLUMNS,
        TRACE_COLUMNS,
        TraceWriter,
    )

    scenario, layout, out, spec = ctx.scenario, ctx.layout, ctx.out, ctx.scenario.output
    partial = stepped.partial
    decoder, emission, crossings = _stages(ctx)
    # one BLAS thread: the passes' matrix products are small, and OpenBLAS's second thread
    # spins on the core that writes the Parquet files (the mixed hour's passes: 3.0 s with
    # two, 2.7 s with one)
    with contextlib.ExitStack() as streams:
        streams.enter_context(threadpool_limits(limits=1, user_api="blas"))
        corridor = layout.corridor
        trace = streams.enter_context(TraceWriter(
            out / spec.trace, ctx.metadata,
            columns=TRACE_COLUMNS if corridor else NETWORK_TRACE_COLUMNS))
        sources = streams.enter_context(TraceWriter(
            out / spec.point_sources, ctx.metadata,
            columns=POINT_SOURCE_COLUMNS if corridor else NETWORK_POINT_SOURCE_COLUMNS))
        receiver_stream = None if receivers is None else streams.enter_context(TraceWriter(
            out / "receiver_levels.parquet", ctx.metadata, columns=receivers.level_columns))
        sinks = RunSinks(
            trace=TraceSink(trace, layout, emission.band_hz),
            sources=PointSourceSink(sources, layout, spec.point_spacing_m),
            map=PointSourceMapSink(layout, spec.point_spacing_m, spec.period_s, scenario.step_s,
                                   ctx.vehicle_types),
            stats=VehicleStatsSink(layout, spec.point_spacing_m, scenario.step_s,
                                   scenario.step_method == "ballistic"),
            references=ReferenceSink(layout, scenario.trucks, spec.point_spacing_m),
            elements=ElementEmissionSink(layout, spec.point_spacing_m, spec.period_s,
                                         scenario.step_s, *source_heights(ctx)),
            receivers=None if receivers is None else ReceiverSink(receivers, receiver_stream))
        # the sinks in a thread of their own while the stages take the next chunk (entered
        # last: the sinks have taken every chunk before the streams close)
        passes = streams.enter_context(RunPasses(decoder, emission, crossings, sinks.all(),
                                                 pipelined=True))
        # the reference trucks' figures once they have left (the controller's log says when)
        early = figures.references if figures is not None and ctx.trucks == "plugin" else None
        try:
            log = ControlLogReader(log_path)
            chunks = read_fcd(fcd_path, PASS_CHUNK_ROWS // (8 if spec.bands else 1)) \
                if fcd_path.exists() else ()
            for k, chunk in enumerate(chunks, 1):
                # a first stop during the passes ends them here; after a stop of the stepping
                # they run over what SUMO wrote (a second stop interrupts them)
                if stop.is_set() and not stepped.partial:
                    partial = True
                    break
                last = round(pc.max(chunk.column("timestep_time")).as_py() / scenario.step_s)
                records = log.until(last)
                passes.add(chunk, records, log.ids, None if early is None else functools.partial(
                    early.update, sinks.references, records, log.ids, last))
                if k % TRIM_EVERY_CHUNKS == 0:
                    release_free_memory()  # the chunks' pages, not a heap that grows
        except KeyboardInterrupt:  # a second stop: the sums so far, the streams partial
            partial = True
        if partial:
            passes.wait()  # the sinks' last chunk, then the streams
            for stream in (trace, sources, receiver_stream):
                if stream is not None:
                    stream.close(partial=True)
    return sinks, partial, decoder


def _stages(ctx: RunContext) -> tuple:
    """The stages of the passes (:mod:`hvsumo.run.passes`), new: the decoder, the emission
    (with the octave powers: for the element emission and the receivers) and the crossings."""
    from hvsumo.run.stages import CrossingStage, EmissionStage
    from hvsumo.run.vehicle_steps import EngineBrakeNoise, FcdDecoder

    scenario, spec = ctx.scenario, ctx.scenario.output
    decoder = FcdDecoder(ctx.layout, scenario.trucks, ctx.vehicle_types, ctx.trucks == "plugin",
                         scenario.step_s, EngineBrakeNoise(scenario.engine_brake_share,
                                                           scenario.engine_brake_delta_db,
                                                           scenario.seed),
                         heavy_axles=ctx.types.heavy_axles, silent=ctx.types.silent)
    return (decoder, EmissionStage(scenario.emission, spec.bands, octaves=True),
            CrossingStage(ctx.layout, spec.point_spacing_m))


def _early_references(ctx: RunContext, gui: bool) -> bool:
    """Whether SUMO's stepping process records the reference trucks for their figures: plugin
    trucks on a network that is not one road, with figures (the corridor's paper figures
    need the passes: the descent's first heavy vehicle may be SUMO's), not for the GUI."""
    return (ctx.scenario.output.figures and ctx.trucks == "plugin" and not gui
            and not ctx.layout.corridor)


def _while_sumo_steps(scenario: Scenario, receiver_pass, built: Future,
                      early: EarlyReferences | None, done: threading.Event) -> None:
    """The run's thread while SUMO steps: :func:`_import_outputs`, then (with *early*) the
    reference trucks' records until *done* (:func:`~hvsumo.run.early_references.
    watch_references`)."""
    _import_outputs(scenario, receiver_pass, built)
    if early is not None and built.exception() is None:
        watch_references(early, done)


def _import_outputs(scenario: Scenario, receiver_pass: Callable[[], ReceiverPass] | None,
                    built: Future) -> None:
    """Build the receivers' pass (*built*'s result: it, or None without receivers), import
    the modules of the passes and of the run's outputs and build the receivers' tables (a
    thread, while SUMO steps in its own process: the imports cost about a second, the tables
    over terrain and screens a few, that are then not waited for), below SUMO's stepping
    (:func:`~hvsumo.processes.yield_to_sumo`)."""
    yield_to_sumo()
    try:
        receivers = None if receiver_pass is None else receiver_pass()
    except BaseException as err:  # raised again by the run after the join
        built.set_exception(err)
        return
    built.set_result(receivers)
    import pyarrow.parquet  # noqa: F401

    import hvsumo.run.sinks  # noqa: F401  (pandas)

    if _writes_geopackage(scenario.output, receivers is not None or
                          bool(scenario.receiver_grids)) or scenario.output.noisemodelling:
        import geopandas  # noqa: F401  (imported by hvsumo.run.gis where used)
    if scenario.receiver_grids:
        import rasterio  # noqa: F401  (the noise maps' GeoTIFFs)
    if receivers is not None:
        import hvsumo.run.cortn_estimate  # noqa: F401

        with contextlib.suppress(Exception):  # an error is raised again by the first pass
            roads = _tables_with_traffic(scenario, receivers)
            receivers.build_tables(roads)
            if receivers.site.screens:  # the insertion loss's
                receivers.build_tables(roads, open_site=True)


def _tables_with_traffic(scenario: Scenario, receivers) -> list[int]:
    """The receivers' tables the scenario's traffic will use: on a corridor whose vehicles all
    come from its own ``[[flows]]`` by direction, the roads of those directions; else all."""
    roads = list(receivers.roads)
    if not receivers.corridor or scenario.user_files or any(
            f.from_edge or f.edges for f in scenario.flows):
        return list(range(len(receivers.tables)))
    return sorted({roads.index(f.direction) for f in scenario.flows if f.direction in roads})


def _writes_geopackage(spec: OutputSpec, with_receivers: bool) -> bool:
    """Whether the run writes ``run.gpkg``: as ``[output] geopackage`` says, by default only
    with receivers."""
    return spec.geopackage or (spec.geopackage is None and with_receivers)


def _clock(seconds: float) -> str:
    """``"HH:MM"`` of a time of day [s after midnight]."""
    minutes = int(seconds // 60) % (24 * 60)
    return f"{minutes // 60:02d}:{minutes % 60:02d}"


def _type_counts(ctx: RunContext, vehicles: pd.DataFrame, silent: dict[str, set[str]]) -> dict:
    """The summary's counts: per vType the vehicles driven by hvsumo and by SUMO (and whether
    the type is heard as heavy, or left out of the noise), per truck table the vTypes it drives
    and their vehicles."""
    driven_types = set(ctx.scenario.trucks)
    counts: dict[str, dict] = {}
    if len(vehicles):
        for (type_id, controlled), n in vehicles.groupby(
                ["vehicle_type", "controlled"]).size().items():
            entry = counts.setdefault(type_id, {"hvsumo": 0, "sumo": 0})
            entry["hvsumo" if controlled else "sumo"] += int(n)
    for type_id, ids in silent.items():
        counts.setdefault(type_id, {"hvsumo": 0, "sumo": 0})["sumo"] += len(ids)
    heavy = set(ctx.heavy_types)
    for type_id, entry in counts.items():
        entry.update(driven_type=type_id in driven_types, heavy=type_id in heavy,
                     in_noise=type_id not in silent)
    tables = ctx.types.tables
    selections = ctx.scenario.selections
    return {"vehicle_types": dict(sorted(counts.items())), "truck_tables": {
        name: {"selects": selections[name].describe() if name in selections else "own vType",
               "vtypes": list(found),
               "vehicles": sum(counts.get(t, {}).get("hvsumo", 0) + counts.get(t, {}).get(
                   "sumo", 0) for t in found)}
        for name, found in tables.items()}}


def _write_outputs(ctx: RunContext, stepped: Stepped, sinks: RunSinks, partial: bool,
                   timing: RunTiming, figures: RunFigures | None = None,
                   silent: dict[str, set[str]] | None = None,
                   notices: list[str] = (), maps: NoiseMapPlan | None = None) -> RunResult:
    """The tables, figures and summary of a run (each written whole, then renamed); the run's
    figures are drawn in *figures* (:class:`~hvsumo.run.figure_jobs.RunFigures`) meanwhile."""
    scenario, out, layout, metadata = ctx.scenario, ctx.out, ctx.layout, ctx.metadata
    spec = scenario.output
    wall = time.perf_counter() - timing.started
    vehicles = sinks.stats.frame()
    map_df = sinks.map.frame()
    reference_trucks = sinks.references.trucks()
    summary = {
        "status": "partial" if partial else "complete",
        "scenario": {"name": scenario.name, "file": str(scenario.path),
                     "sha256": metadata["scenario_sha256"], "text": scenario.text},
        "seed": scenario.seed, "trucks": ctx.trucks,
        "start_time": _clock(scenario.start_clock_s + scenario.begin_s),
        "versions": {"hvsumo": __version__, "sumo": metadata["sumo_version"]},
        "network": str(ctx.net), "step_s": scenario.step_s, "steps": stepped.steps,
        "simulated_s": stepped.steps * scenario.step_s, "wall_s": round(wall, 3),
        "wall_sumo_s": round(timing.sumo_s - stepped.control_s, 3),
        "wall_control_s": round(stepped.control_s, 3),
        "wall_passes_s": round(wall - timing.sumo_s, 3),
        "trace_rows": sinks.trace.writer.rows_written,
        "point_source_rows": sinks.sources.writer.rows_written,
        "collisions": int(stepped.collisions), "teleports": int(stepped.teleports),
        # a run ends when its last vehicle has left; duration_s is a cap
        "ended": "stopped" if partial else (
            "duration_s cap" if stepped.left_in_network else "all vehicles left"),
        "vehicles_left_at_cap": int(stepped.left_in_network) if not partial else 0,
        "vehicles": {"seen": len(vehicles), "heavy": int(vehicles.vehicle_type.isin(
            list(ctx.heavy_types)).sum()) if len(vehicles) else 0,
            "stalled": vehicles.vehicle_id[vehicles.stalled].tolist() if len(vehicles) else [],
            "left_out_of_noise": sum(len(v) for v in (silent or {}).values())},
        **_type_counts(ctx, vehicles, silent or {}),
        "notices": list(notices),
        "outputs": {"trace": spec.trace, "point_sources": spec.point_sources,
                    "point_source_map": "point_source_map.csv", "vehicles": "vehicles.csv",
                    "element_emission": ELEMENT_EMISSION_FILE},
    }
    drawing = spec.figures and not partial
    profile = scenario_profile(scenario, layout) if layout.corridor and (
        reference_trucks or sinks.receivers) else None
    # the lane elements' centre lines, for the map on the plan and the GeoPackage
    lines = None if layout.corridor else sinks.map.element_lines()
    draw = figures.draw if drawing else None
    if drawing:  # drawn in the figures' processes while the tables are written here
        figures.references.finish(sinks.references)  # Figures 2-3 not drawn yet
        if layout.corridor:  # along the chainage
            draw(False, write_map_figures, out, scenario, map_df, metadata,
                 sinks.references.descent())
        else:  # the map on the plan
            draw(False, write_network_map_figure, out, scenario, map_df, lines, metadata)
    receivers = events = None
    if sinks.receivers is not None:
        from hvsumo.run.cortn_estimate import cortn_at_receivers

        at = sinks.receivers.receivers
        receivers = at.metrics()
        if layout.corridor:  # CoRTN's estimate is along a road
            receivers = receivers.merge(cortn_at_receivers(scenario, layout, profile, at.sites),
                                        on="name")
        if at.site.screens:
            receivers = receivers.merge(_insertion_loss(ctx, sinks, at), on="name")
        events = at.events()
        if drawing:  # drawn while the tables and the GeoPackage are written here
            from hvsumo.run.site import barriers_on_lines

            note = at.site.describe()
            names = history_receivers(receivers)
            # two jobs per child, in order: they share the children with the map's job
            size = -(-len(names) // (2 * FIGURE_WORKERS))
            for group in (names[k:k + size] for k in range(0, len(names), size)):
                if group:
                    draw(False, write_receiver_histories, out, scenario, group,
                         events[events.receiver.isin(group)], metadata, note)
            if (receivers.line != "").any():
                draw(False, write_receiver_lines, out, scenario, receivers, metadata, note,
                     barriers_on_lines(at.site, layout, at.sites))
        write_table(out / "receivers.csv", receivers, metadata)
        write_table(out / "receiver_hours.csv", at.hours(), metadata)
        write_table(out / "receiver_events.csv", events, metadata)
        summary["outputs"].update(receivers="receivers.csv", receiver_hours="receiver_hours.csv",
                                  receiver_events="receiver_events.csv",
                                  receiver_levels="receiver_levels.parquet")
    # (after the receivers: their figures' jobs go first)
    write_table(out / "vehicles.csv", vehicles, metadata)
    write_table(out / "point_source_map.csv", map_df, metadata)
    elements = sinks.elements.frame()
    write_table(out / ELEMENT_EMISSION_FILE, elements, metadata)
    if spec.noisemodelling:
        from hvsumo.run.noisemodelling import NOISEMODELLING_DIR, write_noisemodelling

        write_noisemodelling(elements, out / NOISEMODELLING_DIR, ctx.net, metadata,
                             replace=True)
        summary["outputs"]["noisemodelling"] = NOISEMODELLING_DIR
    # a stopped run's maps would cover what it ran: it ends at once instead
    noise_contours = None if maps is None or partial else _noise_maps(
        ctx, sinks, maps, receivers, summary, draw)
    if _writes_geopackage(spec, receivers is not None or noise_contours is not None):
        from hvsumo.run.gis import write_geopackage  # geopandas: only for the runs that write it

        write_geopackage(out / "run.gpkg", receivers, map_df, layout, ctx.net, lines=lines,
                         noise_contours=noise_contours,
                         site=None if sinks.receivers is None else sinks.receivers.receivers.site)
        summary["outputs"]["geopackage"] = "run.gpkg"
    if drawing:
        summary["figures"] = figures.collect()
    write_json(out / "summary.json", summary)
    return RunResult(out, summary, vehicles, map_df, reference_trucks)
