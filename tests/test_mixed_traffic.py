"""One hour of mixed traffic on the climb (issue 4): safety, physics and behaviour on the trace."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hvsumo.dynamics import AccelerationCoefficients, stack_trucks
from hvsumo.run import run_scenario
from hvsumo.scenario import SCENARIO_DIR, load_scenario
from hvsumo.sumo.control_log import CONTROL_LOG_RECORD
from hvsumo.trace import read_trace, read_trace_metadata

pytestmark = pytest.mark.sumo
MIXED = SCENARIO_DIR / "mount_ousley_mixed.toml"


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    scenario = replace(load_scenario(MIXED), receiver_grids=())  # its map: test_noise_maps
    result = run_scenario(scenario, tmp_path_factory.mktemp("mixed"), progress=False)
    return scenario, result


def test_no_collisions_or_teleports(mixed):
    _, result = mixed
    s = json.loads((result.out_dir / "summary.json").read_text())
    assert s["status"] == "complete" and s["simulated_s"] >= 3600
    assert s["collisions"] == 0 and s["teleports"] == 0
    assert s["vehicles"]["heavy"] > 150  # ≈ 15 % of ≈ 1760 vehicles


def test_trucks_never_exceed_their_full_throttle_acceleration(mixed):
    # each step's speed change is at most what the engine gives at the previous row's speed and
    # slope (the controller commands from there); car-following may only cut it
    scenario, result = mixed
    trace = read_trace(result.out_dir / "trace.parquet")
    trucks = trace[trace.controlled].sort_values(["vehicle_id", "time_s"])
    same = (trucks.vehicle_id.to_numpy()[1:] == trucks.vehicle_id.to_numpy()[:-1])
    types = list(scenario.trucks)
    coefficients = AccelerationCoefficients.of(stack_trucks(list(scenario.trucks.values())))
    index = trucks.vehicle_type.map({t: i for i, t in enumerate(types)}).to_numpy()[:-1][same]
    v = trucks.speed_kmh.to_numpy() / 3.6
    g = trucks.grade_pct.to_numpy()[:-1][same] / 100
    cos, sin = 1 / np.sqrt(1 + g * g), g / np.sqrt(1 + g * g)
    limit = coefficients.take(index).acceleration(v[:-1][same], cos, sin)
    achieved = trucks.accel_ms2.to_numpy()[1:][same]
    assert len(achieved) > 10_000
    assert np.all(achieved <= np.maximum(limit, 0.0) + 1e-6)


def test_cars_are_held_up_behind_trucks_and_overtake(mixed):
    _, result = mixed
    v = result.vehicles
    cars, trucks = v[v.vehicle_type == "car"], v[v.controlled]
    # held up: a car free to do ≈ 100 km/h that drops below 40 km/h queued behind a crawling truck
    assert (cars.min_speed_kmh < 40).mean() > 0.1
    # overtaking: a car that entered after a truck and left before it passed it
    passed = (cars.first_seen_s.to_numpy()[:, None] > trucks.first_seen_s.to_numpy()[None, :]) \
        & (cars.last_seen_s.to_numpy()[:, None] < trucks.last_seen_s.to_numpy()[None, :])
    assert passed.any(axis=1).mean() > 0.5
    trace = pd.read_parquet(result.out_dir / "trace.parquet", columns=["vehicle_type", "lane"])
    assert (trace.lane[trace.vehicle_type == "car"] == 1).mean() > 0.2  # cars use the outer lane


def test_trucks_overtake_slower_trucks(mixed):
    # issue 10.3: a rigid-3 or semi-6 (crawl 37 and 33 km/h on 8 %) pulls out past an A-double
    # (crawl 19 km/h) where the outer lane is free, and keeps to the kerb lane otherwise
    # (measured with the bundled mixed hour: 407 overtakings, 10 % of truck rows in lane 1;
    # none before, with lcSpeedGain 0)
    _, result = mixed
    v = result.vehicles
    trucks = v[v.controlled]
    first, last = trucks.first_seen_s.to_numpy(), trucks.last_seen_s.to_numpy()
    overtook = ((first[:, None] > first[None, :]) & (last[:, None] < last[None, :])).any(axis=1)
    assert overtook.sum() > 50
    fast = trucks.vehicle_type.isin(["rigid", "semi"]).to_numpy()
    assert overtook[fast].mean() > overtook[~fast].mean()  # the faster types do the passing
    trace = pd.read_parquet(result.out_dir / "trace.parquet", columns=["controlled", "lane"])
    outer = (trace.lane[trace.controlled] == 1).mean()
    assert 0.02 < outer < 0.3  # they pass, then keep to the kerb lane


def test_heavy_vehicles_kept_to_the_lanes_the_scenario_allows(tmp_path, without_grid):
    # issue 10.3: [scenario] heavy_vehicle_lanes = [0] closes the outer lane to trucks
    text = without_grid(MIXED.read_text()).replace("duration_s = 3600", "duration_s = 900").replace(
        "seed = 42", "seed = 42\nheavy_vehicle_lanes = [0]")
    path = tmp_path / "kerb.toml"
    path.write_text(text.replace('"../networks', f'"{MIXED.parent.parent}/networks'))
    result = run_scenario(load_scenario(path), tmp_path / "out", progress=False)
    trace = pd.read_parquet(tmp_path / "out" / "trace.parquet",
                            columns=["vehicle_type", "controlled", "lane"])
    assert trace.controlled.sum() > 10_000
    assert (trace.lane[trace.controlled] == 0).all()
    assert (trace.lane[trace.vehicle_type == "car"] == 1).any()  # cars still use lane 1
    assert result.summary["collisions"] == 0


def test_point_source_map_and_metadata(mixed):
    scenario, result = mixed
    m = pd.read_csv(result.out_dir / "point_source_map.csv", comment="#")
    assert set(m.period) == {0, 1, 2, 3}  # period_s = 900 over one hour
    assert not m.isna().any().any()
    # the paper's finding for the stream's heavy vehicles: on the 8 % grade their engines are
    # > 10 dB above their tyres; on the flat start (≈ 100 km/h) rolling noise dominates
    on_8 = m[(m.source_m > 2000) & (m.source_m < 2700)]
    flat = m[(m.source_m > 100) & (m.source_m < 400)]
    assert (on_8.heavy_passby_engine_dBA > on_8.heavy_passby_rolling_dBA + 10).all()
    assert (flat.heavy_passby_rolling_dBA > flat.heavy_passby_engine_dBA).all()
    assert on_8.engine_energy_share.mean() > flat.engine_energy_share.mean()
    # issue 10.5: in the energy emitted, the slow trucks' share on the grade exceeds what their
    # pass-bys alone suggest (a crawling truck stays 4.4 times as long on each metre)
    assert on_8.heavy_energy_share.mean() > flat.heavy_energy_share.mean()
    assert (m.period_covered_s == 900).all() and (m.LWeq_per_m_dBA < m.LWeq_dBA).all()
    shares = m[[c for c in m.columns if c.startswith("energy_share_")]].sum(axis=1)
    np.testing.assert_allclose(shares, 1.0, atol=1e-9)  # the types share all the energy
    meta = read_trace_metadata(result.out_dir / "trace.parquet")
    assert meta["seed"] == str(scenario.seed) and meta["scenario"] == scenario.text
    assert meta["sumo_version"] and meta["hvsumo_version"]


def _peak_rss_mb(scenario: Path, out: Path) -> float:
    """Peak RSS of a CLI run's process tree (the run and its SUMO stepping child), sampled."""
    import psutil

    proc = subprocess.Popen([sys.executable, "-m", "hvsumo.cli", "run", str(scenario), "--out",
                             str(out), "--no-progress"], stdout=subprocess.DEVNULL)
    root, peak = psutil.Process(proc.pid), 0
    while proc.poll() is None:
        total = 0
        for p in (root, *root.children(recursive=True)):
            try:
                total += p.memory_info().rss
            except psutil.Error:
                pass
        peak = max(peak, total)
        time.sleep(0.05)
    assert proc.returncode == 0
    return peak / 2**20


