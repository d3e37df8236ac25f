"""FHWA TNM full-throttle heavy-truck engine noise as a sound power (the paper's Eq. 2)."""

from __future__ import annotations

from functools import cache

import numpy as np

from hvsumo.decibel import to_energy
from hvsumo.emission.nord2000 import REFERENCE_SPEED, a_weighted_total, propulsion_noise_spectrum
from hvsumo.emission.tables import data_table
from hvsumo.octaves import third_octaves_to_octaves

#: Distance of TNM's reference emission levels, 50 ft [m] (FHWA TNM Technical Manual, Sec. 2.1).
TNM_REFERENCE_DISTANCE = 15.24


@cache
def engine_noise_level() -> float:
    """Full-throttle heavy-vehicle engine sound power level L_WA,engine [dB(A)] (the paper's Eq. 2).

    FHWA TNM gives heavy trucks at full throttle a constant reference energy mean emission level
    C = 80 dB(A) at r = 15.24 m (50 ft) (TNM Technical Manual, Table 10). Over hard ground a point
    source radiates into a half space, so L_W = L_p + 10·lg(2π·r²):
    80 + 10·lg(2π·15.24²) = 111.64 dB(A), independent of speed and grade.

    Returns
    -------
    float
        111.64 [dB(A) re 1 pW].
    """
    tnm = data_table("tnm_remel.csv").set_index("vehicle")
    level_at_r = float(tnm.loc["heavy_truck", "C_full_throttle"])
    return float(level_at_r + 10.0 * np.log10(2.0 * np.pi * TNM_REFERENCE_DISTANCE**2))


@cache
def engine_noise_spectrum() -> np.ndarray:
    """Full-throttle engine sound power per band [dB re 1 pW], shape (27,), read-only.

    TNM gives only an A-weighted level; the band shape here is Nord2000's category 3 propulsion
    spectrum at 70 km/h (Table A.1), shifted so that its A-weighted total is
    :func:`engine_noise_level`.
    """
    shape = propulsion_noise_spectrum(REFERENCE_SPEED, 3)
    spectrum = shape + (engine_noise_level() - a_weighted_total(shape))
    spectrum.flags.writeable = False
    return spectrum


@cache
def engine_octave_power() -> np.ndarray:
    """:func:`engine_noise_spectrum` per octave band 63 Hz – 8 kHz as a power [pW], shape (8,),
    read-only (each octave its third octaves' A-weighted power weighted back at its centre:
    :func:`~hvsumo.octaves.third_octaves_to_octaves`)."""
    power = to_energy(third_octaves_to_octaves(engine_noise_spectrum()))
    power.flags.writeable = False
    return power
