"""Grade profiles and the analytic speed profile against the paper's Mount Ousley statements."""

import numpy as np
import pytest

from hvsumo import GradeProfile, InputError, preset, solve_fleet, speed_profile
from hvsumo.dynamics import (
    aerodynamic_drag,
    grade_resistance,
    rolling_resistance,
    tractive_force,
)
from hvsumo.emission import engine_noise_level, rolling_noise_level

KMH = 1 / 3.6


@pytest.fixture(scope="module")
def climb(bdouble, mount_ousley):
    return speed_profile(bdouble, mount_ousley, 100 * KMH)


def test_profile_reads_the_six_grades(mount_ousley):
    # paper Sec. 4: six distinct grades from 0 % to 8.6 % over 5 km
    assert mount_ousley.length_m == 5000
    assert np.allclose(100 * mount_ousley.grades, [0, 3.3, 8.0, 1.5, 8.6, 5.0])
    assert mount_ousley.elevation_at(5000) == pytest.approx(271.85)  # README: rise ≈ 272 m
    assert mount_ousley.grade_at([0, 449.9, 450, 4999]) == pytest.approx([0, 0, 0.033, 0.05])


def test_points_and_segments_give_the_same_profile(tmp_path, mount_ousley):
    path = tmp_path / "points.csv"
    path.write_text("chainage_m,elevation_m\n" + "\n".join(
        f"{x},{z}" for x, z in zip(mount_ousley.chainage_m, mount_ousley.elevation_m, strict=True)))
    points = GradeProfile.from_csv(path)
    assert np.allclose(points.grades, mount_ousley.grades)


def test_first_below_70_kmh(climb):
    # paper Sec. 4: rolling noise dominant only in the first 1200 m (speed > 70 km/h);
    # issue 2: first below 70 km/h between 1100 and 1350 m
    x = climb.chainage_m[climb.speed_kmh < 70].iloc[0]
    assert 1100 <= x <= 1350


def test_rolling_below_engine_from_about_1200_m(climb):
    rolling = rolling_noise_level(climb.speed_kmh * KMH, 9)
    below = rolling < engine_noise_level()
    first = climb.chainage_m[below].iloc[0]
    assert 1050 <= first <= 1300
    assert below[climb.chainage_m >= first].all()  # and stays below for the rest of the climb


def test_crawl_on_8pct_and_recovery_on_1_5pct(climb):
    on_8 = climb[(climb.chainage_m > 2500) & (climb.chainage_m < 2800)]
    assert on_8.speed_kmh.iloc[-1] == pytest.approx(22.5, abs=0.3)  # paper: 22.5 km/h
    on_1_5 = climb[(climb.chainage_m > 2800) & (climb.chainage_m < 3330)]
    assert on_1_5.speed_kmh.max() > 45  # paper: "accelerate before another steeper section"


def test_lowest_speed_just_over_20_kmh(climb):
    # paper Sec. 5: "down to just over 20 km/h"
    assert 20.0 < climb.speed_kmh.min() < 22.0


def test_holds_100_on_the_flat_start(climb):
    # paper: "barely maintaining its initial speed of 100 km/h on a relatively flat section"
    assert climb.speed_kmh[climb.chainage_m < 450].min() == pytest.approx(100.0, abs=0.5)


def test_converged_in_the_integration_step(bdouble, mount_ousley):
    coarse = speed_profile(bdouble, mount_ousley, 100 * KMH, step_m=1.0)
    fine = speed_profile(bdouble, mount_ousley, 100 * KMH, step_m=0.25)
    on_coarse_grid = np.interp(coarse.chainage_m, fine.chainage_m, fine.speed_kmh)
    assert np.max(np.abs(coarse.speed_kmh - on_coarse_grid)) < 0.01  # km/h
    assert coarse.time_s.iloc[-1] == pytest.approx(fine.time_s.iloc[-1], rel=1e-4)


