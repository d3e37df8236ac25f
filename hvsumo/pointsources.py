"""A vehicle's emission along the road as incoherent point sources, streamed step by step.

As in the paper, the road is represented by point sources every ``spacing_m`` of chainage; source
i sits at ``source_m = (i + 0.5) · spacing_m``, i = 0 … floor(length_m / spacing_m) − 1
(:func:`source_positions`).

* :class:`PointSourceCrossings` turns the per-step vehicle samples into one row per vehicle and
  source it passes, with its values interpolated linearly in chainage at the source;
* :class:`PointSourceMap` accumulates per source and period the energy every vehicle-step
  emits into the source's stretch (the equivalent sound power LWeq, per metre too, and the
  heavy, engine and per-type shares of it) and the statistics of those rows (pass-bys,
  energetic mean and maximum L_WA per pass-by), in arrays of n_periods × n_sources, whatever
  the number of vehicles.

Typical use, one step at a time::

    rows = crossings.update(t, ids, types, chainage, {"speed_kmh": v, ...})
    if rows is not None:
        rows["heavy"] = rows["vehicle_type"].isin(heavy_types)
        source_map.add(rows)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from hvsumo.decibel import to_energy, to_level
from hvsumo.errors import InputError
from hvsumo.grouping import VehicleCodes, period_index, reduce_into

#: Values interpolated at each crossed source by default.
DEFAULT_VALUE_COLUMNS = ("speed_kmh", "grade_pct", "rolling_dBA", "engine_dBA", "total_dBA")

#: Columns :meth:`PointSourceMap.add` needs.
MAP_INPUT_COLUMNS = ("heavy", "time_s", "source_m", "speed_kmh", "rolling_dBA", "engine_dBA",
                     "total_dBA")

#: Relative tolerance on length_m / spacing_m when counting sources [-], so that e.g.
#: 0.3 m / 0.1 m gives 3 sources despite rounding.
_COUNT_TOLERANCE = 1e-9


def source_positions(spacing_m: float, length_m: float) -> np.ndarray:
    """Chainages of the point sources, (i + 0.5) · spacing_m for the whole spacings in length_m.

    Parameters
    ----------
    spacing_m : float
        Distance between point sources [m], > 0.
    length_m : float
        Length of road they cover [m], ≥ spacing_m.

    Returns
    -------
    numpy.ndarray
        Source chainages [m], increasing, shape (floor(length_m / spacing_m),).

    Raises
    ------
    InputError
        If spacing_m is not a positive number or length_m holds no whole spacing.
    """
    spacing, length = float(spacing_m), float(length_m)
    if not np.isfinite(spacing) or spacing <= 0:
        raise InputError(f"point_spacing_m {spacing_m!r}; expected a positive distance [m]")
    if not np.isfinite(length):
        raise InputError(f"road length {length_m!r} m; expected a finite distance [m]")
    n = int(np.floor(length / spacing * (1 + _COUNT_TOLERANCE)))
    if n < 1:
        raise InputError(f"point_spacing_m {spacing:g} m is longer than the road "
                         f"({length:g} m); expected at most the road length")
    return (np.arange(n) + 0.5) * spacing


class PointSourceCrossings:
    """Per vehicle, the values at each point source it passes, from per-step samples.

    Parameters
    ----------
    spacing_m : float
        Distance between point sources [m].
    length_m : float
        Length of road covered by sources [m].
    value_columns : sequence of str
        Per-vehicle values to interpolate at the sources (units as in their names).
    reverse : bool
        The vehicles drive against the chainage (the opposite carriageway): they cross the
        sources in decreasing chainage.

    Notes
    -----
    Between a vehicle's sample at one step (chainage c0, time t0) and its sample at the next
    step (c1, t1), it crosses the sources with c0 < source_m ≤ c1: a sample exactly on a source
    counts for the step that arrives there, so each source is crossed once. Every value and the
    time are linearly interpolated in chainage, w = (source_m − c0) / (c1 − c0). Only forward
    motion crosses.

    :meth:`update` takes one step or a chunk of whole steps (the rows of several times, in any
    order). A vehicle that is absent from a step has left: if its id comes back its first sample
    starts afresh. Sources before a vehicle's first sample (it departs at chainage = its length,
    or enters mid-way) get no row from it; nothing is extrapolated. State between calls is the
    last step's sample of each vehicle present in it. :meth:`cross` is the same with vehicles
    given as integer codes, and the crossings as arrays that point at the rows given (what
    :class:`~hvsumo.run.passes.RunPasses` uses: no per-row strings).
    """

    def __init__(self, spacing_m: float, length_m: float,
                 value_columns: Sequence[str] = DEFAULT_VALUE_COLUMNS, reverse: bool = False):
        self.source_m = source_positions(spacing_m, length_m)
        # the opposite carriageway drives against the chainage: cross in −chainage
        self._sign = -1.0 if reverse else 1.0
        self._along = np.sort(self._sign * self.source_m)
        self.value_columns = tuple(value_columns)
        self._dominant = {"engine_dBA", "rolling_dBA"} <= set(self.value_columns)
        self._codes = VehicleCodes()             # vehicle id → code, for update()
        self._vehicle = np.empty(0, dtype=np.int64)
        self._chainage = np.empty(0)
        self._values = np.empty((0, len(self.value_columns)))
        self._time_s: float | None = None

    @property
    def n_active(self) -> int:
        """Vehicles whose last sample is held [-]."""
        return len(self._vehicle)

    def update(self, time_s: ArrayLike, vehicle_id: ArrayLike, vehicle_type: ArrayLike,
               chainage_m: ArrayLike, values: Mapping[str, ArrayLike],
               step_times: ArrayLike | None = None) -> pd.DataFrame | None:
        """Take the samples of one or more whole steps; return the sources crossed since.

        Parameters
        ----------
        time_s : float or array_like, shape (n,)
            Simulation time of the samples [s]: one step's time, or one per row. Every time is
            after the previous call's last step.
        vehicle_id, vehicle_type : array_like of str, shape (n,)
            The vehicles in the network, unique within a step.
        chainage_m : array_like, shape (n,)
            Their chainage along the route [m], finite.
        values : dict of str to array_like
            At least :attr:`value_columns`, each of shape (n,); other keys are ignored.
        step_times : array_like, optional
            Every step time the rows cover, including steps without vehicles (default: the
            scalar *time_s*, or the distinct row times).

        Returns
        -------
        pandas.DataFrame or None
            One row per (vehicle, crossed source): ``time_s`` [s] (interpolated), ``vehicle_id``,
            ``vehicle_type``, ``source_m`` [m], every value column (interpolated), and
            ``dominant`` (``"engine"`` where engine_dBA > rolling_dBA, else ``"rolling"``; only
            when both are value columns). Rows are by vehicle, then increasing source_m.
            None when no source was crossed.

        Raises
        ------
        ValueError
            For a time not after the previous call's, duplicate ids in a step, mismatched
            lengths, missing value columns or a non-finite chainage.
        """
        ids = np.asarray(vehicle_id, dtype=object)
        types = np.asarray(vehicle_type, dtype=object)
        if types.shape != ids.shape:
            raise ValueError(f"vehicle_type shape {types.shape}; expected {ids.shape} like "
                             "vehicle_id")
        vehicle = self._codes.codes(ids)
        crossed = self.cross(time_s, vehicle, chainage_m, values, step_times,
                             names=ids)
        if crossed is None:
            return None
        row = crossed.pop("row")
        out = {"time_s": crossed.pop("time_s"),
               "vehicle_id": pd.Series(ids[row], dtype=object, copy=False),
               "vehicle_type": pd.Series(types[row], dtype=object, copy=False),
               "source_m": crossed.pop("source_m"), **crossed}
        if self._dominant:
            out["dominant"] = np.where(engine_dominated(out["engine_dBA"], out["rolling_dBA"]),
                                       "engine", "rolling")
        return pd.DataFrame(out)

    def cross(self, time_s: ArrayLike, vehicle: ArrayLike, chainage_m: ArrayLike,
              values: Mapping[str, ArrayLike], step_times: ArrayLike | None = None,
              names: ArrayLike | None = None) -> dict[str, np.ndarray] | None:
        """:meth:`update` with each vehicle as an integer code (the same vehicle, the same code
        in every call), returning the crossings as arrays.

        Parameters
        ----------
        time_s, chainage_m, values, step_times
            As for :meth:`update`.
        vehicle : array_like of int, shape (n,)
            The vehicles' codes, unique within a step.
        names : array_like, optional
            The vehicles' ids, only to name a duplicate in the error.

        Returns
        -------
        dict of str to numpy.ndarray, or None
            Per crossing, ``row`` (the row of this call's sample that reached the source: its
            vehicle, type … are the caller's), ``time_s`` [s], ``source_m`` [m] and every value
            column, interpolated; by vehicle code, then increasing source_m. None when no
            source was crossed.
        """
        vehicle = np.asarray(vehicle, dtype=np.int64)
        n = len(vehicle)
        t = np.broadcast_to(np.asarray(time_s, dtype=float), (n,))
        if step_times is None:
            step_times = [float(time_s)] if np.ndim(time_s) == 0 else t
        steps = np.unique(np.asarray(step_times, dtype=float))
        if not len(steps):
            return None
        if self._time_s is not None and not steps[0] > self._time_s:
            raise ValueError(f"time_s {steps[0]:g} s does not follow the previous step's "
                             f"{self._time_s:g} s")
        chainage = np.array(chainage_m, dtype=float)
        missing = [c for c in self.value_columns if c not in values]
        if missing:
            raise ValueError(f"values missing: {', '.join(missing)}")
        vals = np.empty((n, len(self.value_columns)))
        for j, c in enumerate(self.value_columns):
            vals[:, j] = np.asarray(values[c], dtype=float)
        if vehicle.shape != (n,) or chainage.shape != (n,):
            raise ValueError(f"vehicle shape {vehicle.shape}, chainage_m shape "
                             f"{chainage.shape}; expected ({n},) like the vehicles")
        if not np.isfinite(chainage).all():
            raise ValueError("non-finite chainage_m")

        # the held samples are step −1 (row −1), this call's steps 0, 1, … (rows 0 … n − 1)
        held = len(self._vehicle)
        step = np.concatenate([np.full(held, -1), np.searchsorted(steps, t)])
        all_code = np.concatenate([self._vehicle, vehicle])
        all_t = np.concatenate([np.full(held, self._time_s or 0.0), t])
        all_c = np.concatenate([self._chainage, self._sign * chainage])
        all_v = np.concatenate([self._values, vals])
        order = np.lexsort((step, all_code))
        code, step = all_code[order], step[order]
        same = code[1:] == code[:-1]
        if (same & (step[1:] == step[:-1])).any():
            k = order[1:][same & (step[1:] == step[:-1])][0]
            name = code[1:][same & (step[1:] == step[:-1])][0] if names is None else \
                np.asarray(names, dtype=object)[k - held]
            raise ValueError(f"duplicate vehicle id {name!r} at time_s {all_t[k]:g} s")
        pair = np.flatnonzero(same & (step[1:] == step[:-1] + 1))
        crossed = self._crossings(all_t[order], order - held, all_c[order], all_v[order], pair)
        last = order[step == len(steps) - 1]
        self._vehicle, self._chainage, self._values = all_code[last], all_c[last], all_v[last]
        self._time_s = float(steps[-1])
        return crossed

    def _crossings(self, t: np.ndarray, row: np.ndarray, chainage: np.ndarray,
                   vals: np.ndarray, pair: np.ndarray) -> dict[str, np.ndarray] | None:
        """Sources crossed between samples pair and pair + 1 (the same vehicle, next step)."""
        c0, c1 = chainage[pair], chainage[pair + 1]               # along the direction
        crossed = sources_between(self._along, c0, c1)
        if crossed is None:
            return None
        owner, along = crossed
        w = (along - c0[owner]) / (c1[owner] - c0[owner])
        return self._interpolated(t, row, vals, pair[owner], w, self._sign * along)

    def _interpolated(self, t: np.ndarray, row: np.ndarray, vals: np.ndarray, at: np.ndarray,
                      w: np.ndarray, source_m: np.ndarray) -> dict[str, np.ndarray]:
        """The crossing rows: time and values interpolated at fraction *w* between samples
        *at* and *at* + 1, the row of the later sample, the source's position *source_m*."""
        v = vals[at] + w[:, None] * (vals[at + 1] - vals[at])
        out = {"row": row[at + 1], "time_s": t[at] + w * (t[at + 1] - t[at]),
               "source_m": source_m}
        out.update({c: v[:, j] for j, c in enumerate(self.value_columns)})
        return out


def sources_between(along: np.ndarray, s0: np.ndarray, s1: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray] | None:
    """The sources at positions *along* (sorted) [m] that each interval (s0, s1] holds.

    Returns (the interval each crossing belongs to, the source's position [m]), one entry per
    source crossed, in interval order; None if no interval holds a source.
    """
    first = np.searchsorted(along, s0, side="right")    # first source > s0
    stop = np.searchsorted(along, s1, side="right")     # first source > s1
    counts = np.maximum(stop - first, 0)
    total = int(counts.sum())
    if total == 0:
        return None
    # expand each interval to its sources: k = first, first + 1, …, stop − 1
    owner = np.repeat(np.arange(len(s0)), counts)
    offset = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    return owner, along[first[owner] + offset]


def engine_dominated(engine_dBA: ArrayLike, rolling_dBA: ArrayLike) -> np.ndarray:
    """Whether the engine part dominates: engine_dBA > rolling_dBA (the paper's question)."""
    return np.asarray(engine_dBA) > np.asarray(rolling_dBA)


class PointSourceMap:
    """Per point source and period: the energy emitted into its stretch, and its pass-bys.

    Two views of the same traffic, for every source i (at (i + 0.5)·Δx, its stretch the road
    [i·Δx, (i + 1)·Δx)) and period p (covering [p·T, (p + 1)·T)):

    * **emitted energy** (:meth:`add_dwell`, from every vehicle-step): a vehicle whose front is
      in the stretch during a step of Δt radiates 10^(L_WA/10)·Δt there, so a truck crawling
      past at 20 km/h counts five times as much as the same sound power at 100 km/h. Over the
      period, the equivalent sound power of the stretch is
      ``LWeq = 10·lg(Σ 10^(L_WA/10)·Δt / T_p)`` [dB(A)] with T_p the simulated time of the
      period, and per metre of road ``LWeq_per_m = LWeq − 10·lg(Δx / 1 m)`` (the source
      strength CNOSSOS-EU and NoiseModelling use for a road). For a flow Q [veh/h] of identical
      vehicles at speed v: LWeq_per_m = L_W + 10·lg(Q / (1000·v_kmh)).
    * **pass-bys** (:meth:`add`, from the crossing rows): per vehicle that passed the source,
      its L_WA there, each counted once whatever its speed (the view of the paper's Figure 3).

    Parameters
    ----------
    spacing_m : float
        Distance between point sources Δx [m] (as for :class:`PointSourceCrossings`).
    length_m : float
        Length of road covered by sources [m].
    period_s : float
        Length of the aggregation periods T [s].
    vehicle_types : sequence of str, optional
        Types whose share of the emitted energy is reported (``energy_share_<type>``).

    Notes
    -----
    Sums are accumulated in arrays of n_periods × n_sources (× types), grown as later periods
    appear; memory does not depend on the number of vehicles or steps.
    """

    _PASSBY = ("passbys", "e_total", "heavy_passbys", "heavy_speed", "e_heavy_rolling",
               "e_heavy_engine")
    _DWELL = ("dwell_total", "dwell_heavy", "dwell_engine", "dwell_rolling",
              "dwell_engine_brake")

    def __init__(self, spacing_m: float, length_m: float, period_s: float,
                 vehicle_types: Sequence[str] = ()):
        self.spacing_m = float(spacing_m)
        self.source_m = source_positions(spacing_m, length_m)
        period = float(period_s)
        if not np.isfinite(period) or period <= 0:
            raise InputError(f"period_s {period_s!r}; expected a positive duration [s]")
        self.period_s = period
        self.vehicle_types = tuple(vehicle_types)
        self._types = pd.Index(self.vehicle_types, dtype=object)
        self._n_periods = 0
        n = len(self.source_m)
        self._sums = {name: np.zeros((0, n)) for name in (*self._PASSBY, *self._DWELL)}
        self._by_type = np.zeros((0, len(self.vehicle_types), n))
        self._max = np.full((0, n), -np.inf)
        self._covered_s = np.zeros(0)              # simulated time of each period [s]

    @property
    def n_periods(self) -> int:
        """Periods up to the latest sample [-]."""
        return self._n_periods

    def _grow(self, n_periods: int) -> None:
        have = len(self._covered_s)
        self._n_periods = max(self._n_periods, n_periods)
        if n_periods <= have:
            return
        rows = max(n_periods, 2 * have)
        pad = ((0, rows - have), (0, 0))
        self._sums = {k: np.pad(a, pad) for k, a in self._sums.items()}
        self._by_type = np.pad(self._by_type, ((0, rows - have), (0, 0), (0, 0)))
        self._max = np.pad(self._max, pad, constant_values=-np.inf)
        self._covered_s = np.pad(self._covered_s, (0, rows - have))

    def _periods(self, time_s: np.ndarray) -> np.ndarray:
        return period_index(time_s, self.period_s)

    def add_dwell(self, step_times: ArrayLike, step_s: float, time_s: ArrayLike,
                  chainage_m: ArrayLike, vehicle_type: ArrayLike, heavy: ArrayLike,
                  rolling_dBA: ArrayLike, engine_dBA: ArrayLike, total_dBA: ArrayLike,
                  engine_brake: ArrayLike | None = None) -> None:
        """Accumulate the energy every vehicle-step emits into the stretch under its front.

        Parameters
        ----------
        step_times : array_like
            Every step time these rows cover [s], steps without vehicles included (each adds
            *step_s* to its period's simulated time T_p); give each step once over all calls.
        step_s : float
            Step length Δt [s].
        time_s, chainage_m : array_like, shape (n,)
            Time [s] and front chainage [m] of each vehicle-step; rows off the sources' road
            are left out.
        vehicle_type : array_like of str or int, shape (n,)
            Each row's type, by name or by its index in *vehicle_types*.
        heavy : array_like of bool, shape (n,)
        rolling_dBA, engine_dBA, total_dBA : array_like, shape (n,)
            L_WA of each part and in total [dB(A)].
        engine_brake : array_like of bool, shape (n,), optional
            Rows whose engine level is a loud engine brake's.
        """
        steps = np.unique(np.asarray(step_times, float))
        if len(steps):
            step_periods = self._periods(steps)
            self._grow(int(step_periods.max()) + 1)
            reduce_into(self._covered_s, step_periods, float(step_s))
        x = np.asarray(chainage_m, float)
        stretch = np.floor(x / self.spacing_m).astype(np.int64)
        on = np.isfinite(x) & (x >= 0) & (stretch < len(self.source_m))
        if not on.any():
            return
        period = self._periods(np.asarray(time_s, float)[on])
        self._grow(int(period.max()) + 1)
        at = period * len(self.source_m) + stretch[on]
        dt = float(step_s)
        total = to_energy(np.asarray(total_dBA, float)[on]) * dt
        engine = to_energy(np.asarray(engine_dBA, float)[on]) * dt
        rolling = to_energy(np.asarray(rolling_dBA, float)[on]) * dt
        heavy = np.asarray(heavy, bool)[on]
        sums = self._sums
        reduce_into(sums["dwell_total"], at, total)
        reduce_into(sums["dwell_heavy"], at, np.where(heavy, total, 0.0))
        reduce_into(sums["dwell_engine"], at, engine)
        reduce_into(sums["dwell_rolling"], at, rolling)
        if engine_brake is not None:
            reduce_into(sums["dwell_engine_brake"], at,
                        np.where(np.asarray(engine_brake, bool)[on], total, 0.0))
        if self.vehicle_types:
            kind = np.asarray(vehicle_type)[on]
            if kind.dtype.kind not in "iu":  # names: their index in vehicle_types
                kind = self._types.get_indexer(kind.astype(object))
            known = kind >= 0
            n_types, n = len(self.vehicle_types), len(self.source_m)
            cell = (period * n_types + kind) * n + stretch[on]
            reduce_into(self._by_type, cell[known], total[known])

    def add(self, rows: Mapping[str, ArrayLike] | None) -> None:
        """Accumulate crossing rows (``None`` or empty: nothing to add).

        Parameters
        ----------
        rows : pandas.DataFrame or dict of str to array_like, or None
            Columns :data:`MAP_INPUT_COLUMNS`: ``heavy`` (bool, given by the caller),
            ``time_s`` [s] ≥ 0, ``source_m`` [m] on the source grid, ``speed_kmh`` [km/h],
            ``rolling_dBA``, ``engine_dBA``, ``total_dBA`` [dB(A)].

        Raises
        ------
        ValueError
            For missing columns, a non-bool ``heavy``, a negative or non-finite time, or a
            source_m that is not one of :attr:`source_m`.
        """
        if rows is None:
            return
        missing = [c for c in MAP_INPUT_COLUMNS if c not in rows]
        if missing:
            raise ValueError(f"point-source rows miss columns: {', '.join(missing)}")
        heavy = np.asarray(rows["heavy"])
        if not len(heavy):
            return
        if heavy.dtype != np.bool_:
            raise ValueError(f"column 'heavy' has dtype {heavy.dtype}; expected bool")
        period = self._periods(np.asarray(rows["time_s"], float))
        s = np.asarray(rows["source_m"], float)
        source = np.rint(s / self.spacing_m - 0.5).astype(np.int64)
        ok = (source >= 0) & (source < len(self.source_m))
        ok[ok] = np.abs(self.source_m[source[ok]] - s[ok]) <= 1e-6 * self.spacing_m
        if not ok.all():
            raise ValueError(f"source_m {s[~ok][0]:g} m is not a point source "
                             f"((i + 0.5) · {self.spacing_m:g} m within the road)")
        self._grow(int(period.max()) + 1)
        at = period * len(self.source_m) + source       # flat (period, source) cell
        sums = self._sums
        total = np.asarray(rows["total_dBA"], float)
        reduce_into(sums["passbys"], at, 1.0)
        reduce_into(sums["e_total"], at, to_energy(total))
        reduce_into(sums["e_heavy_engine"], at,
                    np.where(heavy, to_energy(np.asarray(rows["engine_dBA"], float)), 0.0))
        reduce_into(sums["e_heavy_rolling"], at,
                    np.where(heavy, to_energy(np.asarray(rows["rolling_dBA"], float)), 0.0))
        reduce_into(sums["heavy_passbys"], at, heavy.astype(float))
        reduce_into(sums["heavy_speed"], at, np.where(heavy, np.asarray(rows["speed_kmh"], float),
                                                      0.0))
        reduce_into(self._max, at, total, np.maximum)

    def to_frame(self) -> pd.DataFrame:
        """The statistics, one row per (period, source) that any vehicle reached.

        Returns
        -------
        pandas.DataFrame
            Sorted by period then source_m, columns:

            - ``period`` (index p), ``period_start_s`` [s], ``period_covered_s`` (T_p, the
              simulated time of the period) [s], ``source_m`` [m];
            - emitted energy (every vehicle-step in the stretch): ``LWeq_dBA`` and
              ``LWeq_per_m_dBA`` [dB(A)] (see the class notes; 0 where no energy was added),
              ``heavy_energy_share`` (heavy vehicles'), ``engine_energy_share`` (engines': their
              energy over that of engines and tyres), ``engine_brake_energy_share`` (of the
              vehicle-steps with a loud engine brake) and ``energy_share_<type>`` per vehicle
              type [0..1];
            - pass-bys: ``passbys`` [-], ``mean_passby_LWA_dBA`` (energetic mean over the
              pass-bys of their L_WA) and ``max_passby_LWA_dBA`` [dB(A)], ``heavy_passbys`` [-],
              ``heavy_mean_speed_kmh`` (arithmetic mean over heavy pass-bys) [km/h],
              ``heavy_passby_rolling_dBA`` and ``heavy_passby_engine_dBA`` (energetic means of
              the heavy vehicles' rolling and engine L_WA) [dB(A)]; each 0 where there is no
              such pass-by (the first stretches, which departing vehicles' fronts start past).

            No value is NaN.
        """
        n_p = self._n_periods
        sums = {k: a[:n_p] for k, a in self._sums.items()}
        period, source = np.nonzero((sums["passbys"] > 0) | (sums["dwell_total"] > 0))
        at = (period, source)
        n = sums["passbys"][at]
        n_heavy = sums["heavy_passbys"][at]
        covered = self._covered_s[:n_p][period]
        dwell = sums["dwell_total"][at]
        lweq = np.where(dwell > 0, to_level(np.maximum(dwell, 1e-300)
                                            / np.where(covered > 0, covered, 1.0)), 0.0)

        def mean_level(energy, count):
            return np.where(count > 0, to_level(np.maximum(energy, 1e-300)
                                                / np.maximum(count, 1)), 0.0)

        frame = {
            "period": period,
            "period_start_s": period * self.period_s,
            "period_covered_s": covered,
            "source_m": self.source_m[source],
            "LWeq_dBA": lweq,
            "LWeq_per_m_dBA": np.where(dwell > 0, lweq - 10.0 * np.log10(self.spacing_m), 0.0),
            "heavy_energy_share": _share(sums["dwell_heavy"][at], dwell),
            "engine_energy_share": _share(sums["dwell_engine"][at],
                                          sums["dwell_engine"][at] + sums["dwell_rolling"][at]),
            "engine_brake_energy_share": _share(sums["dwell_engine_brake"][at], dwell),
        }
        for k, type_id in enumerate(self.vehicle_types):
            frame[f"energy_share_{type_id}"] = _share(self._by_type[:n_p, k][at], dwell)
        frame.update({
            "passbys": n.astype(np.int64),
            "mean_passby_LWA_dBA": mean_level(sums["e_total"][at], n),
            "max_passby_LWA_dBA": np.where(n > 0, self._max[:n_p][at], 0.0),
            "heavy_passbys": n_heavy.astype(np.int64),
            "heavy_mean_speed_kmh": sums["heavy_speed"][at] / np.maximum(n_heavy, 1),
            "heavy_passby_rolling_dBA": mean_level(sums["e_heavy_rolling"][at], n_heavy),
            "heavy_passby_engine_dBA": mean_level(sums["e_heavy_engine"][at], n_heavy),
        })
        return pd.DataFrame(frame)


def _share(part: np.ndarray, whole: np.ndarray) -> np.ndarray:
    """part / whole, 0 where whole is 0 (all levels −∞)."""
    return np.divide(part, whole, out=np.zeros_like(part), where=whole > 0)


#: The value column that carries each sample's lane through :class:`LaneCrossings`.
LANE_VALUE = "_lane"


class LaneElements:
    """Point-source elements along every lane of a network that is not one road.

    Each lane of plan length L is cut into n = max(1, ⌈L / spacing_m⌉) elements of equal plan
    length L / n (≤ spacing_m, so a short lane or a junction's internal lane has one element
    and no vehicle on it is left out); the point source of an element is at its middle. The
    elements of all lanes are numbered one after the other (lane 0's first), and a *virtual
    position* v = spacing_m · (first element of the lane + n · position / L) [m] lays them on
    one line of sources every spacing_m, so :class:`PointSourceMap` and
    :class:`LaneCrossings` work on the whole network as on one road (source i at
    (i + 0.5) · spacing_m of v).

    Parameters
    ----------
    spacing_m : float
        The largest element length [m], > 0.
    plan_m : array_like
        Plan length of each lane [m], ≥ 0.

    Attributes
    ----------
    count, first : numpy.ndarray
        Per lane: its number of elements, and the index of its first element (int64).
    lane : numpy.ndarray
        Per element: its lane (int64).
    start_m, element_m : numpy.ndarray
        Per element: plan distance of its start from its lane's start, and its plan length [m].
    """

    def __init__(self, spacing_m: float, plan_m: ArrayLike):
        source_positions(spacing_m, spacing_m)  # checks the spacing
        self.spacing_m = float(spacing_m)
        self.plan_m = np.maximum(np.asarray(plan_m, float).reshape(-1), 0.0)
        self.count = np.maximum(1, np.ceil(self.plan_m / self.spacing_m - 1e-9)).astype(np.int64)
        self.first = np.concatenate([[0], np.cumsum(self.count)[:-1]]).astype(np.int64)
        self.lane = np.repeat(np.arange(len(self.plan_m)), self.count)
        self.element_m = self.plan_m[self.lane] / self.count[self.lane]
        self.start_m = (np.arange(len(self.lane)) - self.first[self.lane]) * self.element_m

    def __len__(self) -> int:
        return len(self.lane)

    @property
    def length_m(self) -> float:
        """Length of the virtual line of sources [m]: spacing_m · number of elements."""
        return self.spacing_m * len(self.lane)

    def virtual(self, lane: ArrayLike, position_m: ArrayLike) -> np.ndarray:
        """Virtual position [m] of samples on *lane* (indices; −1: off the network, NaN) at plan
        distance *position_m* from the lane's start [m] (clipped to the lane)."""
        lane = np.asarray(lane, np.int64)
        v = np.full(lane.shape, np.nan)
        ok = lane >= 0
        k = lane[ok]
        plan = self.plan_m[k]
        frac = np.divide(np.asarray(position_m, float)[ok], plan, out=np.zeros(len(k)),
                         where=plan > 0)
        frac = np.clip(np.nan_to_num(frac), 0.0, 1.0 - 1e-12)
        v[ok] = self.spacing_m * (self.first[k] + frac * self.count[k])
        return v

    def element_of(self, source_m: ArrayLike) -> np.ndarray:
        """The element index of virtual source positions *source_m* [m] (int64)."""
        return np.rint(np.asarray(source_m, float) / self.spacing_m - 0.5).astype(np.int64)


class LaneCrossings(PointSourceCrossings):
    """:class:`PointSourceCrossings` on the elements of every lane (:class:`LaneElements`), in
    virtual positions, for vehicles that change lanes and move from lane to lane.

    Between two samples of a vehicle on the same lane, the sources between its two positions are
    crossed. After a lane change on the same edge the first position is taken across to the new
    lane. After a move to another lane (the next edge, a junction's internal lane), the sources
    from the first position to the end of the old lane and from the start of the new lane to the
    second position are crossed, the values interpolated over the plan distance of both parts.
    Sources of a lane the vehicle passed entirely between two samples (a short internal lane at
    speed) get no crossing (their emitted energy is still counted by :class:`PointSourceMap`
    when a sample falls on them).

    Parameters
    ----------
    elements : LaneElements
    edge : array_like of int
        Per lane, a code of its edge (lanes of one edge, one code).
    value_columns : sequence of str
        As for :class:`PointSourceCrossings`; the caller also gives :data:`LANE_VALUE` (each
        sample's lane index) in the values, and each crossing's ``_lane`` is its source's lane.
    """

    def __init__(self, elements: LaneElements, edge: ArrayLike,
                 value_columns: Sequence[str] = DEFAULT_VALUE_COLUMNS):
        super().__init__(elements.spacing_m, elements.length_m, (*value_columns, LANE_VALUE))
        self.elements, self.spacing_m = elements, elements.spacing_m
        self._edge = np.asarray(edge, np.int64)

    def _crossings(self, t: np.ndarray, row: np.ndarray, chainage: np.ndarray,
                   vals: np.ndarray, pair: np.ndarray) -> dict[str, np.ndarray] | None:
        el, sp = self.elements, self.spacing_m
        j = len(self.value_columns) - 1
        la = vals[pair, j].astype(np.int64)
        lb = vals[pair + 1, j].astype(np.int64)
        ok = (la >= 0) & (lb >= 0) & np.isfinite(chainage[pair]) & np.isfinite(chainage[pair + 1])
        pair, la, lb = pair[ok], la[ok], lb[ok]
        c0, c1 = chainage[pair], chainage[pair + 1]
        same = la == lb
        lateral = ~same & (self._edge[la] == self._edge[lb])
        jump = ~same & ~lateral
        # a lane change on the same edge: the first position on the new lane
        c0 = np.where(lateral, sp * (el.first[lb] + (c0 / sp - el.first[la])
                                     * el.count[lb] / el.count[la]), c0)
        end_a = sp * (el.first[la] + el.count[la])
        start_b = sp * el.first[lb].astype(float)
        d_a = (end_a - c0) * el.plan_m[la] / (el.count[la] * sp)
        d_b = (c1 - start_b) * el.plan_m[lb] / (el.count[lb] * sp)
        total = d_a + d_b
        split = np.divide(d_a, total, out=np.full(len(total), 0.5), where=total > 0)
        keep = ~jump
        seg_pair = np.concatenate([pair[keep], pair[jump], pair[jump]])
        s0 = np.concatenate([c0[keep], c0[jump], start_b[jump]])
        s1 = np.concatenate([c1[keep], end_a[jump], c1[jump]])
        w0 = np.concatenate([np.zeros(keep.sum()), np.zeros(jump.sum()), split[jump]])
        w1 = np.concatenate([np.ones(keep.sum()), split[jump], np.ones(jump.sum())])
        crossed = sources_between(self._along, s0, s1)
        if crossed is None:
            return None
        owner, along = crossed
        w = w0[owner] + (along - s0[owner]) / (s1[owner] - s0[owner]) * (w1 - w0)[owner]
        out = self._interpolated(t, row, vals, seg_pair[owner], w, along)
        element = el.element_of(along)
        out[LANE_VALUE] = el.lane[element]
        out["length_m"] = el.element_m[element]  # the road each crossing stands for
        return out
