"""Vectorised passes over a run's table: SUMO's FCD and the controller's log → every output.

A run's per-vehicle work happens here, after SUMO has stepped, as numpy over chunks of whole
steps (:func:`hvsumo.fcd.read_fcd`), never per step in Python. Per chunk, :class:`RunPasses`:

1. decodes SUMO's columns: the vType (without SUMO's ``@vehicle`` copy suffix), chainage and lane
   index from the lane id and position (:meth:`~hvsumo.layout.NetworkLayout.lane_table`, one
   lookup per distinct lane), grade = tan(slope);
2. joins the controller's log (per plugin truck and step: full throttle, stalled) on
   (step, vehicle);
3. engine load: 1 where the truck is at full throttle, else the tractive force used over the
   full-throttle force from SUMO's speed, slope and acceleration
   (:func:`~hvsumo.dynamics.engine_load`); 0 for cars and SUMO-driven trucks;
4. rolling, engine and total L_WA (and bands, and the receivers' octave powers from the same band
   sums) with :func:`~hvsumo.emission.vehicle_levels`
   (or, with ``[emission] model = "cnossos"``, what
   :func:`~hvsumo.emission.cnossos_vehicle_levels` computes, from octave powers that the
   receivers use too; its "engine" is CNOSSOS-EU's propulsion noise);
5. writes the trace, interpolates the point sources each vehicle crossed
   (:class:`~hvsumo.pointsources.PointSourceCrossings`), streams them, and accumulates the
   point-source map, the per-vehicle statistics and the reference trucks of the figures.

Memory holds one chunk, one sample per vehicle in the network and per-vehicle and per-source
sums, so it does not grow with the simulated duration.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc

from hvsumo.dynamics import AccelerationCoefficients, TruckSpec, engine_load, stack_trucks
from hvsumo.emission import (
    band_frequencies,
    cnossos_octave_sound_power,
    octave_power_levels,
    vehicle_levels,
)
from hvsumo.fcd import base_type
from hvsumo.grouping import VehicleCodes
from hvsumo.layout import NetworkLayout
from hvsumo.octaves import N_BANDS, OCTAVE_BANDS_HZ
from hvsumo.pointsources import (
    DEFAULT_VALUE_COLUMNS,
    PointSourceCrossings,
    PointSourceMap,
    engine_dominated,
)
from hvsumo.receivers import ReceiverPass
from hvsumo.scenario import EmissionSpec, OutputSpec
from hvsumo.summary import VehicleStats
from hvsumo.trace import POINT_SOURCE_COLUMNS, TraceWriter, band_column


def _dictionary(column: pa.ChunkedArray | pa.Array) -> tuple[np.ndarray, pa.Array]:
    """(indices, distinct values) of a string column, nulls as index −1."""
    encoded = pc.dictionary_encode(column)
    if isinstance(encoded, pa.ChunkedArray):
        encoded = encoded.combine_chunks()
    indices = encoded.indices.to_numpy(zero_copy_only=False)
    if encoded.null_count:
        indices = np.where(encoded.is_valid().to_numpy(zero_copy_only=False), indices, -1)
    return indices.astype(np.intp), encoded.dictionary


def _strings(indices: np.ndarray, dictionary: pa.Array) -> pa.DictionaryArray:
    """The strings dictionary[indices] as an Arrow dictionary array (no string per row)."""
    return pa.DictionaryArray.from_arrays(np.asarray(indices, np.int32), dictionary)


#: The strings of the direction and dominant columns, by index (south, engine dominated).
DIRECTIONS = pa.array(["north", "south"], pa.string())
DOMINANT = pa.array(["rolling", "engine"], pa.string())
DIRECTION_NAMES = np.array(DIRECTIONS.to_pylist(), dtype=object)


def _float(table: pa.Table, name: str) -> np.ndarray:
    """A numeric FCD column as float64; zeros for one SUMO left out (z and slope on a net
    without elevation)."""
    if name not in table.column_names:
        return np.zeros(table.num_rows)
    return table.column(name).to_numpy().astype(np.float64)


class RunPasses:
    """The passes of one run, fed chunk by chunk (see the module notes).

    Parameters
    ----------
    trucks : dict
        vType id → TruckSpec of the heavy vehicle types.
    controlled : bool
        Whether the trucks were plugin-driven (else SUMO drove them: engine load 0).
    layout : NetworkLayout
    step_s : float
        SUMO step [s].
    output : OutputSpec
        Point-source spacing, map period and whether bands are wanted.
    trace, sources : TraceWriter
        The trace and the point-source stream.
    vehicle_types : tuple of str
        Every vehicle type of the scenario (the map's per-type energy shares).
    emission : EmissionSpec
        The emission model: the paper's (Nord2000 rolling, TNM full-throttle engine, with the
        engine load) or CNOSSOS-EU (speed and grade only; octave bands).
    engine_brake : EngineBrakeNoise
        Which trucks have loud engine brakes, and how loud.
    receivers, receiver_stream : ReceiverPass and TraceWriter, optional
        The levels at the scenario's receivers, and the stream of their step levels
        (:attr:`ReceiverPass.level_columns <hvsumo.receivers.ReceiverPass>`).
    """

    def __init__(self, trucks: dict[str, TruckSpec], controlled: bool, layout: NetworkLayout,
                 step_s: float, output: OutputSpec, trace: TraceWriter, sources: TraceWriter,
                 vehicle_types: tuple[str, ...] = (), emission: EmissionSpec | None = None,
                 engine_brake: EngineBrakeNoise | None = None,
                 receivers: ReceiverPass | None = None,
                 receiver_stream: TraceWriter | None = None):
        self.trucks, self.controlled, self.layout, self.step_s = trucks, controlled, layout, step_s
        self.trace, self.sources, self.bands = trace, sources, output.bands
        self._truck_index = {t: i for i, t in enumerate(trucks)}
        self._type_index = {t: i for i, t in enumerate(vehicle_types)}
        specs = list(trucks.values())
        fleet = stack_trucks(specs) if specs else None
        self._coefficients = AccelerationCoefficients.of(fleet) if specs else None
        self._axles = fleet.axles if specs else np.zeros(0)
        emission = self.emission = emission or EmissionSpec()
        frequencies = OCTAVE_BANDS_HZ if emission.model == "cnossos" else band_frequencies()
        self._band_names = [band_column(f) for f in frequencies] if output.bands else []
        directions = tuple(layout.routes)
        values = (*DEFAULT_VALUE_COLUMNS, "engine_brake_kw", "service_brake_kw")
        self.crossings = {d: PointSourceCrossings(output.point_spacing_m, layout.length_m,
                                                  values, reverse=d == "south")
                          for d in directions}
        self.maps = {d: PointSourceMap(output.point_spacing_m, layout.length_m, output.period_s,
                                       vehicle_types) for d in directions}
        self.engine_brake = engine_brake or EngineBrakeNoise()
        self.receivers, self.receiver_stream = receivers, receiver_stream
        self.stats = VehicleStats(output.point_spacing_m)
        self.reference: dict[str, str] = {}          # truck type → id of its first vehicle
        self.descent_reference: pd.DataFrame | None = None  # the first heavy vehicle going down
        self._reference_rows: list[pd.DataFrame] = []
        self._reference_codes: list[int] = []       # their vehicles' codes
        self._descent_code: int | None = None       # the descent reference's vehicle code
        self._references_done = False
        self._vehicles = VehicleCodes()

    def add(self, chunk: pa.Table, control: np.ndarray | None = None,
            control_ids: list[str] = ()) -> None:
        """One chunk of whole steps of the FCD, and the controller's log records of those
        steps (:class:`~hvsumo.control_log.ControlLogReader`) with the trucks' ids by slot."""
        step_times = np.unique(chunk.column("timestep_time").to_numpy())
        if chunk.column("vehicle_id").null_count:  # the row of a step without vehicles
            chunk = chunk.filter(pc.is_valid(chunk.column("vehicle_id")))
        n = chunk.num_rows
        if n == 0:
            for direction in self.maps:
                self.crossings[direction].cross(step_times[-1], np.empty(0, np.intp),
                                                np.empty(0), self._empty_values(),
                                                step_times=step_times)
                self.maps[direction].add_dwell(step_times, self.step_s, [], [], [], [], [], [],
                                               [])
            if self.receivers is not None:
                none, bands = np.zeros(0), np.zeros((0, N_BANDS))
                self._receivers(step_times, none, none, none.astype(bool), none.astype(np.intp),
                                none.astype(object), bands, bands, none.astype(bool))
            return
        time_s = chunk.column("timestep_time").to_numpy()
        ids = chunk.column("vehicle_id")
        # vehicles as codes (strings only per distinct id, and where an output needs them)
        id_index, id_dictionary = _dictionary(ids)
        id_names = id_dictionary.to_pylist()
        vehicle = self._vehicles.codes(id_names)[id_index]
        id_values = np.array(id_names, dtype=object)[id_index]
        type_code, type_ids = _dictionary(chunk.column("vehicle_type"))
        names = base_type(type_ids)
        type_strings = pa.array(names, pa.string())
        vehicle_type = np.array(names, dtype=object)[type_code]
        truck = np.array([self._truck_index.get(t, -1) for t in names], np.intp)[type_code]
        kind = np.array([self._type_index.get(t, -1) for t in names], np.intp)[type_code]
        lane_code, lane_ids = _dictionary(chunk.column("vehicle_lane"))
        start, ratio, lane_index, south_lane = self.layout.lane_table(lane_ids.to_pylist())
        south = south_lane[lane_code]
        chainage = start[lane_code] + ratio[lane_code] * _float(chunk, "vehicle_pos")
        speed = _float(chunk, "vehicle_speed")
        accel = _float(chunk, "vehicle_acceleration")
        grade = np.tan(np.radians(_float(chunk, "vehicle_slope")))
        heavy = truck >= 0
        controlled = heavy & self.controlled

        full_throttle, stalled = np.zeros(n, bool), np.zeros(n, bool)
        load, engine_kw, service_kw = np.zeros(n), np.zeros(n), np.zeros(n)
        if controlled.any():
            rows = np.flatnonzero(controlled)
            logged = _join_log(np.rint(time_s[rows] / self.step_s).astype(np.int64),
                               vehicle[rows], control, control_ids, self._vehicles)
            full_throttle[rows], stalled[rows] = logged["full_throttle"], logged["stalled"]
            engine_kw[rows], service_kw[rows] = logged["engine_brake_kw"], \
                logged["service_brake_kw"]
            ft = full_throttle[rows]
            part = rows[~ft]
            load[rows[ft]] = 1.0
            if len(part):
                load[part] = engine_load(self._coefficients.take(truck[part]), speed[part],
                                         grade[part], accel[part])
        # a loud engine brake: its truck is among the engine_brake_share, and it brakes
        engine_brake = (engine_kw > 0) & self._loud(id_values, engine_kw > 0)
        brake_db = np.where(engine_brake, self.engine_brake.delta_db, 0.0)
        axles = np.full(n, 4.0)  # (cars: unused by their category 1 rolling noise)
        axles[heavy] = self._axles[truck[heavy]]
        em = self.emission
        slope = grade if em.gradient_correction else 0.0
        if em.model == "cnossos":  # its octave powers serve the levels and the receivers
            rolling_w, engine_w = cnossos_octave_sound_power(
                speed, heavy, axles, slope, em.temperature_c, em.coefficients, brake_db)
            rolling, engine, total, bands = octave_power_levels(rolling_w, engine_w, self.bands)
        elif self.receivers is not None:  # the levels and the receivers' octave powers
            rolling, engine, total, bands, rolling_w, engine_w = vehicle_levels(
                speed, heavy, axles, load, self.bands, brake_db, octaves=True)
        else:
            rolling, engine, total, bands = vehicle_levels(speed, heavy, axles, load,
                                                           self.bands, brake_db)
        if self.receivers is not None:
            self._receivers(step_times, time_s, chainage, south, kind, id_values, rolling_w,
                            engine_w, engine_brake)

        columns = {
            "time_s": time_s, "vehicle_id": ids, "vehicle_type": _strings(type_code, type_strings),
            "direction": _strings(south, DIRECTIONS), "controlled": controlled,
            "chainage_m": chainage, "x_m": _float(chunk, "vehicle_x"),
            "y_m": _float(chunk, "vehicle_y"), "z_m": _float(chunk, "vehicle_z"),
            "lane": lane_index[lane_code], "grade_pct": 100.0 * grade, "speed_kmh": 3.6 * speed,
            "accel_ms2": accel, "full_throttle": full_throttle, "engine_load": load,
            "engine_brake": engine_brake, "engine_brake_kw": engine_kw,
            "service_brake_kw": service_kw, "rolling_dBA": rolling, "engine_dBA": engine,
            "total_dBA": total,
        }
        if self._band_names:
            columns.update(zip(self._band_names, bands.T, strict=True))
        self.trace.append(columns)
        self.stats.add_step(vehicle, time_s, id_values, vehicle_type, controlled, speed, stalled,
                            DIRECTION_NAMES[south.view(np.int8)],
                            engine_kw * self.step_s, service_kw * self.step_s)

        on_road = np.isfinite(chainage)
        for name in self.maps:
            mine = np.flatnonzero(on_road & (south if name == "south" else ~south))
            self.maps[name].add_dwell(step_times, self.step_s, time_s[mine], chainage[mine],
                                      kind[mine], heavy[mine], rolling[mine],
                                      engine[mine], total[mine], engine_brake[mine])
            crossed = self.crossings[name].cross(
                time_s[mine], vehicle[mine], chainage[mine],
                {c: columns[c][mine] for c in self.crossings[name].value_columns},
                step_times=step_times)
            if crossed is None:
                continue
            row = mine[crossed.pop("row")]  # the chunk's row of each crossing
            crossed["heavy"] = heavy[row]
            dominant = engine_dominated(crossed["engine_dBA"], crossed["rolling_dBA"])
            strings = {"vehicle_id": _strings(id_index[row], id_dictionary),
                       "vehicle_type": _strings(type_code[row], type_strings),
                       "direction": _strings(np.full(len(row), name == "south"), DIRECTIONS),
                       "dominant": _strings(dominant, DOMINANT)}
            self.sources.append({c: strings[c] if c in strings else crossed[c]
                                 for c in POINT_SOURCE_COLUMNS})
            self.maps[name].add(crossed)
            self.stats.add_sources(vehicle[row], crossed["total_dBA"], dominant)
            if name == "north":  # the figures set the climb against the analytic profile
                self._keep_reference(crossed, row, vehicle, id_values, vehicle_type, truck)
            else:
                self._keep_descent_reference(crossed, row, vehicle, id_values, vehicle_type)
        # a vehicle absent from a whole chunk has left (SUMO's ids do not come back)
        self._references_done = len(self.reference) == len(self.trucks) > 0 and not np.isin(
            self._reference_codes, vehicle).any()

    def _receivers(self, step_times, *rows) -> None:
        series = self.receivers.add(step_times, *rows)
        if self.receiver_stream is not None:
            self.receiver_stream.append(series)

    def _loud(self, ids: np.ndarray, braking: np.ndarray) -> np.ndarray:
        """Whether each row's vehicle has a loud engine brake: drawn once per vehicle from the
        run's seed and its id (the same vehicle is loud in every chunk and every rerun)."""
        loud = np.zeros(len(ids), bool)
        share = self.engine_brake.share
        if share <= 0 or not braking.any():
            return loud
        rows = np.flatnonzero(braking)
        codes, unique = pd.factorize(ids[rows])
        seed = self.engine_brake.seed
        draw = np.array([zlib.crc32(f"{seed}:{vid}".encode()) / 2**32 < share
                         for vid in unique], bool)
        loud[rows] = draw[codes]
        return loud

    def point_source_map(self) -> pd.DataFrame:
        """The maps of the directions driven, one table (with a ``direction`` column)."""
        frames = [m.to_frame().assign(direction=name) for name, m in self.maps.items()]
        frames = [f for f in frames if len(f)] or frames[:1]
        return pd.concat(frames, ignore_index=True)

    def _empty_values(self) -> dict[str, np.ndarray]:
        return {c: np.empty(0) for c in self.crossings["north"].value_columns}

    def _crossing_frame(self, crossed: dict[str, np.ndarray], at: np.ndarray, row: np.ndarray,
                        id_values: np.ndarray, vehicle_type: np.ndarray,
                        direction: str) -> pd.DataFrame:
        """The crossings *at* as a table (the columns of the point-source stream, index *at*)."""
        r = row[at]
        values = {c: crossed[c][at] for c in self.crossings[direction].value_columns}
        frame = pd.DataFrame({
            "time_s": crossed["time_s"][at],
            "vehicle_id": pd.Series(id_values[r], dtype=object, copy=False, index=at),
            "vehicle_type": pd.Series(vehicle_type[r], dtype=object, copy=False, index=at),
            "source_m": crossed["source_m"][at], **values,
            "dominant": np.where(engine_dominated(values["engine_dBA"], values["rolling_dBA"]),
                                 "engine", "rolling")}, index=at)
        frame["heavy"] = crossed["heavy"][at]
        frame["direction"] = direction
        return frame

    def _keep_reference(self, crossed: dict[str, np.ndarray], row: np.ndarray,
                        vehicle: np.ndarray, id_values: np.ndarray, vehicle_type: np.ndarray,
                        truck: np.ndarray) -> None:
        """Keep the point sources of the first vehicle of each truck type (for the figures)."""
        if len(self.reference) < len(self.trucks):
            heavy = np.flatnonzero(crossed["heavy"])
            types, first = np.unique(truck[row[heavy]], return_index=True)
            for k in heavy[np.sort(first)]:  # in the order they crossed
                type_id = vehicle_type[row[k]]
                if type_id not in self.reference:
                    self.reference[type_id] = id_values[row[k]]
                    self._reference_codes.append(vehicle[row[k]])
        mine = np.flatnonzero(np.isin(vehicle[row], self._reference_codes))
        if len(mine):
            self._reference_rows.append(self._crossing_frame(crossed, mine, row, id_values,
                                                             vehicle_type, "north"))

    def _keep_descent_reference(self, crossed: dict[str, np.ndarray], row: np.ndarray,
                                vehicle: np.ndarray, id_values: np.ndarray,
                                vehicle_type: np.ndarray) -> None:
        """Keep the point sources of the first heavy vehicle on the descent (for its figure)."""
        heavy = np.flatnonzero(crossed["heavy"])
        if not len(heavy):
            return
        if self._descent_code is None:
            self._descent_code = vehicle[row[heavy[0]]]
        mine = heavy[vehicle[row[heavy]] == self._descent_code]
        if not len(mine):
            return
        frame = self._crossing_frame(crossed, mine, row, id_values, vehicle_type, "south")
        self.descent_reference = frame if self.descent_reference is None else pd.concat(
            [self.descent_reference, frame], ignore_index=True)

    def references_done(self) -> bool:
        """Whether the reference trucks are final: every truck type has its first vehicle, and
        each of them had left the road by the last chunk (its point sources are all kept)."""
        return self._references_done

    def reference_trucks(self) -> dict[str, pd.DataFrame]:
        """Truck type → point sources of its first vehicle (source_m, levels, speed …)."""
        if not self._reference_rows:
            return {}
        kept = pd.concat(self._reference_rows, ignore_index=True)
        return {t: kept[kept.vehicle_id == vid].drop(columns="heavy").reset_index(drop=True)
                for t, vid in self.reference.items()}


