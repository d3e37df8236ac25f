"""Noise maps by the energy path: the elements' emitted energy times the attenuation to each
point, summed, cut into the periods of the assessment, and classed for contours.

Propagation is linear, so the sound energy a point receives in time slice p is

    E_p(point) = Σ_e Σ_s Σ_k E[p, e, s, k] · 10^((A_f,k − A_k(e, s, point))/10)     [pW·s]

with E the energy element e's source s emits in octave band k
(:class:`~hvsumo.element_emission.ElementEmission`), A_k the attenuation (ISO 9613-2) and A_f,k
the A-weighting (:func:`slice_energy_at`); the LAeq over a set P of slices is
10·lg(Σ_{p∈P} E_p / Σ_{p∈P} T_p) [dB(A)] with T_p the slice's simulated time. This is the
per-step LAeq of a receiver at that point (:mod:`hvsumo.run.receivers`) but for where a vehicle
radiates from: the middle of the element it is in, not its own position.

The periods (:func:`map_periods`), from slices that each lie within one clock hour:

* ``LAeq``: the whole run;
* ``LAeq_1h`` per clock hour (an hour only partly run: the part run);
* ``LAeq_15h_day`` 07:00–22:00 and ``LAeq_9h_night`` 22:00–07:00 (NSW Road Noise Policy, DECCW
  2011), taken as :func:`hvsumo.metrics.period_steps` takes them for the receivers: every
  occurrence the run covers whole, or else of the first whole clock day (24 h) its hours in the
  period;
* ``Lden`` and ``Lnight`` (Directive 2002/49/EC, Annex I): day 07–19, evening 19–23, night
  23–07, each taken the same way, where the run covers all three:
  L_den = 10·lg((12·10^(L_day/10) + 4·10^((L_evening + 5)/10) + 8·10^((L_night + 10)/10)) / 24),
  L_night its night LAeq. The Directive's year is the simulated day.

Only whole slices (T_p the full slice) enter the day, night and L_den periods.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.decibel import to_energy, to_level
from hvsumo.metrics import HOUR_S, NSW_DAY, NSW_NIGHT, period_steps

#: The END's periods [h of the day] (Directive 2002/49/EC, Annex I: its default times).
END_DAY, END_EVENING, END_NIGHT = (7.0, 19.0), (19.0, 23.0), (23.0, 7.0)
#: Penalties of the evening and the night in L_den [dB] (Directive 2002/49/EC, Annex I).
END_EVENING_PENALTY_DB, END_NIGHT_PENALTY_DB = 5.0, 10.0
#: The contour classes' edges [dB(A)]: < 45, 45–50, …, 70–75, ≥ 75 (the classes of the French
#: noise-map standard NF S31-130:2008, whose colours :data:`NF_S31_130_COLOURS` are).
CONTOUR_EDGES_DB = (45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0)
#: The NF S31-130 colour of each class, lowest first (as NoiseModelling's style
#: ``style_nf_s31-130.sld`` gives them).
NF_S31_130_COLOURS = ("#48C901", "#53FE00", "#B6FE74", "#FFFE02", "#FFA800", "#FD0000",
                      "#CF03FD", "#920167")


def class_labels() -> list[str]:
    """The contour classes' labels: ``"<45"``, ``"45-50"``, …, ``">=75"``."""
    edges = [f"{e:g}" for e in CONTOUR_EDGES_DB]
    return [f"<{edges[0]}", *(f"{a}-{b}" for a, b in zip(edges[:-1], edges[1:], strict=True)),
            f">={edges[-1]}"]


def level_class(level_db: ArrayLike) -> np.ndarray:
    """Each level's class index 0 … 7 in :data:`CONTOUR_EDGES_DB` (a level on an edge is in the
    class above it); −1 for NaN."""
    level = np.asarray(level_db, float)
    out = np.searchsorted(np.asarray(CONTOUR_EDGES_DB), level, side="right")
    return np.where(np.isnan(level), -1, out)


