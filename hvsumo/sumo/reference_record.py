"""The reference trucks recorded while SUMO steps: their figures need not wait for the FCD.

SUMO's Parquet FCD is readable only once SUMO has closed it, so the passes over it, and every
figure drawn from them, come after the stepping. The reference trucks of a network that is not
one road (the first driven vehicle of each truck type, :class:`~hvsumo.run.routes.
RouteReferences`) mostly leave the network in the first minutes of a run. SUMO's stepping
process therefore records them itself, step by step in the FCD's columns, from libsumo (the
same state SUMO's FCD writes at the end of the step: its ``getPosition3D``, ``getLaneID``,
``getLanePosition``, ``getSpeed``, ``getSlope`` and ``getAcceleration``), and writes each one to
``reference_<k>.npz`` (k: 0, 1, … in the order the FCD shows the types first, atomically) once
it has arrived, after the controller's log holds its records. The run then decodes it as it
decodes the FCD and draws its figures while SUMO steps on
(:class:`~hvsumo.run.figure_jobs.ReferenceFigureFeed`).

Which vehicle is a type's first is decided as the FCD shows it: the step it departed in, and
among the vehicles of that type that departed in the same step the smallest id (SUMO writes a
step's vehicles in the order of their ids). A step in which a recorded vehicle is not on a lane
(teleporting) is a row with its time only, as the FCD's steps without it are steps.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from hvsumo.sumo.fcd import FCD_COLUMNS

#: The FCD columns of a record (:data:`hvsumo.sumo.fcd.FCD_COLUMNS`), numbers then strings.
NUMBER_COLUMNS = ("timestep_time", "vehicle_x", "vehicle_y", "vehicle_z", "vehicle_speed",
                  "vehicle_pos", "vehicle_slope", "vehicle_acceleration")


def reference_path(directory: str | Path, k: int) -> Path:
    """The record of the *k*-th reference truck (0: the type the FCD shows first)."""
    return Path(directory) / f"reference_{k}.npz"


class ReferenceRecorder:
    """Records the first vehicle of each of the truck *types* in a running SUMO (*sim*:
    libsumo) and writes each to *directory* once it has arrived (module notes).

    The controller (:class:`~hvsumo.sumo.control.TruckController`) tells it, every step, which
    of its trucks departed and arrived (:meth:`update`), then has it record the step
    (:meth:`record`); :meth:`update` returns the vehicles whose record is complete, which the
    controller writes (:meth:`write`) after its log holds their last step.
    """

    def __init__(self, sim, directory: str | Path, types: Iterable[str], step_s: float):
        self.sim, self.directory = sim, Path(directory)
        self._step_ms = round(step_s * 1000)
        self._waiting = set(types)                   # truck types without a reference yet
        self._count = 0
        self._active: dict[str, tuple[int, str, list]] = {}  # vid → (k, type, rows)

    def update(self, departed: Iterable[tuple[str, str]], arrived: Iterable[str]) -> list[str]:
        """*departed*: this step's (vehicle id, truck type) of the controller's trucks,
        *arrived*: this step's arrived vehicles. Returns the recorded vehicles that arrived."""
        for vid, type_id in sorted(departed):  # a step's vehicles in the order of their ids
            if type_id in self._waiting:
                self._waiting.discard(type_id)
                self._active[vid] = (self._count, type_id, [])
                self._count += 1
        return [vid for vid in arrived if vid in self._active]

    def record(self) -> None:
        """The state of every recorded vehicle after this step, as SUMO's FCD writes it."""
        if not self._active:
            return
        v_api = self.sim.vehicle
        # the FCD's time: the state after the step's move (libsumo's time is one step later)
        time_s = (round(self.sim.simulation.getTime() * 1000) - self._step_ms) / 1000.0
        for vid, (_, _, rows) in self._active.items():
            lane = v_api.getLaneID(vid)
            if not lane:  # teleporting: not in the FCD this step
                rows.append((time_s, *[np.nan] * 7, ""))
                continue
            x, y, z = v_api.getPosition3D(vid)
            rows.append((time_s, x, y, z, v_api.getSpeed(vid), v_api.getLanePosition(vid),
                         v_api.getSlope(vid), v_api.getAcceleration(vid), lane))

    def write(self, vid: str) -> Path:
        """Write the record of *vid* (which has arrived) and forget it; returns its path."""
        k, type_id, rows = self._active.pop(vid)
        path = reference_path(self.directory, k)
        columns = list(zip(*rows, strict=True)) if rows else [()] * (len(NUMBER_COLUMNS) + 1)
        arrays = {name: np.array(values, float)
                  for name, values in zip(NUMBER_COLUMNS, columns, strict=False)}
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, **arrays, vehicle_lane=np.array(columns[-1], str),
                 vehicle_id=np.array(vid), vehicle_type=np.array(type_id))
        os.replace(tmp, path)  # the run sees it whole or not
        return path


def read_reference(path: str | Path):
    """The record at *path* as a table of SUMO's FCD (:data:`hvsumo.sumo.fcd.FCD_COLUMNS`; a
    step off the lanes a row with its time only, as the FCD's step without vehicles)."""
    import pyarrow as pa

    with np.load(path) as data:
        lane = data["vehicle_lane"]
        off = lane == ""
        n = len(lane)
        strings = {"vehicle_lane": lane,
                   **{name: np.full(n, str(data[name])) for name in ("vehicle_id",
                                                                      "vehicle_type")}}
        columns = {name: pa.array(strings[name], pa.string(), mask=off) if name in strings
                   else pa.array(data[name], pa.float64(),
                                 mask=None if name == "timestep_time" else off)
                   for name in FCD_COLUMNS}
    return pa.table(columns)
