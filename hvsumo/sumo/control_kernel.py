"""The controller's arithmetic of one step, compiled: :func:`~hvsumo.braking.drive_step` and the
desired speed, truck by truck.

:class:`~hvsumo.sumo.control.TruckController` calls :func:`control_step` once per SUMO step
with the speeds and slopes of its trucks. It evaluates, for each truck, the equations of
:func:`hvsumo.braking.drive_step` (the full-throttle and the coasting step of
:func:`hvsumo.dynamics.step_speed`, the cap, the brakes' power and its split of
:func:`hvsumo.braking.brake_split`) and the controller's desired speed (the crawl-speed table,
read linearly), in the same order of operations; ``tests/test_control_kernel.py`` holds it to
those numpy functions. Those stay the documented model.

Why compiled: on a dozen trucks the numpy functions cost about 140 calls of numpy per step, each
about a microsecond of call overhead whatever the arrays' length: about 1 s of SUMO's stepping
in the bundled interchange hour (7,200 steps), against a few microseconds per step here. The
loop is C (``_control_step.c``, a CPython extension built with the package: a C compiler at
install, no compiler or cache at run time), so the stepping process imports it in a millisecond.
"""

from __future__ import annotations

import numpy as np

from hvsumo.braking import DriveCoefficients
from hvsumo.dynamics import _TINY_SPEED
from hvsumo.sumo import _control_step

#: Columns of the per-truck matrix of :func:`truck_columns` (one row per controlled truck).
COLUMNS = ("k_power", "k_traction", "k_drag", "k_rolling", "c2_per_ms", "c3", "k_grade",
           "effective_mass_kg", "engine_brake_w", "traction_limit_n", "max_speed", "table_row")


def truck_columns(coefficients: DriveCoefficients, max_speed: np.ndarray,
                  table_row: np.ndarray) -> np.ndarray:
    """The per-truck constants of :func:`control_step`, one row per truck, :data:`COLUMNS`.

    Parameters
    ----------
    coefficients : DriveCoefficients
        One entry per truck (:meth:`DriveCoefficients.take`).
    max_speed : numpy.ndarray
        Each truck's limiter speed [m/s].
    table_row : numpy.ndarray
        Where each truck's type starts in the flat crawl-speed table (an index).
    """
    m = coefficients.motion
    return np.column_stack([m.k_power, m.k_traction, m.k_drag, m.k_rolling, m.c2_per_ms, m.c3,
                            m.k_grade, coefficients.effective_mass_kg,
                            coefficients.engine_brake_w, coefficients.traction_limit_n,
                            max_speed, table_row]).astype(float)


def control_step(speed, slope_deg, trucks, command, desired, descent_speed, step_s, ballistic,
                 max_deceleration, held_back_tolerance, crawl_table, grade_0, grade_step,
                 n_grades, desired_speed_step):
    """One step of the controller's arithmetic for n trucks (all arrays of length n,
    C-contiguous float64; a ValueError names an array of another type or length).

    Parameters
    ----------
    speed, slope_deg : numpy.ndarray
        SUMO's speed [m/s] and chord slope [deg] of each truck.
    trucks : numpy.ndarray
        (n, len(COLUMNS)) constants of :func:`truck_columns`.
    command : numpy.ndarray
        Last commanded speed [m/s] (inf: none yet).
    desired : numpy.ndarray
        Desired speed SUMO has [m/s] (−inf: none yet); updated in place where told again.
    descent_speed : float
        Heavy vehicles' speed on a downgrade [m/s] (inf: none).
    step_s, ballistic, max_deceleration
        As :func:`hvsumo.braking.drive_step`.
    held_back_tolerance : float
        A speed this far below the command was cut by car-following [m/s].
    crawl_table : numpy.ndarray
        Crawl speeds capped at the limiter, per type and grade, flat (TruckController).
    grade_0, grade_step : float
        The table's first grade and its step [-].
    n_grades : int
        Grades per type (each type's row has one more entry, its last value repeated).
    desired_speed_step : float
        The desired speed is told again when it moved by more [m/s].

    Returns
    -------
    v_next : numpy.ndarray
        Speed to command [m/s] (drive_step's v₁).
    full_throttle, held_back, retell, command_changed : numpy.ndarray
        bool: drive_step's flag; the truck was slower than its last command; its desired
        speed (the new value in *desired*) must be told to SUMO; *v_next* differs from its
        last command (SUMO holds a command until it is changed, so only these are told).
    engine_kw, service_kw : numpy.ndarray
        Engine-brake and service-brake power of the step [kW].
    """
    n = len(speed)
    v_next = np.empty(n)
    flags = np.empty((4, n), np.bool_)
    power_kw = np.empty((2, n))
    full_throttle, held_back, retell, command_changed = flags
    engine_kw, service_kw = power_kw
    _control_step.control_step(
        speed, slope_deg, trucks, command, desired, crawl_table, v_next, full_throttle,
        held_back, retell, command_changed, engine_kw, service_kw, _TINY_SPEED, descent_speed,
        step_s, ballistic, max_deceleration, held_back_tolerance, grade_0, grade_step, n_grades,
        desired_speed_step)
    return v_next, full_throttle, held_back, retell, command_changed, engine_kw, service_kw
