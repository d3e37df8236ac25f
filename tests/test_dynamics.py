"""Full-throttle dynamics against the paper's statements and physical invariants."""

import numpy as np
import pytest

from hvsumo import InputError, TruckSpec, preset
from hvsumo.dynamics import (
    aerodynamic_drag,
    crawl_speed,
    full_throttle_acceleration,
    grade_resistance,
    rolling_resistance,
    stack_trucks,
    tractive_force,
)

KMH = 1 / 3.6


def test_crawl_speed_on_8pct(bdouble):
    # paper Sec. 4: "On 8% grade, the crawl speed of double-trailer truck is 22.5 km/h"
    assert crawl_speed(bdouble, 0.08) / KMH == pytest.approx(22.5, abs=0.3)


def test_crawl_speed_on_8_6pct(bdouble):
    # paper Sec. 5: "down to just over 20 km/h (when negotiating the steepest part)"
    assert 20.0 < crawl_speed(bdouble, 0.086) / KMH < 22.0


def test_flat_balance_speed(bdouble):
    # paper Sec. 4: "barely maintaining its initial speed of 100 km/h on a relatively flat section"
    assert 98.0 <= crawl_speed(bdouble, 0.0) / KMH <= 103.0


def test_acceleration_is_zero_at_crawl_speed(bdouble):
    grades = np.array([0.0, 0.015, 0.033, 0.05, 0.08, 0.086])
    v = crawl_speed(bdouble, grades)
    assert np.allclose(full_throttle_acceleration(bdouble, v, grades), 0.0, atol=1e-9)


def test_acceleration_is_force_balance_over_effective_mass(bdouble):
    # paper Eq. (3): m_e·a = F_T − F_D − F_R − F_G
    v, g = np.linspace(0, 30, 7), np.linspace(-0.06, 0.09, 7)
    net = (tractive_force(bdouble, v) - aerodynamic_drag(bdouble, v)
           - rolling_resistance(bdouble, v, g) - grade_resistance(bdouble, g))
    m_e = bdouble.mass_factor * bdouble.mass_kg
    assert np.allclose(full_throttle_acceleration(bdouble, v, g) * m_e, net)


def test_traction_limit_at_standstill(bdouble):
    # F_T = min(η·P/v, μ·m_drive·g): at v = 0 only adhesion acts
    assert tractive_force(bdouble, 0.0) == pytest.approx(0.6 * 16500 * 9.80665)


@pytest.mark.parametrize("field, factor", [("mass_kg", 1.2), ("power_kw", 0.8)])
def test_more_mass_or_less_power_crawls_slower(bdouble, field, factor):
    changed = preset("b-double-9", **{field: getattr(bdouble, field) * factor})
    grades = np.array([0.02, 0.05, 0.08])
    assert np.all(crawl_speed(changed, grades) < crawl_speed(bdouble, grades))


def test_crawl_speed_decreases_with_grade(bdouble):
    v = crawl_speed(bdouble, np.linspace(0, 0.12, 25))
    assert np.all(np.diff(v) < 0)


def test_beyond_gradeability_crawl_speed_is_zero(bdouble):
    # traction limit μ·m_drive·g/(m·g) ≈ 0.16: on a 30 % grade the B-double cannot move
    assert crawl_speed(bdouble, 0.30) == 0.0


def test_fleet_vectorisation_matches_single_trucks():
    trucks = [preset("semi-6"), preset("b-double-9"), preset("ab-triple-14")]
    stacked = crawl_speed(stack_trucks(trucks), 0.06)
    assert np.allclose(stacked, [crawl_speed(t, 0.06) for t in trucks])


@pytest.mark.parametrize("field, value", [
    ("mass_kg", 0), ("power_kw", -1), ("efficiency", 1.2), ("efficiency", 0), ("axles", 1),
    ("axles", 2.5), ("drag_area_m2", -1), ("mass_factor", 0.9), ("drive_axle_load_kg", 1e6),
    ("length_m", 0), ("max_speed_kmh", 0), ("mass_kg", float("nan")), ("power_kw", "400"),
])
def test_non_physical_values_name_the_field(field, value):
    with pytest.raises(InputError, match=field):
        preset("b-double-9", **{field: value})


def test_truck_spec_is_frozen(bdouble):
    with pytest.raises(AttributeError):
        bdouble.mass_kg = 1
    assert isinstance(bdouble, TruckSpec)
    assert bdouble.power_to_mass_kw_per_t == pytest.approx(6.4)


def test_engine_load(bdouble):
    from hvsumo.dynamics import engine_load

    v, g = np.array([10.0, 20.0, 27.0]), np.array([0.08, 0.03, 0.0])
    at_full = full_throttle_acceleration(bdouble, v, g)
    assert np.allclose(engine_load(bdouble, v, g, at_full), 1.0)  # full throttle
    # holding 100 km/h on the flat, where the B-double barely balances: nearly all its power
    assert 0.95 < engine_load(bdouble, 100 * KMH, 0.0, 0.0) <= 1.0
    assert engine_load(bdouble, 25.0, -0.06, 0.0) == 0.0  # coasting down a 6 % grade
    # at half the full-throttle acceleration (36 km/h on 3 %, below its 48 km/h crawl speed)
    a_full = full_throttle_acceleration(bdouble, 10.0, 0.03)
    assert a_full > 0 and 0 < engine_load(bdouble, 10.0, 0.03, 0.5 * a_full) < 1


def test_crawl_speed_broadcasts_trucks_against_grades():
    # (n, 1) trucks × (1, g) grades → (n, g), each entry its own truck and grade
    trucks = [preset("semi-6"), preset("b-double-9")]
    grades = np.array([0.0, 0.05, 0.08])
    table = crawl_speed(stack_trucks(trucks, column=True), grades[None, :])
    assert table.shape == (2, 3)
    assert np.allclose(table[1], crawl_speed(trucks[1], grades))
