"""The outputs of a run's passes: each a sink whose one method, ``add``, takes a chunk's
:class:`~hvsumo.run.vehicle_steps.VehicleSteps` after the emission and crossing stages.

==========================  ===================================================================
sink                        what it keeps or writes
==========================  ===================================================================
:class:`TraceSink`          the trace: every vehicle-step, streamed (``trace.parquet``)
:class:`PointSourceSink`    the point-source crossings, streamed (``point_sources.parquet``)
:class:`PointSourceMapSink` per road, the point-source map in both views
                            (:class:`~hvsumo.pointsources.PointSourceMap`)
:class:`VehicleStatsSink`   per vehicle, its statistics
                            (:class:`~hvsumo.vehicle_stats.VehicleStats`)
:class:`ReferenceSink`      the point sources of the reference trucks, for the figures: the
                            first vehicle of each truck type on the first road, and the first
                            heavy vehicle on the second road (the descent)
:class:`ElementEmissionSink` per road element, source and octave band, the emitted energy
                            per time slice (:class:`~hvsumo.element_emission.ElementEmission`,
                            ``element_emission.parquet``)
:class:`ReceiverSink`       the levels at the receivers
                            (:class:`~hvsumo.run.receivers.ReceiverPass`) and their step
                            levels, streamed (``receiver_levels.parquet``)
==========================  ===================================================================

Sinks loop over road indices (:attr:`~hvsumo.sumo.layout.NetworkLayout.roads`); a road's name is
only the string of an output's ``direction`` column.

On a network that is not one road (:attr:`NetworkLayout.corridor
<hvsumo.sumo.layout.NetworkLayout.corridor>` False) the trace has no ``direction`` and
``chainage_m`` (where a vehicle is: ``edge``, ``lane_id``, ``pos_m``, x, y, z), the point sources
are the elements of every lane (:class:`~hvsumo.pointsources.LaneElements`: one map and one
crossing stream over all of them, keyed by ``edge``, ``lane_id``, ``pos_m``), and the reference
trucks are the first vehicle of each truck type along its own route
(:class:`~hvsumo.run.routes.RouteReferences`: its trace and the sources it crossed, by the
distance along its route; no descent).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pyarrow as pa

from hvsumo.element_emission import PARTS, ElementEmission, element_sources
from hvsumo.octaves import OCTAVE_BANDS_HZ
from hvsumo.pointsources import PointSourceMap, source_positions
from hvsumo.run.receivers import ReceiverPass
from hvsumo.run.routes import RouteReferences
from hvsumo.run.stages import CROSSING_VALUES, network_elements, step_values
from hvsumo.run.vehicle_steps import VehicleSteps, dictionary_strings
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.trace import (
    NETWORK_POINT_SOURCE_COLUMNS,
    POINT_SOURCE_COLUMNS,
    TraceWriter,
    band_column,
)
from hvsumo.vehicle_stats import VehicleStats

#: The strings of the dominant column, by index (engine dominated).
DOMINANT = pa.array(["rolling", "engine"], pa.string())


class TraceSink:
    """Every vehicle-step into *writer* (the trace's columns, :mod:`hvsumo.trace`), with the
    emission's bands as ``L_<f>Hz_dB`` columns where *band_hz* [Hz] is given."""

    def __init__(self, writer: TraceWriter, layout: NetworkLayout, band_hz=()):
        self.writer = writer
        self.roads = pa.array(layout.roads, pa.string())
        self.corridor = layout.corridor  # chainage and direction only where the net is one road
        self.band_names = [band_column(f) for f in band_hz]

    def add(self, steps: VehicleSteps) -> None:
        if not len(steps):
            return
        e, values = steps.emission, step_values(steps)
        columns = {
            "time_s": steps.time_s, "vehicle_id": dictionary_strings(steps.id_code,
                                                                     steps.id_strings),
            "vehicle_type": dictionary_strings(steps.type_code, steps.type_strings),
            "direction": dictionary_strings(steps.road, self.roads),
            "controlled": steps.controlled, "chainage_m": steps.position_m, "x_m": steps.x_m,
            "y_m": steps.y_m, "z_m": steps.z_m, "lane": steps.lane,
            "edge": dictionary_strings(steps.lane_code, steps.edge_strings),
            "lane_id": dictionary_strings(steps.lane_code, steps.lane_strings),
            "pos_m": steps.lane_pos_m, "grade_pct": values["grade_pct"],
            "speed_kmh": values["speed_kmh"],
            "accel_ms2": steps.accel, "full_throttle": steps.full_throttle,
            "engine_load": steps.engine_load, "engine_brake": steps.engine_brake,
            "engine_brake_kw": steps.engine_brake_kw,
            "service_brake_kw": steps.service_brake_kw, "rolling_dBA": e.rolling_dBA,
            "engine_dBA": e.engine_dBA, "total_dBA": e.total_dBA,
        }
        if not self.corridor:
            del columns["direction"], columns["chainage_m"]
        if self.band_names:
            columns.update(zip(self.band_names, e.bands.T, strict=True))
        self.writer.append(columns)


class PointSourceSink:
    """Every point-source crossing into *writer* (:data:`~hvsumo.trace.POINT_SOURCE_COLUMNS`)."""

    def __init__(self, writer: TraceWriter, layout: NetworkLayout, spacing_m: float = 10.0):
        self.writer = writer
        self.roads = pa.array(layout.roads, pa.string())
        self.elements = network_elements(layout, spacing_m)
        if self.elements is not None:  # a source as its edge, lane and lane position
            lanes = layout.network
            self.lane_ids = pa.array(lanes.lane_ids, pa.string())
            self.edge_ids = pa.array(lanes.edge_ids, pa.string())
            self.ratio = np.where(lanes.ratio > 0, lanes.ratio, 1.0)

    def add(self, steps: VehicleSteps) -> None:
        if self.elements is not None:
            for crossed in steps.crossings.values():
                self._add_network(steps, crossed)
            return
        for road, crossed in steps.crossings.items():
            row = crossed["row"]
            strings = {"vehicle_id": dictionary_strings(steps.id_code[row], steps.id_strings),
                       "vehicle_type": dictionary_strings(steps.type_code[row],
                                                          steps.type_strings),
                       "direction": dictionary_strings(np.full(len(row), road), self.roads),
                       "dominant": dictionary_strings(crossed["dominant"], DOMINANT)}
            self.writer.append({c: strings[c] if c in strings else crossed[c]
                                for c in POINT_SOURCE_COLUMNS})

    def _add_network(self, steps: VehicleSteps, crossed: dict[str, np.ndarray]) -> None:
        row, lane = crossed["row"], crossed["lane_key"].astype(np.int64)
        element = self.elements.element_of(crossed["source_m"])
        plan = self.elements.start_m[element] + 0.5 * self.elements.element_m[element]
        columns = {
            "vehicle_id": dictionary_strings(steps.id_code[row], steps.id_strings),
            "vehicle_type": dictionary_strings(steps.type_code[row], steps.type_strings),
            "edge": dictionary_strings(lane, self.edge_ids),
            "lane_id": dictionary_strings(lane, self.lane_ids),
            "pos_m": plan / self.ratio[lane],
            "dominant": dictionary_strings(crossed["dominant"], DOMINANT)}
        self.writer.append({c: columns[c] if c in columns else crossed[c]
                            for c in NETWORK_POINT_SOURCE_COLUMNS})


class PointSourceMapSink:
    """Per road, the point-source map (:class:`~hvsumo.pointsources.PointSourceMap`): the energy
    every vehicle-step emits into each source's stretch, and the sources' pass-bys."""

    def __init__(self, layout: NetworkLayout, spacing_m: float, period_s: float, step_s: float,
                 vehicle_types: tuple[str, ...]):
        self.roads, self.step_s = layout.roads, step_s
        self.layout = layout
        self.elements = network_elements(layout, spacing_m)
        if self.elements is not None:  # one map over the elements of every lane
            self.maps = [PointSourceMap(spacing_m, self.elements.length_m, period_s,
                                        vehicle_types)]
            return
        self.maps = [PointSourceMap(spacing_m, layout.length_m, period_s, vehicle_types)
                     for _ in self.roads]

    def add(self, steps: VehicleSteps) -> None:
        e = steps.emission
        if self.elements is not None:
            mine = np.flatnonzero(steps.lane_key >= 0)
            self.maps[0].add_dwell(
                steps.step_times, self.step_s, steps.time_s[mine],
                self.elements.virtual(steps.lane_key[mine], steps.position_m[mine]),
                steps.type_index[mine], steps.heavy[mine], e.rolling_dBA[mine],
                e.engine_dBA[mine], e.total_dBA[mine], steps.engine_brake[mine])
            if 0 in steps.crossings:
                self.maps[0].add(steps.crossings[0])
            return
        for road, source_map in enumerate(self.maps):
            mine = steps.on_road(road)
            source_map.add_dwell(steps.step_times, self.step_s, steps.time_s[mine],
                                 steps.position_m[mine], steps.type_index[mine],
                                 steps.heavy[mine], e.rolling_dBA[mine], e.engine_dBA[mine],
                                 e.total_dBA[mine], steps.engine_brake[mine])
            if road in steps.crossings:
                source_map.add(steps.crossings[road])

    def frame(self) -> pd.DataFrame:
        """The maps of the roads driven, one table (with a ``direction`` column); on a network
        that is not one road, per lane element (:meth:`network_frame`)."""
        if self.elements is not None:
            return self.network_frame()
        frames = [m.to_frame().assign(direction=name) for name, m in zip(self.roads, self.maps,
                                                                          strict=True)]
        frames = [f for f in frames if len(f)] or frames[:1]
        return pd.concat(frames, ignore_index=True)


    def network_frame(self) -> pd.DataFrame:
        """The map of a network that is not one road: one row per period and lane element
        that any vehicle reached, keyed by ``edge``, ``lane_id`` and ``pos_m`` (SUMO's lane
        position of the element's start [m]), with ``road`` (its road: the edge, or
        ``":<junction>"`` for a junction's internal lanes), ``length_m`` (its plan length [m]),
        ``x_m``, ``y_m``, ``z_m`` (its middle [m]) and the map's two views; ``LWeq_per_m_dBA``
        is per metre of the element's own length."""
        frame = self.maps[0].to_frame()
        element = self.elements.element_of(frame.pop("source_m").to_numpy())
        lanes = self.layout.network
        lane = self.elements.lane[element]
        start = self.elements.start_m[element]
        length = self.elements.element_m[element]
        ratio = np.where(lanes.ratio > 0, lanes.ratio, 1.0)[lane]
        middle = element_points(lanes, self.elements, element, 0.5)
        keys = pd.DataFrame({
            "edge": np.array(lanes.edge_ids, dtype=object)[lane],
            "lane_id": np.array(lanes.lane_ids, dtype=object)[lane],
            "pos_m": start / ratio,
            "road": np.array(lanes.roads, dtype=object)[lanes.road[lane]],
            "length_m": length, "x_m": middle[:, 0], "y_m": middle[:, 1],
            "z_m": middle[:, 2]})
        dwell = frame["LWeq_dBA"].to_numpy() != 0
        frame["LWeq_per_m_dBA"] = np.where(
            dwell, frame["LWeq_dBA"] - 10.0 * np.log10(np.maximum(length, 1e-3)), 0.0)
        frame = pd.concat([frame[["period", "period_start_s", "period_covered_s"]], keys,
                           frame.drop(columns=["period", "period_start_s",
                                               "period_covered_s"])], axis=1)
        frame["_element"] = element
        frame = frame.sort_values(["period", "lane_id", "pos_m"], kind="stable",
                                  ignore_index=True)
        self.frame_elements = frame.pop("_element").to_numpy()
        return frame

    def element_lines(self) -> list[np.ndarray]:
        """The centre line (rows x, y, z [m]) of the element of each row of the last
        :meth:`network_frame`, for the GeoPackage's line layer."""
        return element_lines(self.layout.network, self.elements, self.frame_elements)


def element_points(lanes, elements, element: np.ndarray, at: float) -> np.ndarray:
    """Points (x, y, z) [m] on each of *element* (indices into *elements*) at fraction *at* of
    its plan length (0 its start, 1 its end), on its lane's shape."""
    out = np.empty((len(element), 3))
    lane = elements.lane[element]
    plan = elements.start_m[element] + at * elements.element_m[element]
    for k in np.unique(lane):
        rows = np.flatnonzero(lane == k)
        out[rows] = lanes.points_at(k, plan[rows])
    return out


def element_lines(lanes, elements, element: np.ndarray) -> list[np.ndarray]:
    """Each of *element*'s centre line as points (x, y, z) [m]: its lane's shape points
    between its start and its end."""
    lines = []
    for e in np.asarray(element, np.int64):
        k = elements.lane[e]
        s = lanes.arc_m(k)
        a, b = elements.start_m[e], elements.start_m[e] + elements.element_m[e]
        inside = (s > a) & (s < b)
        lines.append(lanes.points_at(k, np.concatenate([[a], s[inside], [b]])))
    return lines


#: The columns of ``element_emission.parquet`` holding each band's sound power [dB re 1 pW].
ELEMENT_BAND_COLUMNS = tuple(f"LW_{f}Hz_dB" for f in OCTAVE_BANDS_HZ)


class ElementEmissionSink:
    """Per road element of the point-source map, source and octave band, the energy emitted in
    each time slice of *period_s* (:class:`~hvsumo.element_emission.ElementEmission`): what the
    noise maps propagate and ``element_emission.parquet`` holds.

    A vehicle-step's energy goes to the element under its front, as the map's emitted energy
    (:meth:`PointSourceMap.add_dwell <hvsumo.pointsources.PointSourceMap.add_dwell>`): on a
    corridor road r's stretch i is element r·n + i (n the stretches of a road), on any other
    network the lane elements (:class:`~hvsumo.pointsources.LaneElements`). The sources are
    the rolling and the engine part of each vehicle type at their heights above the road,
    *rolling_height_m* and *engine_height_m* [m] per vehicle type (one source per distinct part
    and height, :func:`~hvsumo.element_emission.element_sources`); a row of a type the scenario
    lacks (type index −1) is heard at the last type's heights, as the receivers hear it.
    """

    def __init__(self, layout: NetworkLayout, spacing_m: float, period_s: float, step_s: float,
                 rolling_height_m, engine_height_m):
        self.layout, self.spacing_m, self.step_s = layout, float(spacing_m), float(step_s)
        self.elements = network_elements(layout, spacing_m)
        if self.elements is not None:
            self.per_road, n = len(self.elements), len(self.elements)
        else:
            self.per_road = len(source_positions(spacing_m, layout.length_m))
            n = self.per_road * len(layout.roads)
        self.part, self.height_m, self._rolling, self._engine = element_sources(
            rolling_height_m, engine_height_m)
        self.emission = ElementEmission(n, len(self.part), period_s)

    @property
    def runs(self) -> np.ndarray:
        """Each element's run: its road on a corridor, its lane elsewhere (int64)."""
        if self.elements is not None:
            return self.elements.lane.astype(np.int64)
        return np.arange(self.emission.n_elements, dtype=np.int64) // self.per_road

    def element_of(self, steps: VehicleSteps) -> np.ndarray:
        """Each row's element (−1 off the elements), as the map's emitted energy takes it."""
        if self.elements is not None:
            x = np.full(len(steps), np.nan)
            on = steps.lane_key >= 0
            x[on] = self.elements.virtual(steps.lane_key[on], steps.position_m[on])
            road = np.zeros(len(steps), np.int64)
        else:
            x, road = steps.position_m, steps.road.astype(np.int64)
        with np.errstate(invalid="ignore"):
            stretch = np.floor(x / self.spacing_m)
        ok = np.isfinite(stretch) & (stretch >= 0) & (stretch < self.per_road)
        return np.where(ok, road * self.per_road + np.where(ok, stretch, 0).astype(np.int64),
                        -1)

    def add(self, steps: VehicleSteps) -> None:
        e = steps.emission
        element = self.element_of(steps)
        kind = steps.type_index
        self.emission.add(steps.step_times, self.step_s, steps.time_s, element,
                          self._rolling[kind], e.rolling_w)
        self.emission.add((), self.step_s, steps.time_s, element, self._engine[kind],
                          e.engine_w)

    def element_keys(self, element: np.ndarray) -> pd.DataFrame:
        """The point-source map's key columns of *element* (indices) and its middle ``x_m``,
        ``y_m``, ``z_m`` on the road surface [m]: on a corridor ``direction`` and
        ``source_m``, on any other network ``edge``, ``lane_id``, ``pos_m`` (SUMO's lane
        position of its start) and ``length_m`` (as in ``point_source_map.csv``)."""
        element = np.asarray(element, np.int64)
        if self.elements is None:
            road, stretch = np.divmod(element, self.per_road)
            source_m = (stretch + 0.5) * self.spacing_m
            xyz = np.zeros((len(element), 3))
            for k, name in enumerate(self.layout.roads):
                mine = road == k
                xyz[mine] = self.layout.centre_at(name, source_m[mine])
            keys = {"direction": np.array(self.layout.roads, dtype=object)[road],
                    "source_m": source_m}
        else:
            lanes = self.layout.network
            lane = self.elements.lane[element]
            ratio = np.where(lanes.ratio > 0, lanes.ratio, 1.0)[lane]
            xyz = element_points(lanes, self.elements, element, 0.5)
            keys = {"edge": np.array(lanes.edge_ids, dtype=object)[lane],
                    "lane_id": np.array(lanes.lane_ids, dtype=object)[lane],
                    "pos_m": self.elements.start_m[element] / ratio,
                    "length_m": self.elements.element_m[element]}
        return pd.DataFrame({**keys, "x_m": xyz[:, 0], "y_m": xyz[:, 1], "z_m": xyz[:, 2]})

    def frame(self) -> pd.DataFrame:
        """``element_emission.parquet``: one row per (slice, element, source) that received
        energy, sorted by slice, the element's keys and part: ``period_start_s`` [s],
        ``period_s`` (T_p, the simulated time of the slice, what the power is averaged over:
        the slice length but for a last slice the run ends in) [s], the element's keys and
        middle (:meth:`element_keys`), ``part`` ("rolling" or "engine"), ``source_height_m``
        [m] and :data:`ELEMENT_BAND_COLUMNS`, the slice's equivalent unweighted octave-band
        sound power L_W,k = 10·lg(E_k / T_p) [dB re 1 pW] (−inf in a band without energy)."""
        cells, level = self.emission.levels()
        p, element, source = cells.T
        frame = pd.concat([
            pd.DataFrame({"period_start_s": p * self.emission.period_s,
                          "period_s": self.emission.covered_s[p]}),
            self.element_keys(element),
            pd.DataFrame({"part": np.array(PARTS, dtype=object)[self.part[source]],
                          "source_height_m": self.height_m[source]}),
            pd.DataFrame(level, columns=list(ELEMENT_BAND_COLUMNS))], axis=1)
        order = ["period_start_s", *(["direction", "source_m"] if self.elements is None
                                     else ["lane_id", "pos_m"]), "part", "source_height_m"]
        return frame.sort_values(order, kind="stable", ignore_index=True)


class VehicleStatsSink:
    """Per vehicle, its statistics (:class:`~hvsumo.vehicle_stats.VehicleStats`): times, speeds,
    brakes' energy, and its point sources' levels."""

    def __init__(self, layout: NetworkLayout, spacing_m: float, step_s: float,
                 ballistic: bool = False):
        self.stats = VehicleStats(spacing_m, ballistic)
        self.road_names = np.array(layout.roads, dtype=object)
        self.step_s = step_s

    def add(self, steps: VehicleSteps) -> None:
        self.stats.add_step(steps.vehicle, steps.time_s, steps.vehicle_id, steps.vehicle_type,
                            steps.controlled, steps.speed, steps.stalled,
                            self.road_names[steps.road], steps.engine_brake_kw * self.step_s,
                            steps.service_brake_kw * self.step_s, self.step_s,
                            steps.full_throttle)
        for crossed in steps.crossings.values():
            self.stats.add_sources(steps.vehicle[crossed["row"]], crossed["total_dBA"],
                                   crossed["dominant"], crossed.get("length_m"))

    def frame(self) -> pd.DataFrame:
        """One row per vehicle (:meth:`~hvsumo.vehicle_stats.VehicleStats.frame`)."""
        return self.stats.frame()


class ReferenceSink:
    """The point sources of the reference trucks, for the figures: on road 0 the first vehicle
    of each of the *trucks* types (set against the analytic profile), on road 1 (the opposite
    carriageway, where there is one) the first heavy vehicle (the descent). On a network that
    is not one road, the first vehicle of each truck type along its own route
    (:class:`~hvsumo.run.routes.RouteReferences`, :attr:`along_routes`; :meth:`trucks` then
    gives ``route_m``)."""

    def __init__(self, layout: NetworkLayout, trucks, spacing_m: float = 10.0):
        self.road_names = layout.roads
        self.corridor = layout.corridor
        self.along_routes = None if layout.corridor else RouteReferences(layout)
        self.elements = None if layout.corridor else network_elements(layout, spacing_m)
        self.n_trucks = len(trucks)
        self.reference: dict[str, str] = {}            # truck type → id of its first vehicle
        self._codes: list[int] = []                    # their vehicle codes
        self._rows: list[pd.DataFrame] = []
        self._descent_code: int | None = None
        self._descent: list[pd.DataFrame] = []

    def add(self, steps: VehicleSteps) -> None:
        if not self.corridor:  # the first truck of each type, along its own route
            self.along_routes.add(steps, self.elements)
            return
        for road, crossed in steps.crossings.items():
            if road == 0:
                self._climb(steps, crossed)
            elif road == 1:
                self._descend(steps, crossed)

    def _climb(self, steps: VehicleSteps, crossed: dict[str, np.ndarray]) -> None:
        row = crossed["row"]
        if len(self.reference) < self.n_trucks:
            heavy = np.flatnonzero(crossed["heavy"] & (steps.truck[row] >= 0))  # (driven types)
            _, first = np.unique(steps.truck[row[heavy]], return_index=True)
            for k in heavy[np.sort(first)]:  # in the order they crossed
                type_id = steps.vehicle_type[row[k]]
                if type_id not in self.reference:
                    self.reference[type_id] = steps.vehicle_id[row[k]]
                    self._codes.append(steps.vehicle[row[k]])
        mine = np.flatnonzero(np.isin(steps.vehicle[row], self._codes))
        if len(mine):
            self._rows.append(self._frame(steps, crossed, mine, 0))

    def _descend(self, steps: VehicleSteps, crossed: dict[str, np.ndarray]) -> None:
        row = crossed["row"]
        heavy = np.flatnonzero(crossed["heavy"])
        if not len(heavy):
            return
        if self._descent_code is None:
            self._descent_code = steps.vehicle[row[heavy[0]]]
        mine = heavy[steps.vehicle[row[heavy]] == self._descent_code]
        if len(mine):
            self._descent.append(self._frame(steps, crossed, mine, 1))

    def _frame(self, steps: VehicleSteps, crossed: dict[str, np.ndarray], at: np.ndarray,
               road: int) -> pd.DataFrame:
        """The crossings *at* as a table (the columns of the point-source stream)."""
        r = crossed["row"][at]
        frame = pd.DataFrame({
            "time_s": crossed["time_s"][at],
            "vehicle_id": pd.Series(steps.vehicle_id[r], dtype=object, copy=False, index=at),
            "vehicle_type": pd.Series(steps.vehicle_type[r], dtype=object, copy=False,
                                      index=at),
            "source_m": crossed["source_m"][at], **{c: crossed[c][at] for c in CROSSING_VALUES},
            "dominant": np.where(crossed["dominant"][at], "engine", "rolling")}, index=at)
        frame["heavy"] = crossed["heavy"][at]
        frame["direction"] = self.road_names[road]
        return frame

    def trucks(self) -> dict[str, pd.DataFrame]:
        """Truck type → point sources of its first vehicle (source_m, levels, speed …; on a
        network that is not one road route_m, edge, lane_id and pos_m)."""
        if self.along_routes is not None:
            return self.along_routes.trucks()
        if not self._rows:
            return {}
        kept = pd.concat(self._rows, ignore_index=True)
        return {t: kept[kept.vehicle_id == vid].drop(columns="heavy").reset_index(drop=True)
                for t, vid in self.reference.items()}

    def descent(self) -> pd.DataFrame | None:
        """The point sources of the first heavy vehicle on the descent (None without one)."""
        return pd.concat(self._descent, ignore_index=True) if self._descent else None


class ReceiverSink:
    """The levels at the receivers (:class:`~hvsumo.run.receivers.ReceiverPass`), their step levels
    streamed into *stream*."""

    def __init__(self, receivers: ReceiverPass, stream: TraceWriter | None = None):
        self.receivers, self.stream = receivers, stream

    def add(self, steps: VehicleSteps) -> None:
        series = self.receivers.add(steps)
        if self.stream is not None:
            self.stream.append(series)


@dataclass
class RunSinks:
    """The sinks of a run's passes, by role; :meth:`all` in the order the passes feed them."""

    trace: TraceSink
    sources: PointSourceSink
    map: PointSourceMapSink
    stats: VehicleStatsSink
    references: ReferenceSink
    elements: ElementEmissionSink
    receivers: ReceiverSink | None = None

    def all(self) -> list:
        return [s for s in (self.receivers, self.trace, self.stats, self.map, self.elements,
                            self.sources, self.references) if s is not None]
