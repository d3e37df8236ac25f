"""The controller's compiled step against the numpy model it evaluates (hvsumo.braking.drive_step,
hvsumo.dynamics.full_throttle_step) and the controller's desired-speed rule."""

import numpy as np
import pytest

from hvsumo.braking import SERVICE_DECELERATION, DriveCoefficients, drive_step
from hvsumo.dynamics import AccelerationCoefficients, crawl_speed, full_throttle_step, stack_trucks
from hvsumo.fleet import PRESETS
from hvsumo.sumo.control import (
    DESIRED_GRADE_STEP,
    DESIRED_GRADES,
    DESIRED_SPEED_STEP,
    HELD_BACK_TOLERANCE,
)
from hvsumo.sumo.control_kernel import control_step, truck_columns

STEP_S = 0.5
DESCENT = 60 / 3.6
TRUCKS = list(PRESETS.values())


def _crawl_table():
    # as TruckController builds it: per type, min(crawl speed, limiter) over DESIRED_GRADES and
    # the last value once more
    table = np.array([np.minimum(crawl_speed(s, DESIRED_GRADES), s.max_speed) for s in TRUCKS])
    return np.concatenate([table, table[:, -1:]], axis=1).ravel()


def _kernel(index, speed, slope_deg, command, desired, ballistic=False, descent=DESCENT):
    fleet = DriveCoefficients.of(stack_trucks(TRUCKS))
    max_speed = np.array([t.max_speed for t in TRUCKS])[index]
    columns = truck_columns(fleet.take(index), max_speed, index * (len(DESIRED_GRADES) + 1))
    return control_step(speed, slope_deg, columns, command, desired, descent, STEP_S, ballistic,
                        SERVICE_DECELERATION, HELD_BACK_TOLERANCE, _crawl_table(),
                        DESIRED_GRADES[0], DESIRED_GRADE_STEP, len(DESIRED_GRADES),
                        DESIRED_SPEED_STEP)


@pytest.mark.parametrize("ballistic", [False, True])
def test_kernel_is_drive_step(ballistic):
    # every branch of drive_step: full throttle up a grade, part throttle at the limiter,
    # coasting, braking to the descent speed from above it, standing still; drive_step is the
    # documented model, the kernel its compiled form: equal to rounding
    rng = np.random.default_rng(7)
    n = 400
    index = rng.integers(0, len(TRUCKS), n)
    speed = np.concatenate([[0.0, 0.0, 30.0], rng.uniform(0, 30, n - 3)])
    slope_deg = np.degrees(np.arctan(np.concatenate([[0.08, -0.08, -0.07],
                                                     rng.uniform(-0.10, 0.10, n - 3)])))
    v_next, full, held, _, changed, engine_kw, service_kw = _kernel(
        index, speed, slope_deg, np.full(n, np.inf), np.full(n, -np.inf), ballistic)
    grade = np.tan(np.radians(slope_deg))
    fleet = DriveCoefficients.of(stack_trucks(TRUCKS))
    max_speed = np.array([t.max_speed for t in TRUCKS])[index]
    ref = drive_step(fleet.take(index), speed, grade, STEP_S, max_speed,
                     np.where(grade < 0, DESCENT, np.inf), ballistic)
    assert ref.braking.any() and ref.full_throttle.any() and not ref.full_throttle.all()
    np.testing.assert_allclose(v_next, ref.speed, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(full, ref.full_throttle)
    np.testing.assert_allclose(engine_kw, ref.engine_brake_w / 1e3, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(service_kw, ref.service_brake_w / 1e3, rtol=1e-9, atol=1e-9)
    # no command yet (inf): a truck's first step, which SUMO's insertion set, is not counted
    # as driven at full throttle
    assert held.all() and changed.all()


def test_kernel_uphill_is_full_throttle_step():
    # uphill and on the flat drive_step is the paper's full throttle up to the limiter
    index = np.array([0, 1, 2, 3, 4])
    speed = np.array([5.0, 12.0, 20.0, 24.0, 27.0])
    grade = np.array([0.086, 0.05, 0.02, 0.0, 0.0])
    v_next, full, *_ = _kernel(index, speed, np.degrees(np.arctan(grade)),
                               np.full(5, np.inf), np.full(5, -np.inf))
    coefficients = AccelerationCoefficients.of(stack_trucks(TRUCKS)).take(index)
    max_speed = np.array([t.max_speed for t in TRUCKS])[index]
    ref, flag = full_throttle_step(coefficients, speed, grade, STEP_S, max_speed)
    np.testing.assert_allclose(v_next, ref, rtol=1e-12)
    np.testing.assert_array_equal(full, flag)


def test_kernel_desired_speed_and_held_back():
    # the desired speed (SUMO's maxSpeed) is min(crawl speed, limiter) on the grade, at least
    # the command, at most the descent speed downhill; told again only when it moved by more
    # than DESIRED_SPEED_STEP or the command passes it; held back: slower than the last command
    index = np.array([0, 0, 1])
    grade = np.array([0.06, -0.05, 0.0])
    speed = np.array([10.0, 20.0, 15.0])
    told = TRUCKS[1].max_speed + 0.05  # on the flat its limiter: within DESIRED_SPEED_STEP
    desired = np.array([-np.inf, -np.inf, told])
    command = np.array([10.5, 20.0, 15.0])
    v_next, _, held, retell, *_ = _kernel(index, speed, np.degrees(np.arctan(grade)), command,
                                          desired)
    crawl_up = min(float(crawl_speed(TRUCKS[0], 0.06)), TRUCKS[0].max_speed)
    assert desired[0] == pytest.approx(max(v_next[0], crawl_up), rel=1e-6)
    assert desired[1] == pytest.approx(max(v_next[1], DESCENT))
    assert retell.tolist() == [True, True, False] and desired[2] == told
    assert held.tolist() == [True, False, False]


def test_a_truck_at_its_limiter_keeps_its_command():
    # SUMO holds a command until it is changed (shared reference, sumo_notes): the kernel
    # flags only the commands that changed, and a truck cruising at its limiter on the flat
    # with that command keeps it
    limiter = TRUCKS[1].max_speed
    index = np.array([1, 1])
    speed = np.array([limiter, 15.0])
    command = np.array([limiter, 15.0])
    v_next, *_, changed, _, _ = _kernel(index, speed, np.zeros(2), command, np.full(2, limiter))
    assert v_next[0] == limiter and v_next[1] > 15.0
    assert changed.tolist() == [False, True]


def test_kernel_names_a_wrong_array():
    # the C loop reads raw buffers: an array of another type or length is refused by name, never
    # read past its end
    n = 3
    index = np.zeros(n, int)
    good = np.full(n, 10.0)
    with pytest.raises(ValueError, match=r"speed: expected items of format 'd', got format 'f'"):
        _kernel(index, good.astype(np.float32), good * 0, np.full(n, np.inf), np.full(n, -np.inf))
    with pytest.raises(ValueError, match=r"slope_deg: expected 3 items"):
        _kernel(index, good, good[:2] * 0, np.full(n, np.inf), np.full(n, -np.inf))