@dataclass(frozen=True)
class EngineBrakeNoise:
    """Loud engine brakes: a *share* of the trucks [0..1], drawn per vehicle from the run's
    *seed*, whose engine level while the engine brake works is the propulsion level at that
    speed plus *delta_db* [dB]."""

    share: float = 0.0
    delta_db: float = 0.0
    seed: int = 0


def _join_log(step: np.ndarray, vehicle: np.ndarray, log: np.ndarray | None,
              control_ids: list[str], codes: VehicleCodes) -> dict[str, np.ndarray]:
    """The controller's log values (full_throttle, stalled, engine_brake_kw, service_brake_kw)
    for each (step, vehicle code) row, from its records (:mod:`hvsumo.control_log`), the
    trucks' ids by slot and the vehicles' *codes* (one lookup per truck in the records); False
    and 0 where the log has no row (the truck had not yet been seen by the controller)."""
    n = len(step)
    names = ("full_throttle", "stalled", "engine_brake_kw", "service_brake_kw")
    empty = {c: np.zeros(n, bool if c in names[:2] else float) for c in names}
    if log is None or not len(log):
        return empty
    slots, slot_of_record = np.unique(log["slot"], return_inverse=True)
    log_vehicle = codes.lookup([control_ids[k] for k in slots.tolist()])[slot_of_record]
    known = np.flatnonzero(log_vehicle >= 0)  # (a truck the FCD has not shown: no row asks)
    if not len(known):
        return empty
    width = max(int(vehicle.max()), int(log_vehicle.max())) + 1
    key = step * width + vehicle
    log_key = log["step"][known].astype(np.int64) * width + log_vehicle[known]
    order = np.argsort(log_key, kind="stable")
    log_key = log_key[order]
    at = np.minimum(np.searchsorted(log_key, key), len(log_key) - 1)
    found = log_key[at] == key
    rows = known[order[at]]
    return {c: np.where(found, log[c][rows], False if c in names[:2] else 0.0) for c in names}