def test_memory_is_bounded_by_duration(tmp_path, without_grid):
    # issue 4: 1 h and 2 h of the mixed stream (trace flushed every 200 000 rows, point sources
    # streamed to disk): the peak RSS must not grow with the duration, ≤ 10 % more (measured
    # 1.02-1.04; from 30 min to 1 h it still grows 10 % while the network fills and the first
    # flushes happen, so shorter runs would not test the steady state). Issue 9: SUMO steps in
    # a child process, so the peak is that of the process tree
    peaks = []
    for minutes in (60, 120):
        text = without_grid(MIXED.read_text()).replace("duration_s = 3600",
                                                       f"duration_s = {60 * minutes}")
        path = tmp_path / f"mixed_{minutes}.toml"
        path.write_text(text.replace('"../networks', f'"{MIXED.parent.parent}/networks'))
        peaks.append(_peak_rss_mb(path, tmp_path / f"out{minutes}"))
    assert peaks[1] < 1.10 * peaks[0], peaks


def test_interrupted_run_leaves_a_readable_trace_and_a_partial_summary(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "hvsumo.cli", "run", str(MIXED), "--out",
                             str(out), "--no-progress"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    trace, log = out / "trace.parquet", out / "sumo" / "control.log"
    logged = 50_000  # truck rows in the controller's log before the stop
    deadline = time.time() + 120
    while time.time() < deadline and (
            not log.exists() or log.stat().st_size < logged * CONTROL_LOG_RECORD.itemsize):
        time.sleep(0.05)  # SUMO is stepping
    assert proc.poll() is None, proc.stderr.read()
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "partial" and summary["simulated_s"] < 3600
    # the passes ran over what SUMO had written up to the stop: at least the steps of the
    # controller's first 50 000 truck rows, and every vehicle in them
    df = read_trace(trace)
    assert len(df) == summary["trace_rows"] > logged
    assert df.time_s.max() <= summary["simulated_s"] + 1e-9
    assert read_trace_metadata(trace)["status"] == "partial"
    assert not list(out.glob("*.tmp*")) and "Traceback" not in proc.stderr.read()
    assert os.path.getsize(out / "point_sources.parquet") > 0


def test_trace_levels_are_the_emission_functions_row_by_row(mixed):
    # issue 9: the passes give each row exactly what the emission models give for its speed,
    # axles and engine load (hvsumo.emission: Nord2000 cat 3 + axle term for trucks, cat 1 cars)
    from hvsumo.emission import (
        engine_noise_level,
        propulsion_noise_level,
        rolling_noise_level,
    )

    scenario, result = mixed
    trace = read_trace(result.out_dir / "trace.parquet")
    v = trace.speed_kmh.to_numpy() / 3.6
    heavy = trace.vehicle_type.isin(list(scenario.trucks)).to_numpy()
    axles = trace.vehicle_type.map({t: s.axles for t, s in scenario.trucks.items()}).to_numpy()
    rolling = np.where(heavy, rolling_noise_level(v, np.nan_to_num(axles, nan=4.0), 3),
                       rolling_noise_level(v, category=1))
    np.testing.assert_allclose(trace.rolling_dBA, rolling, atol=1e-9)
    load = trace.engine_load.to_numpy()
    part = np.where(heavy, propulsion_noise_level(v, 3), propulsion_noise_level(v, 1))
    full = 10 ** (engine_noise_level() / 10)
    engine = 10 * np.log10((1 - load) * 10 ** (part / 10) + load * full)
    np.testing.assert_allclose(trace.engine_dBA, engine, atol=1e-9)
    total = 10 * np.log10(10 ** (trace.rolling_dBA / 10) + 10 ** (trace.engine_dBA / 10))
    np.testing.assert_allclose(trace.total_dBA, total, atol=1e-9)


def test_full_throttle_rows_are_the_physics(mixed):
    # issue 9 and 10.4: a row at full throttle carries load 1 and the TNM level exactly, and the
    # truck's next speed is the full-throttle step from that row's speed and chord grade
    from hvsumo.dynamics import full_throttle_step
    from hvsumo.emission import engine_noise_level

    scenario, result = mixed
    trace = read_trace(result.out_dir / "trace.parquet")
    ft = trace[trace.full_throttle]
    assert len(ft) > 100_000 and ft.controlled.all()
    assert (ft.engine_load == 1.0).all() and (ft.engine_dBA == engine_noise_level()).all()
    trucks = trace[trace.controlled].sort_values(["vehicle_id", "time_s"])
    nxt = trucks.shift(-1)
    same = (nxt.vehicle_id == trucks.vehicle_id) & np.isclose(nxt.time_s - trucks.time_s, 0.5)
    free = same & nxt.full_throttle.fillna(False).astype(bool) & trucks.full_throttle
    rows, after = trucks[free], nxt[free]
    types = list(scenario.trucks)
    coefficients = AccelerationCoefficients.of(stack_trucks(list(scenario.trucks.values())))
    index = rows.vehicle_type.map({t: i for i, t in enumerate(types)}).to_numpy()
    expected, _ = full_throttle_step(coefficients.take(index), rows.speed_kmh.to_numpy() / 3.6,
                                     rows.grade_pct.to_numpy() / 100, scenario.step_s,
                                     100 / 3.6)
    assert len(rows) > 100_000
    np.testing.assert_allclose(after.speed_kmh.to_numpy() / 3.6, expected, atol=1e-6)


def test_bundled_receivers_hear_engines_on_the_grade_and_tyres_on_the_flat(mixed):
    # issue 11.10: the bundled houses, 20-200 m both sides of the 8 % grade and of the flat
    # before the climb. The paper: on the grade the trucks' full-throttle engines dominate
    # their noise, on the flat at 100 km/h their tyres do; so the engines' share of the energy
    # heard is above one half beside the grade and below it beside the flat. Farther along a
    # line (same side, same G) is never louder; CoRTN's estimate stands beside every receiver.
    _, result = mixed
    houses = pd.read_csv(result.out_dir / "receivers.csv", comment="#")
    assert len(houses) == 16 and set(houses.line) == {"grade8", "flat"}
    near = houses[houses.offset_m.abs() == 20].set_index("line")
    assert (near.loc["grade8", "engine_energy_share"] > 0.5).all()
    assert (near.loc["flat", "engine_energy_share"] < 0.5).all()
    for _, line in houses.groupby(["line", np.sign(houses.offset_m)]):
        levels = line.assign(d=line.offset_m.abs()).sort_values("d").LAeq_dBA.to_numpy()
        assert (np.diff(levels) < 0).all()
    assert houses.cortn_LA10_1h_dBA.notna().all()
    for name in ("run.gpkg", "receiver_lines.png", "receiver_events.csv", "receiver_hours.csv"):
        assert (result.out_dir / name).stat().st_size > 0
