"""Full-throttle longitudinal dynamics of a heavy vehicle on grade.

The paper's Eq. (3), m_e·a = F_T − F_D − F_R − F_G, with the force terms of Rakha et al. (2001),
"Vehicle dynamics model for predicting maximum truck acceleration levels", J. Transp. Eng.
127(5):418-425, doi:10.1061/(ASCE)0733-947X(2001)127:5(418), written in SI units.

All functions are vectorised: *speed* and *grade* broadcast against each other and against the
fields of *truck*, which is a :class:`TruckSpec` or the arrays of :func:`stack_trucks` (one entry
per truck), so a fleet is solved in one call.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.errors import InputError

#: Standard gravity g [m/s²].
GRAVITY = 9.80665
#: Altitude coefficient of the air-density factor C_h = 1 − 8.5e−5·H [1/m] (Rakha et al. 2001).
ALTITUDE_COEFFICIENT = 8.5e-5
#: Speed below which a force is taken at this speed (no P/v at standstill: there the tractive
#: force is the traction (adhesion) limit, and hvsumo.braking's engine brake its cap) [m/s].
_TINY_SPEED = 1e-9
#: A truck slower than this that cannot accelerate on its grade has stalled [m/s].
STALL_SPEED = 0.1


@dataclass(frozen=True)
class TruckSpec:
    """A heavy vehicle combination, in the units its name says.

    Parameters
    ----------
    name : str
        Label (a preset name or the user's).
    mass_kg : float
        Gross combination mass m [kg].
    power_kw : float
        Rated engine power P [kW].
    axles : int
        Number of axles N [-] (Nord2000 rolling-noise term 10·lg(N/4)).
    length_m : float
        Overall length [m]; the grade force uses the chord grade over it.
    efficiency : float
        Driveline efficiency η [-], 0 < η ≤ 1.
    drag_area_m2 : float
        Aerodynamic drag area C_d·A [m²].
    air_density_kgm3 : float
        Air density at sea level ρ [kg/m³].
    altitude_m : float
        Altitude H [m] of the altitude factor C_h = 1 − 8.5e−5·H.
    rolling_cr : float
        Road-surface rolling coefficient C_r [-] (1.25 good … 1.75 fair … 2.25 poor asphalt).
    rolling_c2 : float
        Tyre rolling coefficient c2 [1/(km/h)] (radial tyres 0.0328).
    rolling_c3 : float
        Tyre rolling coefficient c3 [-] (radial tyres 4.575).
    mass_factor : float
        Effective over static mass m_e/m = 1 + δ [-] (driveline inertia), ≥ 1.
    traction_mu : float
        Tyre/road adhesion coefficient μ [-] of the traction limit μ·m_drive·g.
    drive_axle_load_kg : float
        Mass on the driven axles m_drive [kg], ≤ mass_kg.
    max_speed_kmh : float
        Cruise (limiter) speed [km/h]: full throttle only below it (ADR 65: 100 km/h).
    engine_brake_kw : float
        Retarding power of the engine (compression) brake P_eb [kW], ≥ 0 (0: none), taken at the
        wheels (see :mod:`hvsumo.braking`). Heavy-duty engine brakes retard 60-100 % of rated
        power; the default 320 kW is 0.8 × the default-class 400 kW engine (the presets use
        0.8 × their own power, :mod:`hvsumo.fleet`): set it with ``power_kw``.
    rolling_source_height_m : float
        Height of the rolling (tyre–road) noise source above the road [m], in [0, 2]. Default
        0.01 m: the lower point source of Harmonoise/Nord2000, at the tyre–road contact (which
        holds 80 % of rolling noise, and 20 % of propulsion noise, in that two-source model).
        The height of the rolling part's point source in a run's propagation.
    engine_source_height_m : float
        Height of the engine (propulsion) noise source above the road [m], in [0, 6]. Default
        3.66 m: FHWA TNM's upper heavy-truck subsource (12 ft, about half of a heavy truck's
        source strength, exhaust stack height), taken for the vertical exhaust stack of an
        Australian prime mover (hvsumo's assumption; Harmonoise/Nord2000 would put 80 % of
        propulsion noise at 0.75 m instead). The height of the engine part's point source in
        a run's propagation.
    """

    name: str
    mass_kg: float
    power_kw: float
    axles: int
    length_m: float
    efficiency: float = 0.858
    drag_area_m2: float = 8.45
    air_density_kgm3: float = 1.2256
    altitude_m: float = 200.0
    rolling_cr: float = 1.75
    rolling_c2: float = 0.0328
    rolling_c3: float = 4.575
    mass_factor: float = 1.05
    traction_mu: float = 0.6
    drive_axle_load_kg: float = 16500.0
    max_speed_kmh: float = 100.0
    engine_brake_kw: float = 320.0
    rolling_source_height_m: float = 0.01
    engine_source_height_m: float = 3.66

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "name":
                if not isinstance(value, str) or not value:
                    raise InputError(f"name: expected a non-empty string, got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"{f.name}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise InputError(f"{f.name}: expected a finite number, got {value!r}")
        checks = [
            ("mass_kg", self.mass_kg > 0, "> 0"),
            ("power_kw", self.power_kw > 0, "> 0"),
            ("axles", float(self.axles).is_integer() and self.axles >= 2, "a whole number ≥ 2"),
            ("length_m", 0 < self.length_m <= 100, "in (0, 100]"),
            ("efficiency", 0 < self.efficiency <= 1, "in (0, 1]"),
            ("drag_area_m2", self.drag_area_m2 >= 0, "≥ 0"),
            ("air_density_kgm3", 0 < self.air_density_kgm3 < 2, "in (0, 2)"),
            ("altitude_m", -500 <= self.altitude_m <= 5000, "in [-500, 5000]"),
            ("rolling_cr", self.rolling_cr >= 0, "≥ 0"),
            ("rolling_c2", self.rolling_c2 >= 0, "≥ 0"),
            ("rolling_c3", self.rolling_c3 >= 0, "≥ 0"),
            ("mass_factor", 1 <= self.mass_factor <= 2, "in [1, 2]"),
            ("traction_mu", 0 < self.traction_mu <= 1.5, "in (0, 1.5]"),
            ("drive_axle_load_kg", 0 < self.drive_axle_load_kg <= self.mass_kg,
             f"in (0, mass_kg = {self.mass_kg}]"),
            ("max_speed_kmh", 0 < self.max_speed_kmh <= 200, "in (0, 200]"),
            ("engine_brake_kw", self.engine_brake_kw >= 0, "≥ 0"),
            ("rolling_source_height_m", 0 <= self.rolling_source_height_m <= 2, "in [0, 2]"),
            ("engine_source_height_m", 0 <= self.engine_source_height_m <= 6, "in [0, 6]"),
        ]
        for name, ok, expected in checks:
            if not ok:
                raise InputError(f"{name}: expected {expected}, got {getattr(self, name)!r}")

    @property
    def power_to_mass_kw_per_t(self) -> float:
        """Power-to-mass ratio [kW/t] (the paper's truck: 6.4)."""
        return self.power_kw / (self.mass_kg / 1000.0)

    @property
    def max_speed(self) -> float:
        """Cruise speed [m/s]."""
        return self.max_speed_kmh / 3.6


#: The numeric fields of TruckSpec, in declaration order.
NUMERIC_FIELDS = tuple(f.name for f in fields(TruckSpec) if f.name != "name")


def stack_trucks(trucks: Sequence[TruckSpec], column: bool = False) -> SimpleNamespace:
    """Stack the numeric fields of *trucks* into float arrays of shape (n,), or (n, 1) with
    *column* (to broadcast against per-truck rows of speeds).

    The result has the attributes of a TruckSpec (and ``max_speed`` [m/s]), so every function of
    this module accepts it and evaluates all trucks at once.
    """
    shape = (-1, 1) if column else (-1,)
    arrays = {name: np.array([getattr(t, name) for t in trucks], dtype=float).reshape(shape)
              for name in NUMERIC_FIELDS}
    return SimpleNamespace(**arrays, max_speed=arrays["max_speed_kmh"] / 3.6)


def _angle(grade: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(cos θ, sin θ) of θ = atan(grade)."""
    g = np.asarray(grade, dtype=float)
    hyp = np.sqrt(1.0 + g * g)
    return 1.0 / hyp, g / hyp


def tractive_force(truck, speed: ArrayLike) -> np.ndarray:
    """Full-throttle tractive force F_T [N].

    F_T = min(η·P / v, μ·m_drive·g) (Rakha et al. 2001, Eqs. 1-2): constant power at the wheels,
    capped by tyre/road adhesion on the driven axles, which alone acts at standstill.

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
    speed : array_like
        Speed v [m/s], ≥ 0.
    """
    v = np.asarray(speed, dtype=float)
    with np.errstate(divide="ignore"):
        power_limited = truck.efficiency * truck.power_kw * 1e3 / np.maximum(v, _TINY_SPEED)
    return np.minimum(power_limited, truck.traction_mu * truck.drive_axle_load_kg * GRAVITY)


def aerodynamic_drag(truck, speed: ArrayLike) -> np.ndarray:
    """Aerodynamic drag F_D = ½·ρ·C_h·C_d·A·v² [N], C_h = 1 − 8.5e−5·H (Rakha et al. 2001, Eq. 3).

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
    speed : array_like
        Speed v [m/s].
    """
    v = np.asarray(speed, dtype=float)
    altitude_factor = 1.0 - ALTITUDE_COEFFICIENT * truck.altitude_m
    return 0.5 * truck.air_density_kgm3 * altitude_factor * truck.drag_area_m2 * v * v


def rolling_resistance(truck, speed: ArrayLike, grade: ArrayLike) -> np.ndarray:
    """Rolling resistance F_R = m·g·cos θ·C_r·(c2·v_kmh + c3)/1000 [N] (Rakha et al. 2001, Eq. 4).

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
    speed : array_like
        Speed v [m/s] (the coefficient c2 is per km/h: v_kmh = 3.6·v).
    grade : array_like
        Grade [-] as a fraction, θ = atan(grade).
    """
    cos, _ = _angle(grade)
    v_kmh = 3.6 * np.asarray(speed, dtype=float)
    coefficient = truck.rolling_cr * (truck.rolling_c2 * v_kmh + truck.rolling_c3) / 1000.0
    return truck.mass_kg * GRAVITY * cos * coefficient


def grade_resistance(truck, grade: ArrayLike) -> np.ndarray:
    """Grade resistance F_G = m·g·sin θ [N], θ = atan(grade); negative downhill.

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
    grade : array_like
        Grade [-] as a fraction (8 % → 0.08).
    """
    _, sin = _angle(grade)
    return truck.mass_kg * GRAVITY * sin


def full_throttle_acceleration(truck, speed: ArrayLike, grade: ArrayLike) -> np.ndarray:
    """Acceleration under full throttle, a = (F_T − F_D − F_R − F_G) / m_e [m/s²] (paper Eq. 3).

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
        m_e = mass_factor · mass_kg.
    speed : array_like
        Speed v [m/s], ≥ 0.
    grade : array_like
        Grade [-] as a fraction.

    Returns
    -------
    numpy.ndarray
        a [m/s²]; negative where the engine cannot hold the speed on that grade. Equal to the sum
        of :func:`tractive_force`, :func:`aerodynamic_drag`, :func:`rolling_resistance` and
        :func:`grade_resistance` over m_e, evaluated through :class:`AccelerationCoefficients`.
    """
    cos, sin = _angle(grade)
    return AccelerationCoefficients.of(truck).acceleration(speed, cos, sin)


@dataclass(frozen=True)
class AccelerationCoefficients:
    """The forces of Eq. (3) divided by m_e, folded into per-truck constants (arrays for fleets).

    a = min(k_power / v, k_traction) − k_drag·v² − cos θ·k_rolling·(c2·3.6·v + c3) − sin θ·k_grade

    with k_power = η·P/m_e, k_traction = μ·m_drive·g/m_e, k_drag = ½·ρ·C_h·C_d·A/m_e,
    k_rolling = C_r·g·m/(1000·m_e), k_grade = g·m/m_e. The fleet solver evaluates this form in its
    inner loop; it is algebraically the same as the force functions above.
    """

    k_power: np.ndarray
    k_traction: np.ndarray
    k_drag: np.ndarray
    k_rolling: np.ndarray
    c2_per_ms: np.ndarray
    c3: np.ndarray
    k_grade: np.ndarray

    @classmethod
    def of(cls, truck) -> AccelerationCoefficients:
        """Coefficients of a TruckSpec or of stacked trucks."""
        m_e = truck.mass_factor * truck.mass_kg
        altitude_factor = 1.0 - ALTITUDE_COEFFICIENT * truck.altitude_m
        return cls(
            k_power=np.asarray(truck.efficiency * truck.power_kw * 1e3 / m_e),
            k_traction=np.asarray(truck.traction_mu * truck.drive_axle_load_kg * GRAVITY / m_e),
            k_drag=np.asarray(0.5 * truck.air_density_kgm3 * altitude_factor
                              * truck.drag_area_m2 / m_e),
            k_rolling=np.asarray(truck.rolling_cr * GRAVITY / (1000.0 * truck.mass_factor)),
            c2_per_ms=np.asarray(3.6 * truck.rolling_c2),
            c3=np.asarray(truck.rolling_c3, dtype=float),
            k_grade=np.asarray(GRAVITY / truck.mass_factor),
        )

    def take(self, index: ArrayLike) -> AccelerationCoefficients:
        """The coefficients of trucks *index* (of a stacked fleet), e.g. one entry per vehicle."""
        return AccelerationCoefficients(**{f.name: getattr(self, f.name)[index]
                                           for f in fields(self)})

    @cached_property
    def coasting(self) -> AccelerationCoefficients:
        """These coefficients with no tractive force (k_power = k_traction = 0), so that
        :meth:`acceleration` gives the coasting a = −(F_D + F_R + F_G)/m_e (computed once per
        object)."""
        return AccelerationCoefficients(**{
            f.name: np.zeros_like(np.asarray(getattr(self, f.name), float))
            if f.name in ("k_power", "k_traction") else getattr(self, f.name)
            for f in fields(self)})

    def traction(self, speed: ArrayLike) -> np.ndarray:
        """Available tractive force over effective mass F_T/m_e [m/s²] at speed [m/s]."""
        v = np.asarray(speed, dtype=float)
        return np.minimum(self.k_power / np.maximum(v, _TINY_SPEED), self.k_traction)

    def acceleration(self, speed: ArrayLike, cos: ArrayLike, sin: ArrayLike) -> np.ndarray:
        """a [m/s²] at speed [m/s] on a grade of angle θ given as cos θ and sin θ."""
        v = np.asarray(speed, dtype=float)
        traction = self.traction(v)
        drag = self.k_drag * v * v
        rolling = cos * (self.k_rolling * (self.c2_per_ms * v + self.c3))
        return traction - drag - rolling - sin * self.k_grade


def crawl_speed(truck, grade: ArrayLike, iterations: int = 60) -> np.ndarray:
    """Crawl (maximum sustainable) speed under full throttle: the v > 0 where a(v, grade) = 0.

    a(v) decreases strictly with v (power-limited traction falls as 1/v, drag and rolling
    resistance grow), so the root is unique and found by vectorised bisection on [0, 100] m/s.

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
    grade : array_like
        Grade [-] as a fraction.
    iterations : int
        Bisection steps (60 resolve 100 m/s to < 1e-16 m/s).

    Returns
    -------
    numpy.ndarray
        Balance speed [m/s], not capped by the truck's max speed. 0 where the truck cannot hold any
        speed on that grade (a(0⁺) ≤ 0: the grade exceeds its gradeability and it stalls).
    """
    shape = np.broadcast(np.asarray(grade), np.asarray(truck.mass_kg)).shape
    lo = np.zeros(shape)
    hi = np.full(shape, 100.0)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        accelerating = full_throttle_acceleration(truck, mid, grade) > 0
        lo = np.where(accelerating, mid, lo)
        hi = np.where(accelerating, hi, mid)
    stalled = full_throttle_acceleration(truck, 0.0, grade) <= 0
    return np.where(stalled, 0.0, 0.5 * (lo + hi))


def engine_load(truck, speed: ArrayLike, grade: ArrayLike, acceleration: ArrayLike) -> np.ndarray:
    """Engine load: the tractive force used over the full-throttle tractive force [-], in [0, 1].

    load = (F_D + F_R + F_G + m_e·a) / F_T = 1 − (a_full − a)·m_e / F_T, where a_full is
    :func:`full_throttle_acceleration` and a the acceleration actually driven: 1 at full throttle,
    below 1 while holding the cruise speed or held back by traffic, 0 when coasting downhill.

    Parameters
    ----------
    truck : TruckSpec, stacked trucks, or AccelerationCoefficients
    speed : array_like
        Speed v [m/s].
    grade : array_like
        Grade [-].
    acceleration : array_like
        Acceleration driven a [m/s²].
    """
    c = truck if isinstance(truck, AccelerationCoefficients) else AccelerationCoefficients.of(truck)
    cos, sin = _angle(grade)
    a_full = c.acceleration(speed, cos, sin)
    load = 1.0 - (a_full - np.asarray(acceleration, dtype=float)) / c.traction(speed)
    return np.clip(load, 0.0, 1.0)


def full_throttle_step(coefficients: AccelerationCoefficients, speed: ArrayLike, grade: ArrayLike,
                       step_s: float, max_speed: ArrayLike, ballistic: bool = False
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Speed after one time step at full throttle, consistent with SUMO's position update.

    The speed change obeys the work-energy balance over the distance the simulator moves the
    vehicle in the step, v₁² − v₀² = 2·a·Δx, with a evaluated at the step's mean speed
    (one predictor-corrector pass):

    * Euler (SUMO's default, Δx = v₁·Δt): v₁ = a·Δt + sqrt((a·Δt)² + v₀²);
    * ballistic (Δx = (v₀ + v₁)/2·Δt): v₁ = v₀ + a·Δt.

    Parameters
    ----------
    coefficients : AccelerationCoefficients
        One entry per vehicle (see :meth:`AccelerationCoefficients.take`).
    speed : array_like
        Current speed v₀ [m/s].
    grade : array_like
        Chord grade under each vehicle [-].
    step_s : float
        Time step Δt [s].
    max_speed : array_like
        Cruise speed [m/s]; the result is capped to it.
    ballistic : bool
        Whether SUMO runs with ``--step-method.ballistic``.

    Returns
    -------
    speed : numpy.ndarray
        v₁ [m/s], in [0, max_speed].
    full_throttle : numpy.ndarray
        bool: the truck needs full throttle (the uncapped v₁ is below its max speed).
    """
    v0 = np.asarray(speed, dtype=float)
    cos, sin = _angle(grade)
    v1 = step_speed(coefficients, v0, cos, sin, step_s, ballistic)
    return np.minimum(v1, max_speed), v1 < max_speed


def step_speed(coefficients: AccelerationCoefficients, v0: np.ndarray, cos: ArrayLike,
               sin: ArrayLike, step_s: float, ballistic: bool = False) -> np.ndarray:
    """Speed v₁ [m/s] after one step under the acceleration of *coefficients* (uncapped).

    The work-energy balance of :func:`full_throttle_step` over the distance SUMO moves the
    vehicle, with a(v) = ``coefficients.acceleration`` evaluated at v₀ (predictor) and then at
    the step's mean speed (v₀ + v₁)/2 (corrector): Euler v₁ = a·Δt + sqrt((a·Δt)² + v₀²),
    ballistic v₁ = max(v₀ + a·Δt, 0). *v0* [m/s] and the grade's *cos*, *sin* broadcast
    against the coefficients (:attr:`AccelerationCoefficients.coasting`: the coasting step).
    """
    def advance(a):
        if ballistic:
            return np.maximum(v0 + a * step_s, 0.0)
        a_dt = a * step_s
        return a_dt + np.sqrt(a_dt * a_dt + v0 * v0)

    v1 = advance(coefficients.acceleration(v0, cos, sin))
    return advance(coefficients.acceleration(0.5 * (v0 + v1), cos, sin))
