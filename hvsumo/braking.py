"""The descent: how hard a heavy vehicle must brake on a downgrade, and with which brakes.

On a downgrade a truck holds the smaller of its limiter speed and a descent speed (a road or
scenario property, the *target speed*). Coasting (engine load 0, no tractive force), the paper's
Eq. (3) with the brakes' retarding force F_B ≥ 0 added reads, in the climb convention of
:mod:`hvsumo.dynamics` (F_D, F_R ≥ 0 oppose the motion; F_G = m·g·sin θ, θ = atan(grade), is
negative downhill)::

    m_e·a = −F_D − F_R − F_G − F_B

so holding a speed (a = 0) or slowing at a deceleration d ≥ 0 (a = −d) takes

    F_B = max(0, −F_D − F_R − F_G + m_e·d)     (:func:`retarding_force`).

The engine (compression) brake supplies up to its rated retarding power, F_EB ≤ P_eb / v, and at
low speed no more than the tyres of the driven axles transmit, F_EB ≤ μ·m_drive·g (the traction
limit of :func:`hvsumo.dynamics.tractive_force`, since it acts through the drive axles); the
service (friction) brakes supply the rest, F_SB = F_B − F_EB (:func:`brake_split`). P_eb is
taken at the wheels: the driveline's losses and the engine's motoring friction while coasting,
which would add a little retardation, are not modelled; the service brakes are unlimited.

:func:`drive_step` is the per-step controller's one call: it returns the full-throttle step of
:func:`hvsumo.dynamics.full_throttle_step` where the truck needs throttle, the coasting step where
it neither needs throttle nor must brake, and the braking step where coasting would exceed the
target, with the flags and the brake powers.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.dynamics import (
    _TINY_SPEED,
    GRAVITY,
    AccelerationCoefficients,
    _angle,
    aerodynamic_drag,
    grade_resistance,
    rolling_resistance,
    step_speed,
)

#: Deceleration [m/s²] at which a truck above its target speed on a downgrade brakes towards it:
#: a gentle, comfortable service-brake deceleration (an assumption: well below SUMO's default
#: truck ``decel`` of 4.0 m/s² and the 3.4 m/s² comfortable deceleration of AASHTO's
#: stopping-sight distance).
SERVICE_DECELERATION = 1.0


@dataclass(frozen=True)
class DriveCoefficients:
    """Per-truck constants of :func:`drive_step` (arrays for fleets, one entry per truck).

    Build them once for the fleet with :meth:`of` (a TruckSpec or :func:`~hvsumo.dynamics.\
stack_trucks`) and pick one entry per vehicle each step with :meth:`take`, as
    :meth:`AccelerationCoefficients.take` does.

    Attributes
    ----------
    motion : AccelerationCoefficients
        The equation-of-motion coefficients (forces over m_e).
    effective_mass_kg : numpy.ndarray
        m_e = mass_factor · mass_kg [kg].
    engine_brake_w : numpy.ndarray
        Engine-brake retarding power P_eb [W].
    traction_limit_n : numpy.ndarray
        μ·m_drive·g [N], the engine brake's cap at low speed.
    """

    motion: AccelerationCoefficients
    effective_mass_kg: np.ndarray
    engine_brake_w: np.ndarray
    traction_limit_n: np.ndarray

    @classmethod
    def of(cls, truck) -> DriveCoefficients:
        """Coefficients of a TruckSpec or of stacked trucks."""
        return cls(
            motion=AccelerationCoefficients.of(truck),
            effective_mass_kg=np.asarray(truck.mass_factor * truck.mass_kg, dtype=float),
            engine_brake_w=np.asarray(truck.engine_brake_kw * 1e3, dtype=float),
            traction_limit_n=np.asarray(truck.traction_mu * truck.drive_axle_load_kg * GRAVITY,
                                        dtype=float),
        )

    def take(self, index: ArrayLike) -> DriveCoefficients:
        """The coefficients of trucks *index* (of a stacked fleet), e.g. one entry per vehicle."""
        return DriveCoefficients(
            motion=self.motion.take(index),
            **{f.name: getattr(self, f.name)[index] for f in fields(self) if f.name != "motion"})


class DriveStep(NamedTuple):
    """The result of :func:`drive_step`, one entry per vehicle."""

    #: v₁ [m/s], in [0, min(max_speed, target_speed)] unless slowing down towards it.
    speed: np.ndarray
    #: bool: full throttle (the full-throttle v₁ is below the cap; then v₁ is that speed).
    full_throttle: np.ndarray
    #: bool: descent mode, the brakes are on (coasting would exceed the allowed speed).
    braking: np.ndarray
    #: Mean engine-brake power of the step [W], ≥ 0 (0 unless braking).
    engine_brake_w: np.ndarray
    #: Mean service-brake power of the step [W], ≥ 0 (0 unless braking).
    service_brake_w: np.ndarray


def retarding_force(truck, speed: ArrayLike, grade: ArrayLike,
                    deceleration: ArrayLike = 0.0) -> np.ndarray:
    """Braking force F_B [N] a coasting truck needs to hold *speed* or to slow at *deceleration*.

    F_B = max(0, −F_D − F_R − F_G + m_e·d), from m_e·a = −F_D − F_R − F_G − F_B with a = −d
    (module docstring; F_G = m·g·sin θ < 0 downhill). 0 where drag, rolling resistance and the
    grade alone hold the truck back that much (on the flat, uphill, on gentle downgrades).

    Parameters
    ----------
    truck : TruckSpec or stacked trucks
        m_e = mass_factor · mass_kg.
    speed : array_like
        Speed v [m/s], ≥ 0.
    grade : array_like
        Grade [-] as a fraction, negative downhill (−7 % → −0.07).
    deceleration : array_like
        Deceleration wanted d [m/s²], ≥ 0 (0: hold the speed).

    Returns
    -------
    numpy.ndarray
        F_B [N], ≥ 0.
    """
    m_e = truck.mass_factor * truck.mass_kg
    net_coasting = -(aerodynamic_drag(truck, speed) + rolling_resistance(truck, speed, grade)
                     + grade_resistance(truck, grade))
    return np.maximum(net_coasting + m_e * np.asarray(deceleration, dtype=float), 0.0)


def brake_split(truck, speed: ArrayLike, retarding_force_n: ArrayLike
                ) -> tuple[np.ndarray, np.ndarray]:
    """Split a braking force between the engine brake and the service brakes.

    F_EB = min(F_B, P_eb / v, μ·m_drive·g) and F_SB = F_B − F_EB: the engine brake first, up to
    its power P_eb = engine_brake_kw·10³ (its force grows as 1/v at low speed, so it is capped by
    the drive axles' adhesion), the service brakes the rest.

    Parameters
    ----------
    truck : TruckSpec, stacked trucks, or DriveCoefficients
    speed : array_like
        Speed v [m/s], ≥ 0 (the speed at which the power is delivered).
    retarding_force_n : array_like
        Braking force needed F_B [N] (negative values count as 0).

    Returns
    -------
    engine_brake_force_n, service_brake_force_n : numpy.ndarray
        F_EB and F_SB [N], ≥ 0, summing to max(F_B, 0).
    """
    c = truck if isinstance(truck, DriveCoefficients) else DriveCoefficients.of(truck)
    v = np.maximum(np.asarray(speed, dtype=float), _TINY_SPEED)
    force = np.maximum(np.asarray(retarding_force_n, dtype=float), 0.0)
    engine = np.minimum(force, np.minimum(c.engine_brake_w / v, c.traction_limit_n))
    return engine, force - engine


def drive_step(coefficients: DriveCoefficients, speed: ArrayLike, grade: ArrayLike, step_s: float,
               max_speed: ArrayLike, target_speed: ArrayLike = np.inf, ballistic: bool = False,
               max_deceleration: float = SERVICE_DECELERATION) -> DriveStep:
    """Speed after one time step, at full throttle, coasting or braking, as SUMO moves the truck.

    The truck aims at its cap v_cap = min(max_speed, target_speed). With v_ft the full-throttle
    speed of :func:`~hvsumo.dynamics.full_throttle_step` (uncapped) and v_c the coasting speed
    (engine load 0, no brakes), both from the work-energy balance v₁² − v₀² = 2·a·Δx over the
    distance Δx SUMO moves the vehicle (Euler: Δx = v₁·Δt; ballistic: Δx = (v₀ + v₁)/2·Δt), with
    a at the step's mean speed:

    * v_ft < v_cap: full throttle, v₁ = v_ft (the paper's driver: full throttle below the cruise
      speed, on a downgrade too);
    * otherwise v₁ = v_cap (part throttle) if v_c < v_cap, else v₁ = v_c while v_c ≤ v_allow;
    * v_c > v_allow on a downgrade (grade < 0): braking, v₁ = v_allow, with
      v_allow = max(v_cap, v₀ − d·Δt): a truck above its cap slows towards it at d =
      *max_deceleration* (or faster, if coasting alone does so).

    On the flat or uphill a truck never brakes: above its cap it coasts down to it. The brakes'
    mean power over the step is what closes the energy balance over Δx,

        P_B = m_e·[a_c(v̄)·Δx/Δt − (v₁² − v₀²)/(2·Δt)],  v̄ = (v₀ + v₁)/2,

    where a_c = −(F_D + F_R + F_G)/m_e is the coasting acceleration, so Σ P_B·Δt equals the work
    of gravity less that of drag and rolling resistance and less the gain of kinetic energy
    ½·m_e·v² (m_e: the driveline's rotating inertia is slowed too). The braking force
    F_B = P_B / (Δx/Δt) is split by :func:`brake_split` at the speed Δx/Δt, so the engine
    brake's power never exceeds P_eb.

    Parameters
    ----------
    coefficients : DriveCoefficients
        One entry per vehicle (see :meth:`DriveCoefficients.take`).
    speed : array_like
        Current speed v₀ [m/s].
    grade : array_like
        Chord grade under each vehicle [-], negative downhill.
    step_s : float
        Time step Δt [s].
    max_speed : array_like
        Cruise (limiter) speed [m/s].
    target_speed : array_like
        Descent speed [m/s] to hold (np.inf: none); the controller passes the road's descent
        speed where it applies.
    ballistic : bool
        Whether SUMO runs with ``--step-method.ballistic``.
    max_deceleration : float
        Braking deceleration d [m/s²] towards the cap from above, > 0.

    Returns
    -------
    DriveStep
        speed v₁ [m/s], full_throttle, braking, engine_brake_w, service_brake_w [W].
    """
    c = coefficients
    v0 = np.asarray(speed, dtype=float)
    g = np.asarray(grade, dtype=float)
    cos, sin = _angle(g)
    cap = np.minimum(max_speed, target_speed)
    v_full = step_speed(c.motion, v0, cos, sin, step_s, ballistic)
    v_coast = step_speed(c.motion.coasting, v0, cos, sin, step_s, ballistic)

    lowest = np.minimum(v_full, cap)
    allowed = np.maximum(cap, v0 - max_deceleration * step_s)
    allowed = np.where(g < 0, allowed, np.maximum(allowed, v_coast))
    v1 = np.minimum(np.maximum(v_coast, lowest), allowed)
    braking = np.asarray(v_coast > allowed)
    full_throttle = np.asarray(v_full < cap)

    if not braking.any():  # no brakes on: P_B = 0 (what the lines below give then)
        zero = np.zeros(v1.shape)
        return DriveStep(speed=v1, full_throttle=full_throttle, braking=braking,
                         engine_brake_w=zero, service_brake_w=zero)
    # brake power: coasting-force work over Δx less the kinetic-energy gain, per second
    moved = 0.5 * (v0 + v1) if ballistic else v1                     # Δx/Δt [m/s]
    a_coast = c.motion.coasting.acceleration(0.5 * (v0 + v1), cos, sin)
    power = c.effective_mass_kg * (a_coast * moved - (v1 * v1 - v0 * v0) / (2.0 * step_s))
    power = np.where(braking, np.maximum(power, 0.0), 0.0)
    engine_force, _ = brake_split(c, moved, power / np.maximum(moved, _TINY_SPEED))
    engine = np.minimum(engine_force * moved, power)
    return DriveStep(speed=v1, full_throttle=full_throttle, braking=braking, engine_brake_w=engine,
                     service_brake_w=power - engine)
