"""Octave bands 63 Hz – 8 kHz: their centre frequencies, A-weighting, and third octaves → octaves.

Shared by the CNOSSOS-EU emission (:mod:`hvsumo.emission.cnossos`) and the ISO 9613-2 propagation
(:mod:`hvsumo.propagation`), which both work in these eight bands. A third-octave spectrum (the
paper's Nord2000 and TNM models) enters them through :func:`third_octaves_to_octaves`, whose
octave powers keep the spectrum's A-weighted total exactly.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.decibel import energetic_sum, to_energy, to_level
from hvsumo.errors import InputError

#: Nominal octave-band centre frequencies [Hz] (IEC 61260-1).
OCTAVE_BANDS_HZ = (63, 125, 250, 500, 1000, 2000, 4000, 8000)
#: Number of octave bands.
N_BANDS = len(OCTAVE_BANDS_HZ)
#: Nominal third-octave-band centre frequencies 25 Hz … 10 kHz [Hz] (IEC 61260-1), the bands of
#: Nord2000 (:func:`hvsumo.emission.band_frequencies`).
THIRD_OCTAVE_BANDS_HZ = (25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630,
                         800, 1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000)
#: Number of third-octave bands.
N_THIRD_OCTAVES = len(THIRD_OCTAVE_BANDS_HZ)
#: Third octaves below the 63 Hz octave (25, 31.5, 40 Hz): :func:`third_octaves_to_octaves`
#: counts them in it.
_BELOW_63_HZ = 3

#: A-weighting at the octave-band centre frequencies [dB] (IEC 61672-1:2013, Table 2).
_A_WEIGHTING = np.array([-26.2, -16.1, -8.6, -3.2, 0.0, 1.2, 1.0, -1.1])
_A_WEIGHTING.flags.writeable = False


def octave_a_weighting() -> np.ndarray:
    """A-weighting at the octave-band centre frequencies 63 Hz … 8 kHz [dB], shape (8,).

    −26.2, −16.1, −8.6, −3.2, 0.0, +1.2, +1.0, −1.1 dB (IEC 61672-1:2013, Table 2).
    """
    return _A_WEIGHTING.copy()


def octave_a_weighted_total(spectrum_db: ArrayLike) -> np.ndarray:
    """A-weighted total L_A = 10·lg Σ_k 10^((L_k + A_k)/10) [dB(A)] over the last (octave) axis."""
    return energetic_sum(np.asarray(spectrum_db, dtype=float) + _A_WEIGHTING, axis=-1)


@cache
def third_octave_weights() -> np.ndarray:
    """Weight of each third octave's power in each octave's, W_ik = 10^((A_i − A_k)/10) [-].

    A_i is the A-weighting of third octave i (the package's ``a_weighting.csv``, IEC 61672-1)
    and A_k that of the octave k it lies in (:func:`octave_a_weighting`); the 25, 31.5 and
    40 Hz bands lie in the 63 Hz octave. Read-only, shape (27, 8).
    """
    from hvsumo.emission.tables import data_table  # (the emission package imports this one)

    third = data_table("a_weighting.csv")["A_dB"].to_numpy(float)
    octave = np.maximum(np.arange(N_THIRD_OCTAVES) - _BELOW_63_HZ, 0) // 3
    weights = np.zeros((N_THIRD_OCTAVES, N_BANDS))
    weights[np.arange(N_THIRD_OCTAVES), octave] = 10.0 ** ((third - _A_WEIGHTING[octave]) / 10)
    weights.flags.writeable = False
    return weights


def third_octaves_to_octaves(levels_db: ArrayLike) -> np.ndarray:
    """Levels per third-octave band 25 Hz … 10 kHz → per octave band 63 Hz … 8 kHz, keeping
    the A-weighted energy of each octave.

    ISO 9613-2 attenuates per octave, at its centre frequency, and the A-weighting of an octave
    is that of its centre (:func:`octave_a_weighting`). So that the octaves' A-weighted sum is
    the spectrum's A-weighted total L_WA exactly (the level every other output of a run
    reports), each octave's power is the A-weighted power of its third octaves, weighted back
    at the centre (:func:`third_octave_weights`)::

        L_oct,k = 10·lg Σ_{i in k} 10^((L_i + A_i − A_k)/10),   k = 0 … 7

    (25/31.5/40/50/63/80 Hz → 63 Hz, 100/125/160 Hz → 125 Hz, …, 6300/8000/10000 Hz → 8 kHz).
    Then 10·lg Σ_k 10^((L_oct,k + A_k)/10) = 10·lg Σ_i 10^((L_i + A_i)/10). An octave's level
    differs from the plain energetic sum of its thirds where its spectrum is not flat across it
    (by up to the A-weighting's spread over the octave, about 4 dB at 63 Hz and under 1 dB
    from 250 Hz on): its unweighted level is that of the A-weighted power, not the
    unweighted one.

    Parameters
    ----------
    levels_db : array_like
        Levels [dB], shape (..., 27), in the order of :func:`hvsumo.emission.band_frequencies`.

    Returns
    -------
    numpy.ndarray
        Octave-band levels [dB], shape (..., 8), in the order of :data:`OCTAVE_BANDS_HZ`.
    """
    levels = np.asarray(levels_db, dtype=float)
    if levels.shape[-1:] != (N_THIRD_OCTAVES,):
        raise InputError(f"levels_db: expected {N_THIRD_OCTAVES} third-octave bands on the last "
                         f"axis, got shape {levels.shape}")
    return to_level(to_energy(levels) @ third_octave_weights())
