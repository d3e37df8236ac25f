"""Physics edge cases in real SUMO (issue 6): step lengths, step methods, stalls, downhill, rest."""

import json
from pathlib import Path

import numpy as np
import pytest

from hvsumo import GradeProfile, preset, speed_profile
from hvsumo.run import run_scenario
from hvsumo.run.routes import distance_along_route
from hvsumo.scenario import load_scenario
from hvsumo.trace import read_trace

pytestmark = pytest.mark.sumo
KMH = 1 / 3.6

TEMPLATE = """
[scenario]
profile = "profile.csv"
duration_s = {duration}
step_s = {step}
step_method = "{method}"
seed = 3
[trucks.t]
preset = "b-double-9"
[[flows]]
vehicle = "t"
number = 1
depart_speed_kmh = {v0}
[output]
figures = false
"""


def _run(tmp_path, profile: str, step=0.5, method="euler", v0=100, duration=900, extra=""):
    (tmp_path / "profile.csv").write_text(profile)
    (tmp_path / "s.toml").write_text(TEMPLATE.format(step=step, method=method, v0=v0,
                                                     duration=duration).replace(
        "seed = 3", f"seed = 3\n{extra}"))
    result = run_scenario(load_scenario(tmp_path / "s.toml"), tmp_path / "out", progress=False,
                          cache_dir=tmp_path / "cache")
    trace = read_trace(tmp_path / "out" / "trace.parquet").sort_values("time_s")
    profile = GradeProfile.from_csv(tmp_path / "profile.csv")
    return result, trace, speed_profile(preset("b-double-9"), profile, v0 * KMH)


OUSLEY = (Path(__file__).resolve().parents[1] / "networks" / "mount_ousley" / "profile.csv"
          ).read_text()


@pytest.mark.parametrize("step, method", [(0.1, "euler"), (1.0, "euler"), (0.5, "ballistic")])
def test_step_length_and_method_give_the_same_profile(tmp_path, step, method):
    # the energy-consistent speed update makes the SUMO truck follow the analytic profile
    # (issue 3's 1.5 km/h) whatever the step and position update
    result, trace, analytic = _run(tmp_path, OUSLEY, step, method)
    after = trace[trace.chainage_m > trace.chainage_m.iloc[0] + 50]
    expected = np.interp(after.chainage_m, analytic.chainage_m, analytic.speed_kmh)
    assert np.max(np.abs(after.speed_kmh - expected)) < 1.5
    assert after.chainage_m.max() > 4900
    # vehicles.csv's route_m sums what SUMO's position update moved it each step (v·Δt, or
    # (v₀ + v)/2·Δt when ballistic): the lane positions it covered (their differences along
    # each edge; v·Δt across an edge's end, which misses (v - v₀)/2·Δt there when ballistic,
    # a few cm over the climb's edges)
    (truck,) = result.vehicles.itertuples()
    covered = distance_along_route(trace.time_s.to_numpy(), trace.edge.to_numpy(),
                                   trace.pos_m.to_numpy(), trace.speed_kmh.to_numpy() / 3.6)
    assert truck.route_m == pytest.approx(covered[-1], abs=0.1)


def test_grade_beyond_gradeability_stalls_without_nan(tmp_path):
    # 25 % exceeds the traction limit μ·m_drive/m ≈ 16 %: the truck slows to a stop and stays
    wall = "start_m,end_m,grade_pct\n0,300,0\n300,1000,25\n"
    result, trace, analytic = _run(tmp_path, wall, v0=60, duration=240)
    assert analytic.attrs["stalled_at_m"] is not None
    assert trace.speed_kmh.iloc[-1] == 0.0
    assert np.isfinite(trace.select_dtypes("number").to_numpy()).all()
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["vehicles"]["stalled"] == ["t.0.0"]
    stop = trace.chainage_m.iloc[-1]
    assert abs(stop - analytic.attrs["stalled_at_m"]) < 5.0
    assert "NaN" not in (tmp_path / "out" / "summary.json").read_text()


def test_downhill_holds_the_limiter_without_a_descent_speed(tmp_path):
    # without a descent speed for heavy vehicles the truck holds its 100 km/h limiter on a −6 %
    # downgrade (round 1's behaviour), now with its brakes taking what gravity adds
    down = "start_m,end_m,grade_pct\n0,500,0\n500,3000,-6\n"
    _, trace, _ = _run(tmp_path, down, v0=80)
    assert trace.speed_kmh.max() <= 100.0 + 1e-6
    assert trace.speed_kmh.iloc[-1] == pytest.approx(100.0, abs=1e-6)
    assert not trace.full_throttle.iloc[-1] and trace.engine_load.iloc[-1] == 0.0
    assert trace.engine_brake_kw.iloc[-1] > 0


def test_downhill_holds_the_descent_speed(tmp_path):
    # issue 13: on a downgrade a heavy vehicle holds the smaller of its limiter and the descent
    # speed (here 60 km/h), braking as needed; never above its limiter; no brakes on the flat
    down = "start_m,end_m,grade_pct\n0,500,0\n500,3000,-6\n"
    _, trace, _ = _run(tmp_path, down, v0=80, extra="heavy_descent_speed_kmh = 60")
    assert trace.speed_kmh.max() <= 100.0 + 1e-6
    flat = trace[trace.chainage_m < 480]
    assert (flat.engine_brake_kw == 0).all() and (flat.service_brake_kw == 0).all()
    settled = trace[trace.chainage_m > 1500]
    assert (settled.speed_kmh <= 60.0 + 0.5).all() and (settled.speed_kmh > 59.0).all()
    assert (settled.engine_brake_kw > 0).all() and not settled.full_throttle.any()
    assert (settled.engine_load == 0.0).all()


def test_start_from_rest_is_traction_limited(tmp_path):
    # SUMO inserts the truck with its front at its length (26.1 m); on a uniform 2 % grade the
    # analytic run from rest at 0 m, shifted by that start, is the same motion
    result, trace, analytic = _run(tmp_path, "start_m,end_m,grade_pct\n0,2000,2\n", v0=0)
    assert result.summary["vehicles"]["stalled"] == []  # a standing start is no stall
    start = trace.chainage_m.iloc[0]
    travelled = trace.chainage_m - start
    expected = np.interp(travelled, analytic.chainage_m, analytic.speed_kmh)
    assert trace.speed_kmh.iloc[0] < 1.0 and travelled.iloc[-1] > 1800
    assert np.max(np.abs(trace.speed_kmh - expected)[travelled > 20]) < 1.5


def test_cars_only_scenario(tmp_path):
    # no [trucks] at all: every vehicle is SUMO-driven and emits Nord2000 category 1 noise
    (tmp_path / "profile.csv").write_text("start_m,end_m,grade_pct\n0,1000,4\n")
    (tmp_path / "s.toml").write_text('[scenario]\nprofile = "profile.csv"\nduration_s = 60\n'
                                     '[cars.car]\n[[flows]]\nvehicle = "car"\n'
                                     'vehs_per_hour = 1200\n[output]\nfigures = false\n')
    result = run_scenario(load_scenario(tmp_path / "s.toml"), tmp_path / "out", progress=False,
                          cache_dir=tmp_path / "cache")
    trace = read_trace(tmp_path / "out" / "trace.parquet")
    assert len(trace) and not trace.controlled.any() and result.summary["collisions"] == 0
    assert (trace.engine_load == 0).all() and np.isfinite(trace.total_dBA).all()
