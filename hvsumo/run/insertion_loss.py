"""The insertion loss of a run's barriers and buildings at its receivers, by the energy path.

What the screens take off: the LAeq at a receiver without the barriers and buildings minus the
LAeq with them, the terrain and the ground areas kept, from the same traffic. Both come from the
road elements' emitted energy (:class:`~hvsumo.element_emission.ElementEmission`: per time slice,
element, source (a part at its height) and octave band), times the attenuation of the open and
of the screened site from each element's middle to the receiver
(:func:`hvsumo.road_attenuation.road_attenuation`), as the noise maps are
(:func:`hvsumo.noise_map.slice_energy_at`), so the run's per-step work does not double::

    IL(P) = 10·lg Σ_{p∈P} E_p,open / Σ_{p∈P} E_p,screened     [dB]

over the run, and over the NSW Road Noise Policy's day (LAeq(15h), 07–22) and night (LAeq(9h),
22–07) where the run covers them (:func:`hvsumo.noise_map.map_periods`). A vehicle radiates from
the middle of its element here (the point-source spacing), not from its own position as in the
receivers' step levels; the difference cancels in the loss. Both factors are the receivers' own
tables (:meth:`~hvsumo.run.receivers.ReceiverPass.factors`: the screened ones the run hears
with, the open ones built beside them while SUMO steps) at the elements' middles.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hvsumo.element_emission import ElementEmission
from hvsumo.noise_map import map_periods, period_levels, slice_energy_at

#: receivers.csv's columns of the loss, and the period of :func:`map_periods` each is over.
COLUMNS = {"insertion_loss_dB": "LAeq", "insertion_loss_15h_day_dB": "LAeq_15h_day",
           "insertion_loss_9h_night_dB": "LAeq_9h_night"}


def insertion_loss(emission: ElementEmission, source_height_m: np.ndarray, start_clock_s: float,
                   names, open_site, screened, table_heights_m: np.ndarray) -> pd.DataFrame:
    """The screens' insertion loss at each receiver (module notes).

    Parameters
    ----------
    emission : ElementEmission
        The road elements' emitted energy per slice, element, source and band.
    source_height_m : numpy.ndarray
        Each emission source's height above the road [m], one of *table_heights_m*.
    start_clock_s : float
        The clock at simulation time 0 [s after midnight].
    names : sequence of str
        The receivers.
    open_site, screened : callable
        Element indices (k,) → the A-weighted energy factors 10^((A_f − A)/10) from their
        middles to the receivers, (k, len(table_heights_m), receivers, 8), without and with the
        barriers and buildings (the receivers' tables,
        :meth:`~hvsumo.run.receivers.ReceiverPass.factors`).
    table_heights_m : numpy.ndarray
        The source heights of the factors' second axis [m], increasing.

    Returns
    -------
    pandas.DataFrame
        ``name`` and :data:`COLUMNS` [dB] (NaN for a period the run does not cover whole).
    """
    covered = emission.covered_s
    used = np.flatnonzero(emission.energy.sum(axis=(0, 2, 3)) > 0)  # the elements that emitted
    energy = emission.energy[:, used]
    source = np.searchsorted(np.asarray(table_heights_m, float), source_height_m)
    periods = map_periods(np.arange(len(covered)) * emission.period_s, covered,
                          emission.period_s, start_clock_s)
    levels = {}
    for name, factors in (("open", open_site), ("screened", screened)):
        weighted = np.asarray(factors(used), float)[:, source].transpose(2, 0, 1, 3)
        levels[name] = period_levels(slice_energy_at(energy, weighted), covered, periods)
    out = {"name": np.asarray(names, object)}
    for column, period in COLUMNS.items():
        out[column] = levels["open"][period] - levels["screened"][period] \
            if period in levels["open"] else np.full(len(out["name"]), np.nan)
    return pd.DataFrame(out)
