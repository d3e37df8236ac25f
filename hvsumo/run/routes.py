"""The reference trucks of a network that is not one road, along their own routes.

On a corridor the reference trucks' point sources are placed by chainage; on any other network a
truck's route is its own, so its place is the **distance along its route** [m]: the metres its
front drove since it first appeared. :func:`distance_along_route` takes them from its trace:
between two steps on the same edge the change of its lane position (SUMO's ``pos``, along the
lane in 3-D; a lane change on one edge keeps it), elsewhere (onto the next edge, through a
junction) its speed × the step; never negative, so the distance never falls.

:class:`RouteReferences` keeps, per truck type of the run, the first vehicle of that type seen
(in the order the FCD shows them): every step of its trace and every point source it crossed,
each crossing placed at the distance its front had driven at the crossing's time (interpolated
in the trace). :func:`route_profile` is the grade profile along such a route, from its front's z
(what the analytic full-throttle speed of Figure 2 is solved on).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hvsumo.profile import GradeProfile
from hvsumo.run.stages import CROSSING_VALUES
from hvsumo.run.vehicle_steps import VehicleSteps

#: Route-profile breakpoints are at least this far apart along the route [m] (a truck waiting
#: at a light adds none).
PROFILE_MIN_STEP_M = 1.0


def distance_along_route(time_s: np.ndarray, edge: np.ndarray, lane_pos_m: np.ndarray,
                         speed: np.ndarray) -> np.ndarray:
    """Distance [m] one vehicle's front drove since its first sample, at each of its samples
    (sorted by *time_s* [s]): on the same *edge* as the sample before, the change of its lane
    position *lane_pos_m* [m]; elsewhere *speed* [m/s] × the step; never negative."""
    t = np.asarray(time_s, float)
    if len(t) < 2:
        return np.zeros(len(t))
    edge = np.asarray(edge, dtype=object)
    pos = np.asarray(lane_pos_m, float)
    same = edge[1:] == edge[:-1]
    moved = np.where(same, pos[1:] - pos[:-1], np.asarray(speed, float)[1:] * np.diff(t))
    return np.concatenate([[0.0], np.cumsum(np.maximum(moved, 0.0))])


def route_profile(route_m: np.ndarray, z_m: np.ndarray, source: str) -> GradeProfile | None:
    """The grade profile along a route: its front's elevation *z_m* [m] at the distances
    *route_m* [m] (increasing), breakpoints at least :data:`PROFILE_MIN_STEP_M` apart; None
    for a route shorter than that."""
    x, z = np.asarray(route_m, float), np.asarray(z_m, float)
    keep, last = [], -np.inf
    for k, at in enumerate(x):
        if at - last >= PROFILE_MIN_STEP_M:
            keep.append(k)
            last = at
    if len(keep) < 2:
        return None
    return GradeProfile(x[keep] - x[keep[0]], z[keep].copy(), source)


class RouteReferences:
    """Per truck type, its first vehicle on a network that is not one road: its trace and the
    point sources it crossed, along its own route (module notes)."""

    def __init__(self, layout):
        lanes = layout.network
        self.edge_ids = np.array(lanes.edge_ids, dtype=object)
        self.lane_ids = np.array(lanes.lane_ids, dtype=object)
        self.ratio = np.where(lanes.ratio > 0, lanes.ratio, 1.0)
        self.reference: dict[str, str] = {}            # truck type → id of its first vehicle
        self._codes: list[int] = []
        self._steps: list[pd.DataFrame] = []
        self._crossed: list[pd.DataFrame] = []

    def add(self, steps: VehicleSteps, elements) -> None:
        trucks = np.flatnonzero(steps.truck >= 0)
        if len(trucks):
            _, first = np.unique(steps.truck[trucks], return_index=True)
            for k in trucks[np.sort(first)]:  # in the order they appeared
                type_id = steps.vehicle_type[k]
                if type_id not in self.reference:
                    self.reference[type_id] = steps.vehicle_id[k]
                    self._codes.append(int(steps.vehicle[k]))
        if not self._codes:
            return
        mine = np.flatnonzero(np.isin(steps.vehicle, self._codes) & (steps.lane_key >= 0))
        if len(mine):
            e = steps.emission
            lane = steps.lane_key[mine]
            self._steps.append(pd.DataFrame({
                "time_s": steps.time_s[mine], "vehicle_id": steps.vehicle_id[mine],
                "vehicle_type": steps.vehicle_type[mine], "edge": self.edge_ids[lane],
                "lane_id": self.lane_ids[lane], "pos_m": steps.lane_pos_m[mine],
                "x_m": steps.x_m[mine], "y_m": steps.y_m[mine], "z_m": steps.z_m[mine],
                "speed_kmh": 3.6 * steps.speed[mine], "grade_pct": 100.0 * steps.grade[mine],
                "full_throttle": steps.full_throttle[mine], "rolling_dBA": e.rolling_dBA[mine],
                "engine_dBA": e.engine_dBA[mine], "total_dBA": e.total_dBA[mine]}))
        crossed = (steps.crossings or {}).get(0)
        if crossed is None:
            return
        at = np.flatnonzero(np.isin(steps.vehicle[crossed["row"]], self._codes))
        if not len(at):
            return
        r, lane = crossed["row"][at], crossed["lane_key"][at].astype(np.int64)
        element = elements.element_of(crossed["source_m"][at])
        plan = elements.start_m[element] + 0.5 * elements.element_m[element]
        self._crossed.append(pd.DataFrame({
            "time_s": crossed["time_s"][at], "vehicle_id": steps.vehicle_id[r],
            "vehicle_type": steps.vehicle_type[r], "edge": self.edge_ids[lane],
            "lane_id": self.lane_ids[lane], "pos_m": plan / self.ratio[lane],
            **{c: crossed[c][at] for c in CROSSING_VALUES},
            "dominant": np.where(crossed["dominant"][at], "engine", "rolling")}))

    def trace(self, type_id: str) -> pd.DataFrame | None:
        """The trace of *type_id*'s first vehicle, by time, with ``route_m`` (the distance along
        its route [m], :func:`distance_along_route`); None without one."""
        vid = self.reference.get(type_id)
        if vid is None or not self._steps:
            return None
        self._steps = [pd.concat(self._steps, ignore_index=True)]  # joined: the next call reuses it
        kept = self._steps[0]
        df = kept[kept.vehicle_id == vid].sort_values("time_s", kind="stable", ignore_index=True)
        if not len(df):
            return None
        df.insert(1, "route_m", distance_along_route(
            df.time_s.to_numpy(), df.edge.to_numpy(), df.pos_m.to_numpy(),
            df.speed_kmh.to_numpy() / 3.6))
        return df

    def crossed(self, type_id: str, trace: pd.DataFrame) -> pd.DataFrame | None:
        """The point sources *type_id*'s first vehicle crossed, by time, with ``route_m``
        (where along its route it crossed each, interpolated in its *trace* by time); None
        without one."""
        if not self._crossed:
            return None
        self._crossed = [pd.concat(self._crossed, ignore_index=True)]
        kept = self._crossed[0]
        df = kept[kept.vehicle_id == self.reference[type_id]].sort_values(
            "time_s", kind="stable", ignore_index=True)
        if not len(df):
            return None
        df.insert(1, "route_m", np.interp(df.time_s, trace.time_s, trace.route_m))
        return df

    def traces(self) -> dict[str, pd.DataFrame]:
        """Truck type → its first vehicle's :meth:`trace`."""
        found = {t: self.trace(t) for t in self.reference}
        return {t: df for t, df in found.items() if df is not None}

    def trucks(self, traces: dict[str, pd.DataFrame] | None = None) -> dict[str, pd.DataFrame]:
        """Truck type → the point sources its first vehicle :meth:`crossed`."""
        traces = self.traces() if traces is None else traces
        found = {t: self.crossed(t, trace) for t, trace in traces.items()}
        return {t: df for t, df in found.items() if df is not None}
