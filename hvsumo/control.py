"""The per-step controller: binds the dynamics and emission models to a running SUMO.

Every step :meth:`TruckController.step` reads the state of every vehicle in the network, commands
the plugin trucks' next speeds from the full-throttle equation of motion on the slope under them,
and returns the step's rows (:class:`StepRows`) with every vehicle's noise emission.

SUMO facts this relies on (shared reference, checked by experiment, SUMO 1.28):
speedMode stays 31 so the safe-speed (car-following) constraint keeps a truck behind a slower
leader; the vehicle's own accel is raised once so the commanded speed is not capped by the vType
accel; ``setSpeed`` holds until changed and the actual speed is read back every step;
``vehicle.getSlope`` [deg] is the chord from back to front over the vehicle's length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hvsumo.dynamics import (
    STALL_SPEED,
    AccelerationCoefficients,
    TruckSpec,
    engine_load,
    full_throttle_step,
    stack_trucks,
)
from hvsumo.emission import vehicle_levels

#: Acceleration given to controlled trucks in SUMO so their vType never caps a command [m/s²].
UNCAPPED_ACCEL = 10.0
#: A truck whose speed fell this far below its command was held back by car-following [m/s].
HELD_BACK_TOLERANCE = 0.05


@dataclass
class StepRows:
    """One step's columns, one entry per vehicle in the network (SI units; see :meth:`columns`)."""

    time_s: float
    vehicle_id: np.ndarray
    vehicle_type: np.ndarray
    heavy: np.ndarray
    controlled: np.ndarray
    chainage_m: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    lane: np.ndarray
    grade: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    full_throttle: np.ndarray
    engine_load: np.ndarray
    stalled: np.ndarray
    rolling_dBA: np.ndarray
    engine_dBA: np.ndarray
    total_dBA: np.ndarray
    bands_dB: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.vehicle_id)

    def columns(self) -> dict[str, np.ndarray]:
        """Trace columns with units in their names (km/h and % at this edge)."""
        n = len(self)
        return {
            "time_s": np.full(n, self.time_s), "vehicle_id": self.vehicle_id,
            "vehicle_type": self.vehicle_type, "controlled": self.controlled,
            "chainage_m": self.chainage_m, "x_m": self.x_m, "y_m": self.y_m, "z_m": self.z_m,
            "lane": self.lane, "grade_pct": 100.0 * self.grade, "speed_kmh": 3.6 * self.speed,
            "accel_ms2": self.accel, "full_throttle": self.full_throttle,
            "engine_load": self.engine_load,
            "rolling_dBA": self.rolling_dBA, "engine_dBA": self.engine_dBA,
            "total_dBA": self.total_dBA,
        }


