"""The insertion loss of a run's barriers and buildings at its receivers, by the energy path.

What the screens take off: the LAeq at a receiver without the barriers and buildings minus the
LAeq with them, the terrain and the ground areas kept, from the same traffic. Both come from the
road elements' emitted energy (:class:`~hvsumo.element_emission.ElementEmission`: per time slice,
element, source (a part at its height) and octave band), times the attenuation of the open and
of the screened site from each element's middle to the receiver
(:func:`hvsumo.road_attenuation.road_attenuation`), as the noise maps are
(:func:`hvsumo.noise_map.slice_energy_at`); so the run's per-step work does not double::

    IL(P) = 10·lg Σ_{p∈P} E_p,open / Σ_{p∈P} E_p,screened     [dB]

over the run, and over the NSW Road Noise Policy's day (LAeq(15h), 07–22) and night (LAeq(9h),
22–07) where the run covers them (:func:`hvsumo.noise_map.map_periods`). A vehicle radiates from
the middle of its element here (the point-source spacing), not from its own position as in the
receivers' step levels; the difference cancels in the loss. The screened factors are the
receivers' own tables at the elements' middles; the open ones are computed for the elements
that emitted, only.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hvsumo.decibel import to_energy
from hvsumo.element_emission import ElementEmission
from hvsumo.noise_map import map_periods, period_levels, slice_energy_at
from hvsumo.octaves import octave_a_weighting
from hvsumo.road_attenuation import road_attenuation
from hvsumo.run.site import Site
from hvsumo.scenario import PropagationSpec

#: receivers.csv's columns of the loss, and the period of :func:`map_periods` each is over.
COLUMNS = {"insertion_loss_dB": "LAeq", "insertion_loss_15h_day_dB": "LAeq_15h_day",
           "insertion_loss_9h_night_dB": "LAeq_9h_night"}


def insertion_loss(site: Site, propagation: PropagationSpec, sites: pd.DataFrame,
                   emission: ElementEmission, element_xyz: np.ndarray, element_run: np.ndarray,
                   source_height_m: np.ndarray, start_clock_s: float, screened,
                   table_heights_m: np.ndarray, cutoff: bool = False) -> pd.DataFrame:
    """The screens' insertion loss at each receiver (module notes).

    Parameters
    ----------
    site : Site
        With barriers or buildings.
    propagation : PropagationSpec
    sites : pandas.DataFrame
        The placed receivers (:func:`~hvsumo.run.receivers.place_receivers`: ``name``,
        ``x_m``, ``y_m``, ``z_m``, ``height_m``).
    emission : ElementEmission
    element_xyz : numpy.ndarray
        (n_elements, 3) each element's middle on the road surface [m].
    element_run : numpy.ndarray
        (n_elements,) the road or lane of each element (consecutive elements of one together).
    source_height_m : numpy.ndarray
        Each emission source's height above the road [m], one of *table_heights_m*.
    start_clock_s : float
        The clock at simulation time 0 [s after midnight].
    screened : callable
        Element indices (k,) → the screened site's A-weighted energy factors
        10^((A_f − A)/10) from their middles, (k, len(table_heights_m), receivers, 8): the
        receivers' own tables (:meth:`~hvsumo.run.receivers.ReceiverPass.factors`).
    table_heights_m : numpy.ndarray
        The source heights of *screened*'s second axis [m].
    cutoff : bool
        Hear only the elements within ``propagation.cutoff_m`` (a network that is not one
        road, as its receivers).

    Returns
    -------
    pandas.DataFrame
        ``name`` and :data:`COLUMNS` [dB] (NaN for a period the run does not cover whole).
    """
    covered = emission.covered_s
    used = np.flatnonzero(emission.energy.sum(axis=(0, 2, 3)) > 0)  # the elements that emitted
    energy = emission.energy[:, used]
    xyz = sites[["x_m", "y_m", "z_m"]].to_numpy(float)
    table_heights_m = np.asarray(table_heights_m, float)
    source = np.searchsorted(table_heights_m, source_height_m)  # each source's table height
    a = road_attenuation(element_xyz[used], xyz, table_heights_m, sites.height_m.to_numpy(float),
                         runs=element_run[used], ground=propagation.ground,
                         ground_areas=site.ground_areas, terrain=site.terrain,
                         ground_method=site.ground_method,
                         temperature_c=propagation.temperature_c,
                         humidity_pct=propagation.humidity_pct)  # (h, receivers, elements, k)
    factors = {"open": to_energy(octave_a_weighting() - a).transpose(2, 0, 1, 3),
               "screened": np.asarray(screened(used), float)}  # (elements, h, receivers, k)
    if cutoff:
        far = np.hypot(element_xyz[used, None, 0] - xyz[None, :, 0],
                       element_xyz[used, None, 1] - xyz[None, :, 1]) > propagation.cutoff_m
        factors["open"] = np.where(far[:, None, :, None], 0.0, factors["open"])
    periods = map_periods(np.arange(len(covered)) * emission.period_s, covered,
                          emission.period_s, start_clock_s)
    levels = {}
    for name, f in factors.items():
        weighted = f[:, source].transpose(2, 0, 1, 3)  # (receivers, elements, sources, k)
        levels[name] = period_levels(slice_energy_at(energy, weighted), covered, periods)
    out = {"name": sites.name.to_numpy(object)}
    for column, period in COLUMNS.items():
        out[column] = levels["open"][period] - levels["screened"][period] \
            if period in levels["open"] else np.full(len(sites), np.nan)
    return pd.DataFrame(out)