def slice_energy_at(energy: np.ndarray, weighted: np.ndarray) -> np.ndarray:
    """The energy each point receives per slice, E_p(point) (module notes) [pW·s].

    Parameters
    ----------
    energy : numpy.ndarray
        E [pW·s], shape (n_slices, n_elements, n_sources, 8).
    weighted : numpy.ndarray
        10^((A_f,k − A_k)/10) [-] from each element's source to each point, shape
        (n_points, n_elements, n_sources, 8) (0 for a path not heard).

    Returns
    -------
    numpy.ndarray
        Shape (n_slices, n_points).
    """
    n = energy.shape[0]
    return energy.reshape(n, -1) @ weighted.reshape(len(weighted), -1).astype(float).T


def map_periods(start_s: ArrayLike, covered_s: ArrayLike, period_s: float,
                start_clock_s: float = 0.0) -> dict[str, np.ndarray]:
    """The slices each period of the map is taken over (module notes).

    Parameters
    ----------
    start_s : array_like
        Start of each slice [s of simulation time], shape (n,), every *period_s*.
    covered_s : array_like
        Its simulated time T_p [s].
    period_s : float
        The slice length [s]; it divides 3600 s and the slices start on its multiples of the
        clock.
    start_clock_s : float
        Clock time at simulation time 0 [s after midnight].

    Returns
    -------
    dict of str to numpy.ndarray
        bool masks of shape (n,): ``"LAeq"``, ``"LAeq_15h_day"``, ``"LAeq_9h_night"``,
        ``"day"``, ``"evening"``, ``"night"`` (the END's), and ``"hour_<h>"`` per clock hour
        h counted from midnight of the first day. A period the run does not cover: all False.
    """
    start = np.asarray(start_s, float)
    covered = np.asarray(covered_s, float)
    whole = covered >= period_s * (1 - 1e-9)
    out = {"LAeq": covered > 0}

    def taken(period):
        mask = np.zeros(len(start), bool)
        if whole.any():
            mask[whole] = period_steps(start[whole], period_s, period, start_clock_s,
                                       typical_day=True)
        return mask

    out["LAeq_15h_day"] = taken(NSW_DAY)
    out["LAeq_9h_night"] = taken(NSW_NIGHT)
    out["day"], out["evening"], out["night"] = (taken(p) for p in (END_DAY, END_EVENING,
                                                                   END_NIGHT))
    hour = np.floor((start_clock_s + start) / HOUR_S + 1e-9).astype(np.int64)
    for h in np.unique(hour[covered > 0]):
        out[f"hour_{h}"] = (hour == h) & (covered > 0)
    return out


def period_levels(received: np.ndarray, covered_s: ArrayLike,
                  periods: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The map's metrics at every point from the energy received per slice.

    Parameters
    ----------
    received : numpy.ndarray
        E_p(point) [pW·s], shape (n_slices, n_points) (:func:`slice_energy_at`).
    covered_s : array_like
        T_p [s], shape (n_slices,).
    periods : dict
        :func:`map_periods`.

    Returns
    -------
    dict of str to numpy.ndarray
        Levels [dB(A)] of shape (n_points,): ``LAeq``, ``LAeq_15h_day``, ``LAeq_9h_night``,
        ``Lden``, ``Lnight`` and ``LAeq_1h_<h>``, those the run covers (others left out); a
        point that received nothing is at 0 dB(A) (no ambient noise, as at the receivers).
    """
    covered = np.asarray(covered_s, float)

    def laeq(mask):
        energy = received[mask].sum(axis=0) / covered[mask].sum()
        return np.maximum(to_level(np.maximum(energy, 1.0)), 0.0)

    out = {}
    for name in ("LAeq", "LAeq_15h_day", "LAeq_9h_night"):
        if periods[name].any():
            out[name] = laeq(periods[name])
    if all(periods[p].any() for p in ("day", "evening", "night")):
        day, evening, night = (laeq(periods[p]) for p in ("day", "evening", "night"))
        out["Lden"] = to_level((12 * to_energy(day)
                                + 4 * to_energy(evening + END_EVENING_PENALTY_DB)
                                + 8 * to_energy(night + END_NIGHT_PENALTY_DB)) / 24)
        out["Lnight"] = night
    for name, mask in periods.items():
        if name.startswith("hour_"):
            out[f"LAeq_1h_{name[5:]}"] = laeq(mask)
    return out
