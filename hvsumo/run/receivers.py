"""Levels at receivers (houses) from every vehicle-step: ISO 9613-2 by a precomputed lookup.

Each vehicle is two omnidirectional point sources on its carriageway's centre line at its
front's chainage: its rolling noise at one height above the road, its engine (propulsion) noise
at another (per vehicle type: the run's
:attr:`~hvsumo.run.runner.RunContext.source_heights`; e.g. a B-double's tyres at 0.01 m and
its exhaust stack at 3.66 m, a car's engine at 0.30 m). For each receiver, distinct source
height, direction and source position along the road (every :data:`TABLE_STEP_M`), the
attenuation of each octave band 63 Hz – 8 kHz is computed once
(:func:`hvsumo.road_attenuation.road_attenuation`: ISO 9613-2 over flat open ground at local
heights, D_c = 0, corrected where the run's :class:`~hvsumo.run.site.Site` has terrain,
barriers, buildings, ground areas or the alternative ground method) and stored as the linear
factor
10^((A_f,k − A_k)/10) with the A-weighting A_f. A run's propagation then costs one gather per
part (its height and position indexed together) and one energy sum per vehicle-step and
receiver:

    E_rec(step) = Σ_vehicles Σ_parts Σ_k W_part,k · 10^((A_f,k − A_k(rec, h_part, position))/10)

with the vehicle's octave-band sound power W_k [pW] of each part
(:func:`hvsumo.emission.octave_sound_power`), and the step's level at the receiver is
L_Aeq,step = 10·lg E_rec(step) (+ 2.5 dB 1 m in front of a façade). No ambient noise is
modelled: a step without vehicles is floored at 0 dB(A).

What is kept, per receiver:

* the step levels' energy (8 bytes a step: a day of 0.5 s steps is 1.4 MB), for LA10, LA90 and
  LAmax, whose time base is the step;
* per clock hour, the energy of each vehicle type and of the engines (LAeq per hour and the
  shares);
* per heavy vehicle, its own pass-by: the energy it brings (SEL), its engines' part, its
  highest step level (LAmax), the time of that maximum and whether a loud engine brake worked
  then.

The step series of every part are streamed to ``receiver_levels.parquet`` as they come.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from hvsumo.cortn import FACADE_CORRECTION_DB
from hvsumo.decibel import to_energy, to_level
from hvsumo.metrics import (
    HOUR_S,
    NSW_NIGHT,
    hourly_laeq,
    nsw_max_noise_events,
    percentile_level,
    period_mask,
    period_metrics,
    period_steps,
)
from hvsumo.octaves import N_BANDS, octave_a_weighting
from hvsumo.road_attenuation import road_attenuation
from hvsumo.run.receiver_placement import TABLE_STEP_M, LaneBins, receiver_columns
from hvsumo.run.site import Site
from hvsumo.run.vehicle_steps import VehicleSteps
from hvsumo.scenario import PropagationSpec, Receiver
from hvsumo.sumo.layout import NetworkLayout

#: Floor of a step's level at a receiver [dB(A)]: no ambient noise is modelled.
FLOOR_DBA = 0.0
#: Vehicle-steps gathered at once (bounds the gather's temporary memory: block × receivers × 8
#: float32).
_ROW_BLOCK = 4096
#: Columns of ``receiver_levels.parquet``: per step and receiver, the step's LAeq and the heavy
#: vehicles' and the engines' parts of it [dB(A)]; then ``<type>_LAeq_dBA`` per vehicle type.
RECEIVER_LEVEL_COLUMNS: dict[str, str] = {
    "time_s": "float64", "receiver": "string", "LAeq_dBA": "float64",
    "heavy_LAeq_dBA": "float64", "engine_LAeq_dBA": "float64"}


def place_receivers(receivers: tuple[Receiver, ...], layout: NetworkLayout,
                    source: str | None = None, cutoff_m: float = 1000.0,
                    terrain=None) -> pd.DataFrame:
    """:func:`~hvsumo.run.receiver_placement.receiver_columns` as a DataFrame: one row per
    receiver, ``name``, ``x_m``, ``y_m``, ``z_m``, ``chainage_m``, ``offset_m``,
    ``height_m`` [m], ``facade`` and ``line``."""
    return pd.DataFrame(receiver_columns(receivers, layout, source, cutoff_m, terrain))


class ReceiverPass:
    """Accumulates the levels at the scenario's receivers, chunk by chunk (module notes).

    Parameters
    ----------
    receivers : tuple of Receiver
    propagation : PropagationSpec
    layout : NetworkLayout
    step_s : float
        SUMO step [s] (the time base of the step levels).
    vehicle_types : tuple of str
        Every vehicle type of the scenario (the per-type parts).
    heavy_types : collection of str
        The heavy ones (their pass-bys are the events).
    start_clock_s : float
        Time of day at simulation time 0 [s after midnight] (the NSW periods).
    source : str, optional
        The scenario file (for the errors of misplaced receivers).
    source_heights : mapping
        Vehicle type → (rolling_m, engine_m): the heights of its two sources above the road
        [m], for every type of *vehicle_types* (a run's
        :attr:`~hvsumo.run.runner.RunContext.source_heights`).
    site : Site, optional
        Terrain, barriers, buildings and ground areas (:func:`~hvsumo.run.site.build_site`);
        None: flat open ground.
    """

    def __init__(self, receivers: tuple[Receiver, ...], propagation: PropagationSpec,
                 layout: NetworkLayout, step_s: float, vehicle_types: tuple[str, ...],
                 heavy_types=(), start_clock_s: float = 0.0, source: str | None = None, *,
                 source_heights: Mapping[str, tuple[float, float]], site: Site | None = None):
        self.receivers, self.step_s, self.start_clock_s = receivers, step_s, start_clock_s
        self.site = site or Site()
        self.sites = place_receivers(receivers, layout, source, propagation.cutoff_m,
                                     self.site.terrain)
        self.types = tuple(vehicle_types)
        self._heavy_type = np.array([t in set(heavy_types) for t in self.types], bool)
        self._facade = np.where(self.sites.facade.to_numpy(bool), FACADE_CORRECTION_DB, 0.0)
        self.positions = np.arange(0.0, layout.length_m + TABLE_STEP_M / 2, TABLE_STEP_M)
        heights = np.array([source_heights[t] for t in self.types], float).reshape(-1, 2)
        #: the distinct source heights [m] the tables hold, and each type's (rolling, engine)
        self.source_heights_m, index = np.unique(heights, return_inverse=True)
        self._height_index = index.reshape(heights.shape).astype(np.intp)
        self._propagation = propagation
        self._xyz = self.sites[["x_m", "y_m", "z_m"]].to_numpy()
        self._roads = np.array(layout.roads, dtype=object)
        #: on a corridor a table per road (``layout.roads``' order), elsewhere one
        self.corridor = layout.network is None
        self._bins = None
        self._error: Exception | None = None
        # the road points of each table: (points, heard by each receiver, lane of each point);
        # a table per road index (one over the lanes near the receivers elsewhere)
        self._table_points = [self._network_points(layout, propagation)] \
            if layout.network is not None else [
                (layout.centre_at(name, self.positions), None, None) for name in layout.roads]
        self._tables: list[np.ndarray | None] = [None] * len(self._table_points)
        # the same without the barriers and buildings (terrain kept): the insertion loss's
        self._open_tables: list[np.ndarray | None] = [None] * len(self._table_points)
        self._stride = [len(points) for points, _, _ in self._table_points]  # rows per height
        n_rec = len(receivers)
        self.level_columns = {**RECEIVER_LEVEL_COLUMNS,
                              **{f"{t}_LAeq_dBA": "float64" for t in self.types}}
        self._times: list[np.ndarray] = []
        self._energy: list[np.ndarray] = []            # (n_rec, steps) per chunk
        # what the outputs derive from the sums, computed once after the last chunk
        self._levels: tuple[np.ndarray, np.ndarray] | None = None
        self._events: pd.DataFrame | None = None
        self._hours: dict[int, np.ndarray] = {}         # hour → (n_rec, types + engine)
        self._ids: dict[str, int] = {}                  # heavy vehicle → row of the events
        self._event_type: list[int] = []
        self._event_road: list[int] = []
        shape = (0, n_rec)
        self._ev = {"energy": np.zeros(shape), "engine": np.zeros(shape),
                    "max": np.zeros(shape), "t_max": np.zeros(shape),
                    "brake": np.zeros(shape, bool)}

    def _network_points(self, layout: NetworkLayout, propagation: PropagationSpec) -> tuple:
        """The lookup of a network that is not one road: every :data:`TABLE_STEP_M` along each
        lane that comes within the cut-off of a receiver (the others are not tabulated); a
        receiver hears only the bins within the cut-off of it."""
        bins = LaneBins(layout)
        xyz = self._xyz
        heard = np.zeros(len(bins.count), bool)  # lanes within the cut-off of a receiver
        for k in range(len(xyz)):  # one receiver at a time: no (receivers × city) matrix
            close = bins.distances(xyz[k:k + 1, :2])[0] <= propagation.cutoff_m
            heard[np.unique(bins.lane[close])] = True
        lanes = np.flatnonzero(heard)
        keep = heard[bins.lane]
        near = np.hypot(bins.points[keep, 0] - xyz[:, None, 0],
                        bins.points[keep, 1] - xyz[:, None, 1]) <= propagation.cutoff_m
        first = np.full(len(bins.count), -1, np.int64)
        first[lanes] = np.concatenate([[0], np.cumsum(bins.count[lanes])[:-1]])
        self._bins = (first, bins.count)
        return bins.points[keep], near, bins.lane[keep]

    @property
    def roads(self) -> tuple[str, ...]:
        """The roads' names, in road-index order."""
        return tuple(self._roads)

    @property
    def tables(self) -> list[np.ndarray | None]:
        """The lookup tables (None: not built yet, :meth:`build_tables`)."""
        return self._tables

    def build_tables(self, tables=None, open_site: bool = False) -> None:
        """Compute the lookup tables *tables* (indices; default all) not built yet: a run builds
        those of the roads its flows use in a thread while SUMO steps, :meth:`add` any other
        it meets. Per table the A-weighted energy factor of every source height (height-major),
        road point and receiver, laid out (height × point, receiver, band) so that a gather
        copies whole rows, zero where a receiver does not hear the point
        (:func:`~hvsumo.road_attenuation.road_attenuation` over the :class:`Site`); with
        *open_site* the tables of the site without its barriers and buildings (the insertion
        loss's, :meth:`factors`). An error met in the thread is raised by the next call."""
        if self._error is not None:
            raise self._error
        spec, site, weighting = self._propagation, self.site, octave_a_weighting()
        store = self._open_tables if open_site else self._tables
        screens = {} if open_site else {"barriers": site.barrier_tops(),
                                        "buildings": site.buildings}
        todo = range(len(store)) if tables is None else tables
        try:
            for k in (int(k) for k in todo if store[int(k)] is None):
                points, heard, runs = self._table_points[k]
                attenuation = road_attenuation(
                    points, self._xyz, self.source_heights_m, self.sites.height_m.to_numpy(),
                    runs=runs, ground=spec.ground, ground_areas=site.ground_areas,
                    terrain=site.terrain, ground_method=site.ground_method,
                    temperature_c=spec.temperature_c, humidity_pct=spec.humidity_pct,
                    **screens)
                energy = to_energy(weighting - attenuation).astype(np.float32)  # (h, rec, pt, k)
                if heard is not None:
                    energy[:, ~heard] = 0.0
                store[k] = np.ascontiguousarray(
                    energy.transpose(0, 2, 1, 3).reshape(-1, len(self._xyz), energy.shape[-1]))
        except Exception as err:  # raised again where the tables are needed
            self._error = err
            raise

    def factors(self, road: np.ndarray, position_m: np.ndarray, lane: np.ndarray | None = None,
                open_site: bool = False) -> np.ndarray:
        """The tables' A-weighted energy factors at road points: (n, heights, receivers, 8)
        for the points on road index *road* at *position_m* [m] (on a network that is not one
        road: on lane *lane* at *position_m* of plan distance along it), 0 where not heard;
        with *open_site* those without the barriers and buildings (:meth:`build_tables`)."""
        rows, position, table_of = self._locate(road, position_m, lane)
        out = np.zeros((len(road), len(self.source_heights_m), len(self._xyz), N_BANDS),
                       np.float32)
        self.build_tables(np.unique(table_of), open_site)
        store = self._open_tables if open_site else self._tables
        for k in np.unique(table_of):
            mine = rows[table_of == k]
            at = position[table_of == k]
            for h in range(len(self.source_heights_m)):
                out[mine, h] = store[k][h * self._stride[k] + at]
        return out

    def _locate(self, road: np.ndarray, position_m: np.ndarray, lane: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The points heard (indices), each one's position in its table and its table index."""
        if self._bins is None:
            rows = np.flatnonzero(np.isfinite(position_m))
            position = np.clip(np.rint(position_m[rows] / TABLE_STEP_M).astype(np.intp),
                               0, len(self.positions) - 1)
            return rows, position, np.asarray(road)[rows].astype(np.intp)
        first, count = self._bins
        rows = np.flatnonzero((lane >= 0) & np.isfinite(position_m))
        rows = rows[first[lane[rows]] >= 0]
        k = lane[rows]
        position = first[k] + np.clip(np.rint(position_m[rows] / TABLE_STEP_M)
                                      .astype(np.int64), 0, count[k] - 1)
        return rows, position.astype(np.intp), np.zeros(len(rows), np.intp)

    def add(self, steps: VehicleSteps) -> dict[str, np.ndarray]:
        """One chunk of whole steps, after the emission stage (its octave powers).

        Parameters
        ----------
        steps : VehicleSteps
            Per row: step time [s], road index and position along it [m] (NaN off the road),
            index of its type in *vehicle_types*, vehicle id, the octave-band sound power of the
            rolling and engine parts [pW], shape (n, 8) (``steps.emission.rolling_w`` and
            ``engine_w``: :func:`~hvsumo.emission.octave_sound_power`) and whether a loud engine
            brake works; and every step time of the chunk (steps without vehicles included).

        Returns
        -------
        dict
            The chunk's step series (:attr:`level_columns`), receiver by receiver.
        """
        rows, position, table_of = self._locate(steps.road, steps.position_m, steps.lane_key)
        self.build_tables(np.unique(table_of))
        step_times, time_s, chainage_m = steps.step_times, steps.time_s, steps.position_m
        road, vehicle_type, vehicle_id = steps.road, steps.type_index, steps.vehicle_id
        rolling_w, engine_w = steps.emission.rolling_w, steps.emission.engine_w
        engine_brake = steps.engine_brake
        self._levels = self._events = None
        steps = np.unique(step_times)
        n_rec, n_steps, n_types = len(self.receivers), len(steps), len(self.types)
        # (row, band, part): the rolling and engine sound power
        parts = (rolling_w, engine_w) if len(rows) == len(chainage_m) else \
            (rolling_w[rows], engine_w[rows])  # (all rows, unless some are off the road)
        power = np.stack(parts, axis=-1, dtype=np.float32)
        received = np.zeros((len(rows), n_rec, 2), np.float32)  # (row, receiver, part)
        kinds = np.asarray(vehicle_type)[rows]
        for k, table in enumerate(self._tables):
            mine = np.flatnonzero(table_of == k)
            for block in range(0, len(mine), _ROW_BLOCK):
                at = mine[block:block + _ROW_BLOCK]
                for part in (0, 1):  # one gather per part: its source height and position
                    row = self._height_index[kinds[at], part] * self._stride[k] + position[at]
                    received[at, :, part] = np.matmul(table[row], power[at, :, part, None])[..., 0]
        total = received[:, :, 0] + received[:, :, 1]
        step = np.searchsorted(steps, time_s[rows])
        # per (step, type) group, in one pass over the rows sorted by it
        key = step * n_types + kinds
        order = np.argsort(key, kind="stable")
        starts = np.flatnonzero(np.r_[True, np.diff(key[order]) != 0]) if len(rows) else \
            np.zeros(0, np.intp)
        by_type = np.zeros((n_steps * n_types, n_rec))
        engine = np.zeros((n_steps, n_rec))
        if len(rows):
            groups = key[order][starts]
            by_type[groups] = np.add.reduceat(total[order], starts, axis=0, dtype=float)
            np.add.at(engine, groups // n_types, np.add.reduceat(
                received[order, :, 1], starts, axis=0, dtype=float))
        by_type = by_type.reshape(n_steps, n_types, n_rec).transpose(2, 0, 1)  # (rec, step, type)
        engine = engine.T
        energy = by_type.sum(axis=2)
        self._times.append(steps)
        self._energy.append(energy)
        hour = np.floor((self.start_clock_s + steps) / HOUR_S).astype(np.int64)
        for h in np.unique(hour):
            in_hour = hour == h
            sums = np.concatenate([by_type[:, in_hour].sum(axis=1),
                                   engine[:, in_hour].sum(axis=1)[:, None]], axis=1)
            self._hours[int(h)] = self._hours.get(int(h), 0.0) + sums
        heavy_rows = np.flatnonzero(self._heavy_type[kinds])
        if len(heavy_rows):
            self._add_events(heavy_rows, time_s[rows], vehicle_id[rows], kinds, road[rows], total,
                             received[:, :, 1], engine_brake[rows])
        series = {"time_s": np.tile(steps, n_rec),
                  "receiver": np.repeat(self.sites.name.to_numpy(object), n_steps),
                  "LAeq_dBA": self._level(energy).ravel(),
                  "heavy_LAeq_dBA": self._level(by_type[:, :, self._heavy_type].sum(2)).ravel(),
                  "engine_LAeq_dBA": self._level(engine).ravel()}
        for k, t in enumerate(self.types):
            series[f"{t}_LAeq_dBA"] = self._level(by_type[:, :, k]).ravel()
        return series

    def _add_events(self, rows, time_s, ids, kinds, road, total, engine, brake) -> None:
        """Fold the heavy rows of a chunk into their vehicles' pass-bys at every receiver
        (*total* and *engine*: energies at the receivers, shape (rows, receivers))."""
        codes, unique = pd.factorize(ids[rows])
        unique = pd.Index(unique)
        new = [v for v in unique if v not in self._ids]
        if new:
            _, first = np.unique(codes, return_index=True)  # each vehicle's first row
            for v in new:
                row = rows[first[unique.get_loc(v)]]
                self._ids[v] = len(self._ids)
                self._event_type.append(int(kinds[row]))
                self._event_road.append(int(road[row]))
            grow = len(self._ids) - len(self._ev["energy"])
            for key, values in self._ev.items():
                self._ev[key] = np.concatenate([values, np.zeros((grow, values.shape[1]),
                                                                 values.dtype)])
        slot = np.array([self._ids[v] for v in unique], np.intp)
        by_code = np.argsort(codes, kind="stable")
        order = rows[by_code]
        sorted_codes = codes[by_code]
        starts = np.flatnonzero(np.r_[True, sorted_codes[1:] != sorted_codes[:-1]])
        e = total[order]
        peak = np.maximum.reduceat(e, starts, axis=0)
        counts = np.diff(np.r_[starts, len(order)])
        hit = e >= np.repeat(peak, counts, axis=0)
        at = np.minimum.reduceat(np.where(hit, np.arange(len(order))[:, None], len(order)),
                                 starts, axis=0)
        ev = self._ev
        ev["energy"][slot] += np.add.reduceat(e, starts, axis=0, dtype=float)
        ev["engine"][slot] += np.add.reduceat(engine[order], starts, axis=0, dtype=float)
        higher = peak > ev["max"][slot]
        ev["max"][slot] = np.where(higher, peak, ev["max"][slot])
        ev["t_max"][slot] = np.where(higher, time_s[order][at], ev["t_max"][slot])
        ev["brake"][slot] = np.where(higher, brake[order][at], ev["brake"][slot])

    def _level(self, energy: np.ndarray) -> np.ndarray:
        """Step levels [dB(A)] of energies (n_rec, …), floored, with the façade correction."""
        facade = self._facade.reshape((-1,) + (1,) * (np.ndim(energy) - 1))
        return np.maximum(to_level(np.maximum(energy, 1e-300)), FLOOR_DBA) + facade

    def _series(self) -> tuple[np.ndarray, np.ndarray]:
        """(step times [s], step levels [dB(A)] per receiver (n_rec, steps))."""
        if not self._times:
            return np.zeros(0), np.zeros((len(self.receivers), 0))
        if self._levels is None:
            self._times = [np.concatenate(self._times)]        # one piece from here on
            self._energy = [np.concatenate(self._energy, axis=1)]
            self._levels = (self._times[0], self._level(self._energy[0]))
        return self._levels

    def hours(self) -> pd.DataFrame:
        """Per receiver and clock hour of the run: LAeq(1h), LA10(1h), LAmax(1h) [dB(A)], the
        heavy vehicles' and the engines' shares of the energy and the heavy pass-bys whose
        maximum falls in the hour. ``hour`` counts from midnight of the first day;
        ``clock`` is its time of day; an hour only partly run gives the part run."""
        times, levels = self._series()
        if not len(times):
            return pd.DataFrame()
        hour = np.floor((self.start_clock_s + times) / HOUR_S).astype(np.int64)
        events = self.events()
        passbys = events.groupby(["receiver", "hour"]).size().to_dict() if len(events) else {}
        rows = []
        for k, name in enumerate(self.sites.name):
            hours, laeq_1h = self._hourly(k)
            for h, level in zip(hours, laeq_1h, strict=True):
                sums = self._hours[h][k]
                energy = sums[:-1].sum()
                step_levels = levels[k, hour == h]
                rows.append({
                    "receiver": name, "hour": int(h), "clock": f"{h % 24:02d}:00",
                    "steps": len(step_levels), "LAeq_1h_dBA": float(level),
                    "LA10_1h_dBA": float(percentile_level(step_levels, 10.0)),
                    "LAmax_1h_dBA": float(step_levels.max()),
                    "heavy_energy_share": float(sums[:-1][self._heavy_type].sum() / energy)
                    if energy > 0 else 0.0,
                    "engine_energy_share": float(sums[-1] / energy) if energy > 0 else 0.0,
                    "heavy_passbys": int(passbys.get((name, h), 0)),
                })
        return pd.DataFrame(rows)

    def events(self) -> pd.DataFrame:
        """The heavy-vehicle pass-bys (:meth:`_pass_bys`), computed once after the last chunk."""
        if self._events is None:
            self._events = self._pass_bys()
        return self._events

    def _pass_bys(self) -> pd.DataFrame:
        """The heavy-vehicle pass-bys at every receiver: one row per heavy vehicle and receiver
        it was heard at, with the time of its maximum [s], its ``LAmax_dBA`` (its own highest
        step level) and ``SEL_dBA`` = 10·lg(Σ 10^(L/10)·Δt / 1 s) [dB(A)], its engines' share
        of that energy, whether a loud engine brake worked at the maximum, the LAeq(1h) of the
        receiver in that clock hour and the NSW maximum-noise screening tests
        (:func:`~hvsumo.metrics.nsw_max_noise_events`: LAmax > 65 dB(A); LAmax − LAeq(1h)
        ≥ 15 dB) and whether the maximum falls in the NSW night (22:00–07:00)."""
        ev = self._ev
        vehicle, receiver = np.nonzero(ev["energy"] > 0)
        if not len(vehicle):
            return pd.DataFrame(columns=[
                "receiver", "vehicle_id", "vehicle_type", "direction", "time_s", "hour",
                "LAmax_dBA", "SEL_dBA", "engine_share", "engine_brake", "LAeq_1h_dBA",
                "over_65_dBA", "over_LAeq_1h_by_15_dB", "night"])
        ids = np.array(list(self._ids), object)
        facade = self._facade[receiver]
        t_max = ev["t_max"][vehicle, receiver]
        lamax = to_level(ev["max"][vehicle, receiver]) + facade
        frame = pd.DataFrame({
            "receiver": self.sites.name.to_numpy(object)[receiver],
            "vehicle_id": ids[vehicle],
            "vehicle_type": np.array(self.types, object)[np.array(self._event_type)[vehicle]],
            "direction": self._roads[np.array(self._event_road, np.intp)[vehicle]],
            "time_s": t_max,
            "hour": np.floor((self.start_clock_s + t_max) / HOUR_S).astype(np.int64),
            "LAmax_dBA": lamax,
            "SEL_dBA": to_level(ev["energy"][vehicle, receiver] * self.step_s) + facade,
            "engine_share": ev["engine"][vehicle, receiver] / ev["energy"][vehicle, receiver],
            "engine_brake": ev["brake"][vehicle, receiver],
        })
        frame["LAeq_1h_dBA"] = np.nan
        for k in range(len(self.receivers)):
            mine = np.flatnonzero(receiver == k)
            hours, laeq_1h = self._hourly(k)
            screened = nsw_max_noise_events(lamax[mine], t_max[mine], hours, laeq_1h,
                                            self.start_clock_s, period=None)
            at = np.searchsorted(hours, frame.hour.to_numpy()[mine])
            frame.loc[mine, "LAeq_1h_dBA"] = laeq_1h[np.minimum(at, len(hours) - 1)]
            frame.loc[mine, "over_65_dBA"] = screened["above_threshold"]
            frame.loc[mine, "over_LAeq_1h_by_15_dB"] = screened["emergent"]
        frame["night"] = period_mask(self.start_clock_s + t_max, *NSW_NIGHT)
        frame = frame.astype({"over_65_dBA": bool, "over_LAeq_1h_by_15_dB": bool})
        return frame.sort_values(["receiver", "time_s"], kind="stable").reset_index(drop=True)

    def _hourly(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(clock hours, LAeq(1h) [dB(A)]) of receiver *k*: the energy mean of its step levels
        in each hour, as the run's LAeq is of all of them."""
        times, levels = self._series()
        return hourly_laeq(times, levels[k], self.start_clock_s)

    def metrics(self) -> pd.DataFrame:
        """Per receiver: position (:func:`place_receivers`), LAeq over the run, LA10, LA90,
        LAmax (time base: the step), LAeq(15h) day 07–22 and LAeq(9h) night 22–07 and
        LA10(18h) 06–24 where the run covers them whole (else NaN), the highest hourly LAeq,
        the heavy vehicles' and the engines' shares of the energy, and the heavy pass-bys:
        their number, those with LAmax > 65 dB(A), with LAmax − LAeq(1h) ≥ 15 dB (also at night
        only), and those whose maximum came with a loud engine brake. The night counts are of
        the pass-bys whose maximum falls in a step the LAeq(9h) is taken over
        (:func:`~hvsumo.metrics.period_steps`: whole nights, else a whole clock day's hours
        22–24 and 00–07), NaN where it is not taken."""
        times, levels = self._series()
        events = self.events()
        night = period_steps(times, self.step_s, NSW_NIGHT, self.start_clock_s,
                             typical_day=True) if len(times) else np.zeros(0, bool)
        night_times, night_covered = times[night], bool(night.any())
        total = sum(self._hours.values()) if self._hours else np.zeros(
            (len(self.receivers), len(self.types) + 1))
        rows = []
        for k, name in enumerate(self.sites.name):
            m = period_metrics(times, levels[k], self.step_s, self.start_clock_s) \
                if len(times) else dict.fromkeys(("LAeq", "LA10", "LA90", "LAmax", "LAeq_day",
                                                  "LAeq_night", "LA10_18h"), np.nan)
            _, hourly = self._hourly(k) if len(times) else (None, np.zeros(0))
            sums = total[k]
            energy = sums[:-1].sum()
            mine = events[events.receiver == name] if len(events) else events
            at_night = np.isin(mine.time_s.to_numpy(float), night_times)
            rows.append({
                "LAeq_dBA": m["LAeq"], "LA10_dBA": m["LA10"], "LA90_dBA": m["LA90"],
                "LAmax_dBA": m["LAmax"], "LAeq_15h_day_dBA": m["LAeq_day"],
                "LAeq_9h_night_dBA": m["LAeq_night"], "LA10_18h_dBA": m["LA10_18h"],
                "max_LAeq_1h_dBA": float(np.max(hourly)) if len(hourly) else np.nan,
                "heavy_energy_share": float(sums[:-1][self._heavy_type].sum() / energy)
                if energy > 0 else 0.0,
                "engine_energy_share": float(sums[-1] / energy) if energy > 0 else 0.0,
                "heavy_passbys": len(mine),
                "passbys_over_65_dBA": int(mine.over_65_dBA.sum()) if len(mine) else 0,
                "passbys_over_LAeq_1h_by_15_dB": int(mine.over_LAeq_1h_by_15_dB.sum())
                if len(mine) else 0,
                "night_passbys_over_65_dBA": int((mine.over_65_dBA & at_night).sum())
                if night_covered else np.nan,
                "night_passbys_over_LAeq_1h_by_15_dB": int(
                    (mine.over_LAeq_1h_by_15_dB & at_night).sum()) if night_covered else np.nan,
                "engine_brake_passbys": int(mine.engine_brake.sum()) if len(mine) else 0,
            })
        return pd.concat([self.sites.reset_index(drop=True), pd.DataFrame(rows)], axis=1)
