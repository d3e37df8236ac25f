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
in the bundled interchange hour (7,200 steps), against a few microseconds per step here. numba
compiles the kernel on its first call and caches it beside this file (or, where that folder is
read-only, in the user's cache folder), so later runs load it in a fraction of a second; the
stepping process loads it while the run prepares its job (:func:`warm_up`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hvsumo.braking import DriveCoefficients
from hvsumo.dynamics import _TINY_SPEED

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


@njit(cache=True, nogil=True)
def _acceleration(k, v, cos, sin, traction):
    """a [m/s²] of truck row *k* at speed v [m/s] (AccelerationCoefficients.acceleration);
    *traction* False: coasting, no tractive force (AccelerationCoefficients.coasting)."""
    pull = min(k[0] / max(v, _TINY_SPEED), k[1]) if traction else 0.0
    return pull - k[2] * v * v - cos * (k[3] * (k[4] * v + k[5])) - sin * k[6]


@njit(cache=True, nogil=True)
def _step_speed(k, v0, cos, sin, traction, step_s, ballistic):
    """v₁ [m/s] of hvsumo.dynamics.step_speed: predictor at v₀, corrector at (v₀ + v₁)/2."""
    v1 = v0
    for mean in (False, True):
        a = _acceleration(k, 0.5 * (v0 + v1) if mean else v0, cos, sin, traction)
        if ballistic:
            v1 = max(v0 + a * step_s, 0.0)
        else:
            a_dt = a * step_s
            v1 = a_dt + math.sqrt(a_dt * a_dt + v0 * v0)
    return v1


@njit(cache=True, nogil=True)
def control_step(speed, slope_deg, trucks, command, desired, descent_speed, step_s, ballistic,
                 max_deceleration, held_back_tolerance, crawl_table, grade_0, grade_step,
                 n_grades, desired_speed_step):
    """One step of the controller's arithmetic for n trucks (all arrays of length n).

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
    n = speed.shape[0]
    v_next = np.empty(n)
    full_throttle = np.empty(n, np.bool_)
    held_back = np.empty(n, np.bool_)
    retell = np.empty(n, np.bool_)
    command_changed = np.empty(n, np.bool_)
    engine_kw = np.zeros(n)
    service_kw = np.zeros(n)
    for i in range(n):
        k = trucks[i]
        v0 = speed[i]
        g = math.tan(math.radians(slope_deg[i]))
        hyp = math.sqrt(1.0 + g * g)
        cos, sin = 1.0 / hyp, g / hyp
        target = descent_speed if g < 0 else np.inf
        cap = min(k[10], target)
        v_full = _step_speed(k, v0, cos, sin, True, step_s, ballistic)
        v_coast = _step_speed(k, v0, cos, sin, False, step_s, ballistic)
        allowed = max(cap, v0 - max_deceleration * step_s)
        if not g < 0:
            allowed = max(allowed, v_coast)
        v1 = min(max(v_coast, min(v_full, cap)), allowed)
        if v_coast > allowed:  # braking: what the step's energy balance leaves to the brakes
            moved = 0.5 * (v0 + v1) if ballistic else v1
            a_coast = _acceleration(k, 0.5 * (v0 + v1), cos, sin, False)
            power = max(k[7] * (a_coast * moved - (v1 * v1 - v0 * v0) / (2.0 * step_s)), 0.0)
            force = max(power / max(moved, _TINY_SPEED), 0.0)
            engine_force = min(force, min(k[8] / max(moved, _TINY_SPEED), k[9]))
            engine = min(engine_force * moved, power)
            engine_kw[i], service_kw[i] = engine / 1e3, (power - engine) / 1e3
        v_next[i] = v1
        full_throttle[i] = v_full < cap
        held_back[i] = v0 < command[i] - held_back_tolerance
        command_changed[i] = v1 != command[i]
        # the desired speed: the crawl speed on this grade (at most the limiter), at most the
        # target, at least the command
        position = min(max((g - grade_0) / grade_step, 0.0), n_grades - 1)
        low = int(position)
        w = position - low
        at = int(k[11]) + low
        crawl = (1 - w) * crawl_table[at] + w * crawl_table[at + 1]
        wanted = max(v1, min(crawl, target))
        retell[i] = abs(wanted - desired[i]) > desired_speed_step or v1 > desired[i]
        if retell[i]:
            desired[i] = wanted
    return v_next, full_throttle, held_back, retell, command_changed, engine_kw, service_kw


def warm_up() -> None:
    """Compile or load :func:`control_step` (the stepping process calls this ahead of its job)."""
    one = np.ones(1)
    control_step(one, one, np.ones((1, len(COLUMNS))), one.copy(), one.copy(), np.inf, 1.0,
                 False, 1.0, 1e-6, np.ones(2), 0.0, 1.0, 1, 0.1)
