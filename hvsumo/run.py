"""One scenario run, as data flows: scenario → network → SUMO → controller → outputs.

Every step the controller's rows go to the streaming trace, the point-source crossings (streamed
to their own file, and into the per-source map and per-vehicle statistics). After the last step
(or an interruption: Ctrl-C, SIGTERM) the map, summary and figures are written whole.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo import __version__
from hvsumo.control import TruckController
from hvsumo.emission import band_frequencies
from hvsumo.errors import InputError
from hvsumo.files import check_writable, write_json, write_table
from hvsumo.interrupts import stop_on_signals
from hvsumo.layout import NetworkLayout
from hvsumo.network import network_for_profile
from hvsumo.pointsources import PointSourceCrossings, PointSourceMap
from hvsumo.profile import GradeProfile, noise_profile
from hvsumo.scenario import Scenario
from hvsumo.simulation import start, sumo_command, write_demand
from hvsumo.summary import VehicleStats
from hvsumo.sumo_install import sumo_version
from hvsumo.trace import POINT_SOURCE_COLUMNS, TraceWriter, band_column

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
                               speed_limit=scenario.speed_limit_kmh / 3.6)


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


def _progress(total_s: float, enabled: bool | None):
    from tqdm import tqdm

    return tqdm(total=round(total_s), unit="sim s", delay=2.0, leave=False,
                disable=None if enabled is None else not enabled)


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
    net = resolve_network(scenario, cache_dir)
    layout = NetworkLayout.from_net(net)
    routes = write_demand(scenario, layout.route_edges, out / "sumo" / "routes.rou.xml",
                          trucks_by_sumo=trucks == "sumo")
    log = out / "sumo" / "sumo.log"
    spec = scenario.output
    metadata = run_metadata(scenario, trucks)
    heavy_types = set(scenario.trucks)

    sim = start(sumo_command(scenario, net, routes, log, gui), gui)
    controller = TruckController(sim, scenario.trucks, layout, scenario.step_s,
                                 control=trucks == "plugin",
                                 ballistic=scenario.step_method == "ballistic", bands=spec.bands)
    crossings = PointSourceCrossings(spec.point_spacing_m, layout.length_m)
    source_map = PointSourceMap(spec.point_spacing_m, layout.length_m, spec.period_s)
    stats = VehicleStats(spec.point_spacing_m)
    reference: dict[str, str] = {}          # truck type → id of its first vehicle
    reference_rows: list[pd.DataFrame] = []
    collisions = teleports = steps = 0
    partial = False
    started = time.perf_counter()
    band_names = [band_column(f) for f in band_frequencies()] if spec.bands else []
    try:
        with (stop_on_signals() as stop, _progress(scenario.duration_s, progress) as bar,
              TraceWriter(out / spec.trace, metadata) as trace,
              TraceWriter(out / spec.point_sources, metadata,
                          columns=POINT_SOURCE_COLUMNS) as sources):
            while sim.simulation.getTime() < scenario.duration_s - 1e-9:
                if stop.is_set():
                    partial = True
                    trace.close(partial=True)
                    sources.close(partial=True)
                    break
                sim.simulationStep()
                steps += 1
                collisions += sim.simulation.getCollidingVehiclesNumber()
                teleports += sim.simulation.getStartingTeleportNumber()
                rows = controller.step()
                columns = rows.columns()
                if band_names:
                    columns.update(zip(band_names, rows.bands_dB.T, strict=True))
                trace.append(columns)
                stats.add_step(rows.time_s, rows.vehicle_id, rows.vehicle_type,
                               rows.controlled, rows.speed, rows.stalled)
                crossed = crossings.update(rows.time_s, rows.vehicle_id, rows.vehicle_type,
                                           rows.chainage_m, columns)
                if crossed is not None and len(crossed):
                    crossed["heavy"] = crossed["vehicle_type"].isin(heavy_types)
                    sources.append({c: crossed[c].to_numpy() for c in POINT_SOURCE_COLUMNS})
                    source_map.add(crossed)
                    stats.add_sources(crossed)
                    _keep_reference(crossed, reference, reference_rows, heavy_types)
                bar.update(round(rows.time_s) - bar.n)
                if sim.simulation.getMinExpectedNumber() == 0:
                    break
    except KeyboardInterrupt:  # a second Ctrl-C: the writers closed as partial on the way out
        partial = True
    finally:
        with contextlib.suppress(Exception):
            sim.close()
    wall = time.perf_counter() - started
    vehicles = stats.frame()
    map_df = source_map.to_frame()
    kept = pd.concat(reference_rows, ignore_index=True) if reference_rows else None
    reference_trucks = {t: kept[kept.vehicle_id == vid].drop(columns="heavy")
                        .reset_index(drop=True) for t, vid in reference.items()}
    summary = {
        "status": "partial" if partial else "complete",
        "scenario": {"name": scenario.name, "file": str(scenario.path),
                     "sha256": metadata["scenario_sha256"], "text": scenario.text},
        "seed": scenario.seed, "trucks": trucks,
        "versions": {"hvsumo": __version__, "sumo": metadata["sumo_version"]},
        "network": str(net), "step_s": scenario.step_s, "steps": steps,
        "simulated_s": steps * scenario.step_s, "wall_s": round(wall, 3),
        "trace_rows": trace.rows_written, "point_source_rows": sources.rows_written,
        "collisions": int(collisions), "teleports": int(teleports),
        "vehicles": {"seen": len(vehicles), "heavy": int(vehicles.vehicle_type.isin(
            heavy_types).sum()) if len(vehicles) else 0,
            "stalled": vehicles.vehicle_id[vehicles.stalled].tolist() if len(vehicles) else []},
        "outputs": {"trace": spec.trace, "point_sources": spec.point_sources,
                    "point_source_map": "point_source_map.csv", "vehicles": "vehicles.csv"},
        "per_vehicle": json.loads(vehicles.to_json(orient="records")),
    }
    write_table(out / "vehicles.csv", vehicles, metadata)
    write_table(out / "point_source_map.csv", map_df, metadata)
    if spec.figures and not partial:
        summary["figures"] = write_run_figures(out, scenario, layout, reference_trucks, map_df,
                                               metadata)
    write_json(out / "summary.json", summary)
    if partial:
        raise KeyboardInterrupt
    return RunResult(out, summary, vehicles, map_df, reference_trucks)


def _keep_reference(crossed: pd.DataFrame, reference: dict[str, str], rows: list,
                    truck_types: set[str]) -> None:
    """Keep the point sources of the first vehicle of each truck type (for the figures)."""
    ids = crossed["vehicle_id"].to_numpy()
    if len(reference) < len(truck_types):
        types = crossed["vehicle_type"].to_numpy()
        for i in np.flatnonzero(crossed["heavy"].to_numpy()):
            reference.setdefault(types[i], ids[i])
    mine = np.isin(ids, list(reference.values()))
    if mine.any():
        rows.append(crossed[mine])


def write_run_figures(out: Path, scenario: Scenario, layout: NetworkLayout,
                      reference_trucks: dict[str, pd.DataFrame], map_df: pd.DataFrame,
                      metadata: dict[str, str]) -> list:
    """The paper's Figures 1-3 from the run, and the point-source map of the stream (each PNG
    carrying the run's *metadata*)."""
    from hvsumo import plots

    written = []
    first_type = next(iter(scenario.trucks), None)
    axles = scenario.trucks[first_type].axles if first_type else 9
    written.append(plots.figure_levels_vs_speed(out / "fig1_levels_vs_speed.png", axles,
                                                metadata=metadata))
    if reference_trucks:
        profile = scenario_profile(scenario, layout)
        runs = {}
        for type_id, df in reference_trucks.items():
            spec = scenario.trucks[type_id]
            v0 = df.speed_kmh.iloc[0] if len(df) else spec.max_speed_kmh
            runs[f"{type_id}: analytic"] = noise_profile(spec, profile, min(v0, 200) / 3.6)
            runs[f"{type_id}: SUMO ({df.vehicle_id.iloc[0]})"] = df.rename(
                columns={"source_m": "chainage_m"})
        written.append(plots.figure_grade_speed(out / "fig2_grade_speed.png", runs,
                                                metadata=metadata))
        type_id, df = next(iter(reference_trucks.items()))
        written.append(plots.figure_contributions(
            out / "fig3_contributions.png", df,
            title=f"{scenario.name}: {df.vehicle_id.iloc[0]} ({scenario.trucks[type_id].name})",
            metadata=metadata))
    if len(map_df):
        written.append(plots.figure_point_source_map(out / "point_source_map.png", map_df,
                                                     metadata=metadata))
    return [p.name for p in written]
