"""One hour of mixed traffic on the climb (issue 4): safety, physics and behaviour on the trace."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hvsumo.dynamics import AccelerationCoefficients, stack_trucks
from hvsumo.run import run_scenario
from hvsumo.scenario import SCENARIO_DIR, load_scenario
from hvsumo.trace import read_trace, read_trace_metadata

pytestmark = pytest.mark.sumo
MIXED = SCENARIO_DIR / "mount_ousley_mixed.toml"


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    scenario = load_scenario(MIXED)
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
    assert (trace.lane[trace.vehicle_type != "car"] == 0).all()  # trucks keep to the kerb lane


def test_point_source_map_and_metadata(mixed):
    scenario, result = mixed
    m = pd.read_csv(result.out_dir / "point_source_map.csv", comment="#")
    assert set(m.period) == {0, 1, 2, 3}  # period_s = 900 over one hour
    assert not m.isna().any().any()
    # the paper's finding for the stream's heavy vehicles: on the 8 % grade their engines are
    # > 10 dB above their tyres; on the flat start (≈ 100 km/h) rolling noise dominates
    on_8 = m[(m.source_m > 2000) & (m.source_m < 2700)]
    flat = m[(m.source_m > 100) & (m.source_m < 400)]
    assert (on_8.heavy_engine_dBA > on_8.heavy_rolling_dBA + 10).all()
    assert (flat.heavy_rolling_dBA > flat.heavy_engine_dBA).all()
    assert on_8.engine_energy_share.mean() > flat.engine_energy_share.mean()
    meta = read_trace_metadata(result.out_dir / "trace.parquet")
    assert meta["seed"] == str(scenario.seed) and meta["scenario"] == scenario.text
    assert meta["sumo_version"] and meta["hvsumo_version"]


def _peak_rss_mb(scenario: Path, out: Path) -> float:
    code = ("import resource, sys; from hvsumo.cli import main; "
            "main(['run', sys.argv[1], '--out', sys.argv[2], '--no-progress']); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    done = subprocess.run([sys.executable, "-c", code, str(scenario), str(out)],
                          capture_output=True, text=True, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def test_memory_is_bounded_by_duration(tmp_path):
    # issue 4: 1 h and 2 h of the mixed stream (trace flushed every 200 000 rows, point sources
    # streamed to disk): the peak RSS must not grow with the duration, ≤ 10 % more (measured
    # 1.02-1.04; from 30 min to 1 h it still grows 10 % while the network fills and the first
    # flushes happen, so shorter runs would not test the steady state)
    peaks = []
    for minutes in (60, 120):
        text = MIXED.read_text().replace("duration_s = 3600", f"duration_s = {60 * minutes}")
        path = tmp_path / f"mixed_{minutes}.toml"
        path.write_text(text.replace('"../networks', f'"{MIXED.parent.parent}/networks'))
        peaks.append(_peak_rss_mb(path, tmp_path / f"out{minutes}"))
    assert peaks[1] < 1.10 * peaks[0], peaks


def test_interrupted_run_leaves_a_readable_trace_and_a_partial_summary(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "hvsumo.cli", "run", str(MIXED), "--out",
                             str(out), "--no-progress"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    trace = out / "trace.parquet"
    deadline = time.time() + 120
    while time.time() < deadline and (not trace.exists() or trace.stat().st_size < 2_000_000):
        time.sleep(0.2)  # wait for the first flushes of 200 000 rows
    assert proc.poll() is None, proc.stderr.read()
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "partial" and summary["simulated_s"] < 3600
    df = read_trace(trace)
    assert len(df) == summary["trace_rows"] >= 200_000
    assert df.time_s.max() <= summary["simulated_s"] + 1e-9
    assert read_trace_metadata(trace)["status"] == "partial"
    assert not list(out.glob("*.tmp*")) and "Traceback" not in proc.stderr.read()
    assert os.path.getsize(out / "point_sources.parquet") > 0
