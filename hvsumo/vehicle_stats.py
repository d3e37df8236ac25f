"""Per-vehicle statistics of a run, accumulated online (memory grows with vehicles, not steps)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from hvsumo.decibel import to_energy, to_level
from hvsumo.grouping import reduce_into


class VehicleStats:
    """Per vehicle: type, first and last time seen, speeds, and its point-source noise.

    Parameters
    ----------
    spacing_m : float
        Point-source spacing [m]: each engine-dominated source counts for this length of road.
    ballistic : bool
        SUMO's position update is ballistic (x += (v₀ + v)/2·Δt), not Euler (x += v·Δt): the
        metres driven in a step then take the speed before it too.
    """

    _FLOAT = ("first_s", "last_s", "min_speed", "speed_sum", "samples", "energy_sum",
              "sources", "engine_m", "max_LWA", "stalled", "engine_brake_kj",
              "service_brake_kj", "route_m", "full_throttle_m", "last_speed")

    def __init__(self, spacing_m: float, ballistic: bool = False):
        self.spacing_m = spacing_m
        self.ballistic = ballistic
        self._id: list[str] = []
        self._type: list[str] = []
        self._controlled: list[bool] = []
        self._direction: list[str] = []
        self._a = {name: np.zeros(0) for name in self._FLOAT}

    def _register(self, vehicle: np.ndarray, vehicle_id, vehicle_type, controlled,
                  direction) -> np.ndarray:
        """Take the id, type, controlled flag and direction of the vehicles not seen before
        from their first rows; grow the sums. Returns those first rows."""
        new = np.flatnonzero(vehicle >= len(self._id))
        if not len(new):
            return new
        codes, first = np.unique(vehicle[new], return_index=True)
        if codes[0] != len(self._id) or codes[-1] != len(self._id) + len(codes) - 1:
            raise ValueError(f"vehicle codes {codes[0]}…{codes[-1]} do not follow the "
                             f"{len(self._id)} vehicles seen (expected 0, 1, 2 … in order)")
        rows = new[first]
        self._id.extend(np.asarray(vehicle_id, dtype=object)[rows].tolist())
        self._type.extend(np.asarray(vehicle_type, dtype=object)[rows].tolist())
        self._controlled.extend(np.asarray(controlled, bool)[rows].tolist())
        self._direction.extend(np.asarray(direction, dtype=object)[rows].tolist())
        n = len(self._id)
        if n > len(self._a["first_s"]):
            grow = max(n, 2 * len(self._a["first_s"]), 64)
            for name, arr in self._a.items():
                fill = {"first_s": np.inf, "min_speed": np.inf, "max_LWA": -np.inf}.get(name, 0.0)
                self._a[name] = np.concatenate([arr, np.full(grow - len(arr), fill)])
        return rows

    def add_step(self, vehicle, time_s, vehicle_id, vehicle_type, controlled, speed, stalled,
                 direction, engine_brake_kj=0.0, service_brake_kj=0.0, step_s=0.0,
                 full_throttle=False) -> None:
        """Samples of one or more steps.

        Parameters
        ----------
        vehicle : numpy.ndarray of int
            Each row's vehicle code: 0, 1, 2 … in the order the vehicles first appear
            (:class:`~hvsumo.grouping.VehicleCodes`).
        time_s : float or numpy.ndarray
            Time [s], scalar or per row.
        vehicle_id, vehicle_type, controlled, direction : numpy.ndarray
            Per row; read at the first row of each vehicle not seen before.
        speed : numpy.ndarray
            [m/s].
        stalled : numpy.ndarray of bool
        engine_brake_kj, service_brake_kj : float or numpy.ndarray
            The energy the engine and service brakes took in the step [kJ].
        step_s : float
            Step length Δt [s]: each row after a vehicle's first adds the metres SUMO moved it
            in that step to its route, and to its metres at full throttle where
            *full_throttle*: v·Δt (SUMO's Euler update, v the speed after the step), or
            (v₀ + v)/2·Δt with *ballistic* (v₀ its speed at its row before, also across
            calls). Its first row is where it was inserted, not yet moved.
        full_throttle : bool or numpy.ndarray of bool
            Per row: the truck was at full throttle (the controller's log).
        """
        s = np.asarray(vehicle, dtype=np.intp)
        if not len(s):
            return
        first = self._register(s, vehicle_id, vehicle_type, controlled, direction)
        t = np.broadcast_to(np.asarray(time_s, float), s.shape)
        a = self._a
        reduce_into(a["first_s"], s, t, np.minimum)
        reduce_into(a["last_s"], s, t, np.maximum)
        reduce_into(a["min_speed"], s, speed, np.minimum)
        reduce_into(a["speed_sum"], s, speed)
        reduce_into(a["samples"], s, 1.0)
        reduce_into(a["stalled"], s, np.asarray(stalled, float), np.maximum)
        reduce_into(a["engine_brake_kj"], s, engine_brake_kj)
        reduce_into(a["service_brake_kj"], s, service_brake_kj)
        speed = np.asarray(speed, float)
        metres = (self._mean_speeds(s, t, speed) if self.ballistic else speed) * step_s
        metres[first] = 0.0  # inserted there: not yet moved
        reduce_into(a["route_m"], s, metres)
        reduce_into(a["full_throttle_m"], s, np.where(full_throttle, metres, 0.0))

    def _mean_speeds(self, s: np.ndarray, t: np.ndarray, speed: np.ndarray) -> np.ndarray:
        """(v₀ + v)/2 of each row: v₀ the speed at the vehicle's row before (in time), from the
        rows before this call where it is its first row here; keeps each vehicle's last."""
        order = np.lexsort((t, s))  # by vehicle, then time
        v = speed[order]
        before = np.empty_like(v)
        before[1:] = v[:-1]
        starts = np.ones(len(order), bool)
        starts[1:] = s[order][1:] != s[order][:-1]
        before[starts] = self._a["last_speed"][s[order][starts]]
        ends = np.roll(starts, -1)
        self._a["last_speed"][s[order][ends]] = v[ends]
        mean = np.empty_like(speed)
        mean[order] = 0.5 * (before + v)
        return mean

    def add_sources(self, vehicle, total_dBA, engine_dominated, length_m=None) -> None:
        """Point-source crossings of vehicles seen in :meth:`add_step`: each one's vehicle
        code, its L_WA there [dB(A)], whether the engine dominated it and the length of road
        the source stands for [m] (default the spacing; a lane element's own length on a
        network that is not one road)."""
        s = np.asarray(vehicle, dtype=np.intp)
        if not len(s):
            return
        if s.max() >= len(self._id):
            raise ValueError(f"vehicle code {s.max()} was not seen in add_step")
        level = np.asarray(total_dBA, float)
        a = self._a
        reduce_into(a["energy_sum"], s, to_energy(level))
        reduce_into(a["sources"], s, 1.0)
        metres = self.spacing_m if length_m is None else np.asarray(length_m, float)
        reduce_into(a["engine_m"], s, np.where(engine_dominated, metres, 0.0))
        reduce_into(a["max_LWA"], s, level, np.maximum)

    def frame(self) -> pd.DataFrame:
        """One row per vehicle, units in the column names."""
        n = len(self._id)
        a = {k: v[:n] for k, v in self._a.items()}
        sources = np.maximum(a["sources"], 1)
        seen = a["samples"] > 0
        return pd.DataFrame({
            "vehicle_id": self._id, "vehicle_type": self._type,
            "direction": self._direction, "controlled": self._controlled,
            "first_seen_s": np.where(seen, a["first_s"], 0.0), "last_seen_s": a["last_s"],
            "min_speed_kmh": np.where(seen, 3.6 * a["min_speed"], 0.0),
            "mean_speed_kmh": 3.6 * a["speed_sum"] / np.maximum(a["samples"], 1),
            "route_m": a["route_m"], "full_throttle_m": a["full_throttle_m"],
            "point_sources": a["sources"].astype(int),
            "engine_dominated_m": a["engine_m"],
            "mean_LWA_dBA": np.where(a["sources"] > 0, to_level(a["energy_sum"] / sources), 0.0),
            "max_LWA_dBA": np.where(a["sources"] > 0, a["max_LWA"], 0.0),
            "stalled": a["stalled"] > 0,
            "engine_brake_MJ": a["engine_brake_kj"] / 1e3,
            "service_brake_MJ": a["service_brake_kj"] / 1e3,
        })