class TruckController:
    """Drives the plugin trucks of a running SUMO and reports every vehicle's state and noise.

    Parameters
    ----------
    sim : module
        ``libsumo`` (or ``traci`` for the GUI), already started.
    trucks : dict
        vType id → TruckSpec of the heavy vehicle types.
    layout : NetworkLayout
        Converts SUMO (road id, lane position) into the profile chainage of the vehicle front.
    step_s : float
        SUMO step length [s].
    control : bool
        Whether trucks are plugin-driven (False: SUMO's own car-following drives them, the
        speed-limit model used for comparison).
    ballistic : bool
        Whether SUMO uses the ballistic position update.
    bands : bool
        Compute per-band spectra too.
    """

    def __init__(self, sim, trucks: dict[str, TruckSpec], layout, step_s: float,
                 control: bool = True, ballistic: bool = False, bands: bool = False):
        self.sim, self.layout, self.step_s = sim, layout, step_s
        self.control, self.ballistic, self.bands = control, ballistic, bands
        self._truck_index = {type_id: i for i, type_id in enumerate(trucks)}
        fleet = stack_trucks(list(trucks.values()))
        self._coefficients = AccelerationCoefficients.of(fleet)
        self._max_speed = fleet.max_speed
        self._axles = fleet.axles
        self._type_of: dict[str, tuple[str, int]] = {}   # vehicle → (vType, truck index or -1)
        self._command: dict[str, float] = {}             # controlled vehicle → commanded speed

    def _register(self, vid: str) -> tuple[str, int]:
        type_id = self.sim.vehicle.getTypeID(vid)
        index = self._truck_index.get(type_id, -1)
        if index >= 0 and self.control:
            self.sim.vehicle.setAccel(vid, UNCAPPED_ACCEL)
        self._type_of[vid] = (type_id, index)
        return type_id, index

    def step(self) -> StepRows:
        """Read every vehicle, command the plugin trucks' next speeds, return the step's rows."""
        v_api = self.sim.vehicle
        for vid in self.sim.simulation.getArrivedIDList():
            self._type_of.pop(vid, None)
            self._command.pop(vid, None)
        ids = list(v_api.getIDList())
        n = len(ids)
        kinds = [self._type_of.get(vid) or self._register(vid) for vid in ids]
        vehicle_type = np.array([k[0] for k in kinds], dtype=object)
        truck_index = np.fromiter((k[1] for k in kinds), dtype=np.intp, count=n)
        speed = np.fromiter(map(v_api.getSpeed, ids), float, n)
        slope_deg = np.fromiter(map(v_api.getSlope, ids), float, n)
        accel = np.fromiter(map(v_api.getAcceleration, ids), float, n)
        lane = np.fromiter(map(v_api.getLaneIndex, ids), np.int32, n)
        lane_pos = np.fromiter(map(v_api.getLanePosition, ids), float, n)
        road = [v_api.getRoadID(vid) for vid in ids]
        xyz = np.array([v_api.getPosition3D(vid) for vid in ids], float).reshape(n, 3)
        grade = np.tan(np.radians(slope_deg))

        heavy = truck_index >= 0
        controlled = heavy & self.control
        full_throttle = np.zeros(n, bool)
        stalled = np.zeros(n, bool)
        load = np.zeros(n)
        if controlled.any():
            rows = np.flatnonzero(controlled)
            index = truck_index[rows]
            coefficients = self._coefficients.take(index)
            load[rows] = engine_load(coefficients, speed[rows], grade[rows], accel[rows])
            v_next, needs_throttle = full_throttle_step(
                coefficients, speed[rows], grade[rows], self.step_s, self._max_speed[index],
                self.ballistic)
            # stalled: standing, and the engine cannot pull it away on this grade
            stalled[rows] = (speed[rows] < STALL_SPEED) & (v_next <= speed[rows])
            previous = np.array([self._command.get(ids[r], np.inf) for r in rows])
            held_back = speed[rows] < previous - HELD_BACK_TOLERANCE
            full_throttle[rows] = needs_throttle & ~held_back
            for r, v in zip(rows, v_next.tolist(), strict=True):
                v_api.setSpeed(ids[r], v)
                self._command[ids[r]] = v
        axles = np.full(n, 4.0)  # (cars: unused by their category 1 rolling noise)
        axles[heavy] = self._axles[truck_index[heavy]]
        rolling, engine, total, bands = vehicle_levels(speed, heavy, axles, load, self.bands)
        return StepRows(
            time_s=self.sim.simulation.getTime(),
            vehicle_id=np.array(ids, dtype=object), vehicle_type=vehicle_type, heavy=heavy,
            controlled=controlled, chainage_m=self.layout.chainage(road, lane_pos),
            x_m=xyz[:, 0], y_m=xyz[:, 1], z_m=xyz[:, 2], lane=lane, grade=grade, speed=speed,
            accel=accel, full_throttle=full_throttle, engine_load=load, stalled=stalled,
            rolling_dBA=rolling,
            engine_dBA=engine, total_dBA=total, bands_dB=bands)
