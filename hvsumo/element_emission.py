"""The sound energy each road element emits, per source, octave band and time slice.

The road elements are the point-source map's (:class:`~hvsumo.pointsources.PointSourceMap`:
on a corridor the stretches [i·Δx, (i + 1)·Δx) of each road's chainage, on any other network
the lane elements of :class:`~hvsumo.pointsources.LaneElements`), and a vehicle-step's energy
goes to the element under its front, as the map's emitted energy does. Each vehicle-step of
Δt radiates, per octave band k and part (rolling, engine), the energy W_k·Δt [pW·s] with its
unweighted octave-band sound power W_k (:attr:`hvsumo.emission.VehicleEmission.rolling_w`,
``engine_w``). Per element e, *source* s (a part at a height above the road: what propagation
tells apart) and time slice p (covering [p·T, (p + 1)·T) of simulation time)::

    E[p, e, s, k] = Σ_{vehicle-steps in e during p, of source s} W_k · Δt     [pW·s]

and the slice's equivalent octave-band sound power of the element's source is
``L_W,k = 10·lg(E[p, e, s, k] / T_p)`` [dB re 1 pW] with T_p the simulated time of slice p
(what the map's ``LWeq_dBA`` is averaged over).

Since propagation is linear, the LAeq at any point over any union P of slices is
``10·lg(Σ_{p∈P} Σ_{e,s,k} E[p,e,s,k]·10^((A_f,k − A_k(e, s, point))/10) / Σ_{p∈P} T_p)``
(:func:`hvsumo.noise_map.slice_energy_at`): the attenuation-matrix method of NoiseModelling,
exact up to the element size (a vehicle anywhere in the element radiates from its middle).

Memory: arrays of n_slices × n_elements × n_sources × 8 float64, grown as later slices appear
(one day of hourly slices on 1000 elements, two sources: 3 MB), whatever the number of vehicles.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.decibel import to_level
from hvsumo.errors import InputError
from hvsumo.grouping import period_index
from hvsumo.octaves import N_BANDS

#: The parts of a vehicle's emission, in the order of the sources' ``part`` codes.
PARTS = ("rolling", "engine")


class ElementEmission:
    """Per time slice, road element and source, the energy emitted per octave band (module
    notes).

    Parameters
    ----------
    n_elements : int
        Number of road elements [-].
    n_sources : int
        Number of sources per element [-] (a part at one height: see
        :class:`~hvsumo.run.sinks.ElementEmissionSink`).
    period_s : float
        Length of the time slices T [s], > 0.
    """

    def __init__(self, n_elements: int, n_sources: int, period_s: float):
        period = float(period_s)
        if not np.isfinite(period) or period <= 0:
            raise InputError(f"period_s {period_s!r}; expected a positive duration [s]")
        self.period_s = period
        self.n_elements, self.n_sources = int(n_elements), int(n_sources)
        self._n_slices = 0
        self._energy = np.zeros((0, self.n_elements, self.n_sources, N_BANDS))
        self._covered_s = np.zeros(0)

    @property
    def n_slices(self) -> int:
        """Slices up to the latest step [-]."""
        return self._n_slices

    @property
    def covered_s(self) -> np.ndarray:
        """Simulated time T_p of each slice [s], shape (n_slices,)."""
        return self._covered_s[:self._n_slices]

    @property
    def energy(self) -> np.ndarray:
        """E [pW·s], shape (n_slices, n_elements, n_sources, 8) (a view: do not modify)."""
        return self._energy[:self._n_slices]

    def _grow(self, n_slices: int) -> None:
        have = len(self._covered_s)
        self._n_slices = max(self._n_slices, n_slices)
        if n_slices <= have:
            return
        rows = max(n_slices, 2 * have)
        self._energy = np.pad(self._energy, ((0, rows - have), (0, 0), (0, 0), (0, 0)))
        self._covered_s = np.pad(self._covered_s, (0, rows - have))

    def _slices(self, time_s: np.ndarray) -> np.ndarray:
        return period_index(time_s, self.period_s)

    def add(self, step_times: ArrayLike, step_s: float, time_s: ArrayLike, element: ArrayLike,
            source: ArrayLike, power_w: ArrayLike) -> None:
        """Accumulate the energy of vehicle-step sources.

        Parameters
        ----------
        step_times : array_like
            Every step time these rows cover [s], steps without vehicles included (each adds
            *step_s* to its slice's T_p); give each step once over all calls.
        step_s : float
            Step length Δt [s].
        time_s : array_like, shape (n,)
            Time of each row [s] (a row: one source of one vehicle-step).
        element : array_like of int, shape (n,)
            Its element, −1 (or any value outside 0 … n_elements − 1) off the elements.
        source : array_like of int, shape (n,)
            Its source index, 0 … n_sources − 1.
        power_w : array_like, shape (n, 8)
            Its octave-band sound power W_k [pW].
        """
        steps = np.unique(np.asarray(step_times, float))
        if len(steps):
            slices = self._slices(steps)
            self._grow(int(slices.max()) + 1)
            np.add.at(self._covered_s, slices, float(step_s))
        element = np.asarray(element, np.int64)
        on = np.flatnonzero((element >= 0) & (element < self.n_elements))
        if not len(on):
            return
        p = self._slices(np.asarray(time_s, float)[on])
        self._grow(int(p.max()) + 1)
        key = (p * self.n_elements + element[on]) * self.n_sources \
            + np.asarray(source, np.int64)[on]
        # per band one bincount over the key range the rows span (a chunk's slices: small)
        low = int(key.min())
        key -= low
        size = int(key.max()) + 1
        power = np.asarray(power_w, float)
        flat = self._energy.reshape(-1, N_BANDS)[low:low + size]
        dt = float(step_s)
        for k in range(N_BANDS):
            flat[:, k] += np.bincount(key, weights=power[on, k], minlength=size) * dt

    def levels(self) -> tuple[np.ndarray, np.ndarray]:
        """The cells that received energy and their octave-band sound powers.

        Returns
        -------
        cells : numpy.ndarray
            (m, 3) int64: slice, element and source of each cell with energy, sorted.
        level_db : numpy.ndarray
            (m, 8): L_W,k = 10·lg(E / T_p) [dB re 1 pW], −inf in a band without energy.
        """
        energy = self.energy
        cells = np.argwhere(energy.sum(axis=-1) > 0)
        e = energy[cells[:, 0], cells[:, 1], cells[:, 2]]
        covered = self.covered_s[cells[:, 0]][:, None]
        with np.errstate(divide="ignore"):
            return cells, to_level(e / covered)


def element_sources(rolling_height_m: ArrayLike, engine_height_m: ArrayLike
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The distinct sources (a part at a height) of vehicle types, and each type's two.

    Parameters
    ----------
    rolling_height_m, engine_height_m : array_like, shape (n_types,)
        Height of each vehicle type's rolling and engine part above the road [m].

    Returns
    -------
    part : numpy.ndarray
        Per source, its part's index into :data:`PARTS` (int64), sorted by part then height.
    height_m : numpy.ndarray
        Per source, its height above the road [m].
    rolling, engine : numpy.ndarray
        Per vehicle type, the index of the source of its rolling and of its engine part.
    """
    rolling = np.asarray(rolling_height_m, float).reshape(-1)
    engine = np.asarray(engine_height_m, float).reshape(-1)
    pairs = np.concatenate([np.column_stack([np.zeros(len(rolling)), rolling]),
                            np.column_stack([np.ones(len(engine)), engine])])
    unique, code = np.unique(pairs, axis=0, return_inverse=True)
    code = code.reshape(-1)
    return (unique[:, 0].astype(np.int64), unique[:, 1], code[:len(rolling)],
            code[len(rolling):])
