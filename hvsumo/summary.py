"""Per-vehicle statistics of a run, accumulated online (memory grows with vehicles, not steps)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from hvsumo.decibel import to_energy, to_level


class VehicleStats:
    """Per vehicle: type, first and last time seen, speeds, and its point-source noise.

    Parameters
    ----------
    spacing_m : float
        Point-source spacing [m]: each engine-dominated source counts for this length of road.
    """

    _FLOAT = ("first_s", "last_s", "min_speed", "speed_sum", "samples", "energy_sum",
              "sources", "engine_sources", "max_LWA", "stalled")

    def __init__(self, spacing_m: float):
        self.spacing_m = spacing_m
        self._slot: dict[str, int] = {}
        self._type: list[str] = []
        self._controlled: list[bool] = []
        self._a = {name: np.zeros(0) for name in self._FLOAT}

    def _slots(self, ids, types, controlled=None) -> np.ndarray:
        slot = self._slot
        for i, vid in enumerate(ids):
            if vid not in slot:
                slot[vid] = len(slot)
                self._type.append(types[i])
                self._controlled.append(bool(controlled[i]) if controlled is not None else False)
        n = len(slot)
        if n > len(self._a["first_s"]):
            grow = max(n, 2 * len(self._a["first_s"]), 64)
            for name, arr in self._a.items():
                fill = {"first_s": np.inf, "min_speed": np.inf, "max_LWA": -np.inf}.get(name, 0.0)
                self._a[name] = np.concatenate([arr, np.full(grow - len(arr), fill)])
        return np.fromiter((slot[v] for v in ids), np.intp, len(ids))

    def add_step(self, time_s: float, ids, types, controlled, speed, stalled) -> None:
        """One step of every vehicle in the network: speed [m/s], stalled (bool)."""
        if not len(ids):
            return
        s = self._slots(ids, types, controlled)
        a = self._a
        a["first_s"][s] = np.minimum(a["first_s"][s], time_s)
        a["last_s"][s] = time_s
        a["min_speed"][s] = np.minimum(a["min_speed"][s], speed)
        a["speed_sum"][s] += speed
        a["samples"][s] += 1
        a["stalled"][s] = np.maximum(a["stalled"][s], stalled)

    def add_sources(self, rows: pd.DataFrame | None) -> None:
        """Point-source crossing rows (vehicle_id, vehicle_type, total_dBA, dominant)."""
        if rows is None or not len(rows):
            return
        ids = rows["vehicle_id"].to_numpy()
        s = self._slots(ids, rows["vehicle_type"].to_numpy())
        level = rows["total_dBA"].to_numpy(float)
        a = self._a
        np.add.at(a["energy_sum"], s, to_energy(level))
        np.add.at(a["sources"], s, 1)
        np.add.at(a["engine_sources"], s, (rows["dominant"] == "engine").to_numpy(float))
        np.maximum.at(a["max_LWA"], s, level)

    def frame(self) -> pd.DataFrame:
        """One row per vehicle, units in the column names."""
        n = len(self._slot)
        a = {k: v[:n] for k, v in self._a.items()}
        sources = np.maximum(a["sources"], 1)
        seen = a["samples"] > 0
        return pd.DataFrame({
            "vehicle_id": list(self._slot), "vehicle_type": self._type,
            "controlled": self._controlled,
            "first_seen_s": np.where(seen, a["first_s"], 0.0), "last_seen_s": a["last_s"],
            "min_speed_kmh": np.where(seen, 3.6 * a["min_speed"], 0.0),
            "mean_speed_kmh": 3.6 * a["speed_sum"] / np.maximum(a["samples"], 1),
            "point_sources": a["sources"].astype(int),
            "engine_dominated_m": self.spacing_m * a["engine_sources"],
            "mean_LWA_dBA": np.where(a["sources"] > 0, to_level(a["energy_sum"] / sources), 0.0),
            "max_LWA_dBA": np.where(a["sources"] > 0, a["max_LWA"], 0.0),
            "stalled": a["stalled"] > 0,
        })