def test_work_energy_balance(bdouble, climb):
    # ½·m_e·Δ(v²) = ∫ (F_T − F_D − F_R − F_G) dx over the full-throttle part (from 450 m on)
    part = climb[climb.chainage_m >= 460]
    assert part.full_throttle.all()
    v, g, x = part.speed_kmh.to_numpy() * KMH, part.grade_pct.to_numpy() / 100, part.chainage_m
    net = (tractive_force(bdouble, v) - aerodynamic_drag(bdouble, v)
           - rolling_resistance(bdouble, v, g) - grade_resistance(bdouble, g))
    work = np.trapezoid(net, x)
    kinetic = 0.5 * bdouble.mass_factor * bdouble.mass_kg * (v[-1] ** 2 - v[0] ** 2)
    assert kinetic == pytest.approx(work, abs=1e-3 * np.trapezoid(np.abs(net), x))


def test_time_is_integral_of_pace(climb):
    dt = np.diff(climb.time_s)
    mean_v = 0.5 * (climb.speed_kmh.to_numpy()[1:] + climb.speed_kmh.to_numpy()[:-1]) * KMH
    assert np.allclose(dt * mean_v, np.diff(climb.chainage_m))


def test_never_exceeds_max_speed_downhill(tmp_path):
    # a long 6 % descent: gravity alone would take the truck past its limiter
    down = GradeProfile.from_segments([0, 500], [500, 3000], [0, -6])
    for truck in (preset("b-double-9"), preset("rigid-3", max_speed_kmh=90)):
        df = speed_profile(truck, down, 60 * KMH)
        assert df.speed_kmh.max() <= truck.max_speed_kmh + 1e-9
        assert df.speed_kmh.iloc[-1] == pytest.approx(truck.max_speed_kmh)
        assert not df.full_throttle.iloc[-1]


def test_stalls_beyond_gradeability_without_nan():
    wall = GradeProfile.from_segments([0, 100], [100, 1000], [0, 25])
    df = speed_profile(preset("b-double-9"), wall, 30 * KMH)
    assert df.attrs["stalled_at_m"] is not None and 100 < df.attrs["stalled_at_m"] < 300
    assert np.isfinite(df.select_dtypes("number").to_numpy()).all()
    assert df.speed_kmh.iloc[-1] == 0


def test_start_from_rest_is_traction_limited(mount_ousley):
    df = speed_profile(preset("b-double-9"), mount_ousley, 0.0)
    # at standstill a = (μ·m_drive·g − F_R)/m_e, positive on the flat
    assert 0 < df.accel_ms2.iloc[0] < 0.6 * 16500 * 9.80665 / 62500
    assert df.speed_kmh.iloc[200] > 30
    assert df.attrs["stalled_at_m"] is None  # pulling away from rest is no stall


def test_fleet_matches_single_truck_profiles(mount_ousley):
    trucks = [preset("semi-6"), preset("b-double-9"), preset("a-double-11")]
    fleet = solve_fleet(trucks, mount_ousley, 100 * KMH)
    for i, truck in enumerate(trucks):
        single = speed_profile(truck, mount_ousley, 100 * KMH)
        assert np.allclose(fleet.speed[i] / KMH, single.speed_kmh, atol=1e-4)


@pytest.mark.parametrize("text, message", [
    ("", "empty profile"),
    ("start_m,end_m,grade_pct\n", "empty profile"),
    ("start,end,grade\n0,1,2\n", "header"),
    ("start_m,end_m,grade_pct\n0,100,x\n", "line 2: non-numeric"),
    ("start_m,end_m,grade_pct\n0,100,1\n120,200,1\n", "line 3: gap"),
    ("start_m,end_m,grade_pct\n0,100,1\n80,200,1\n", "line 3: overlap"),
    ("start_m,end_m,grade_pct\n0,100,31\n", "line 2: grade_pct 31"),
    ("start_m,end_m,grade_pct\n0,0,1\n", "line 2: end_m 0 ≤ start_m 0"),
    ("chainage_m,elevation_m\n0,0\n0,1\n", "line 3: chainage_m 0 does not increase"),
    ("start_m,end_m,grade_pct\n0,100\n", "line 2: 2 values"),
])
def test_bad_profiles_name_file_and_line(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as err:
        GradeProfile.from_csv(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)
