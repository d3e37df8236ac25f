"""Nord2000 road-vehicle sound power per third-octave band: rolling and propulsion noise.

Each vehicle's rolling (tyre/road) and propulsion (engine, exhaust, transmission) parts, per
third-octave band i (25 Hz – 10 kHz), unweighted [dB re 1 pW]:

* rolling, the paper's Eq. (1)::

      L_WR,i = a_R,i + Δa_R,i + b_R,i · lg(v / 70 km/h) + 10 · lg(N / 4)

  (Jonasson 2006, SP Rapport 2006:12, Eq. (3.1) and Tables A.1, A.2; the axle term applies to
  heavy vehicles, category 3, whose a_R is tabulated for 4 axles);
* propulsion, ``L_WP,i = a_P,i + b_P,i · (v − 70 km/h) / 70 km/h`` (ibid., Eq. (3.3)), at
  constant speed (part load).

The A-weighted totals are evaluated without forming the 27 bands: the bands are grouped by their
slope b (:func:`_slope_groups`), one power per distinct slope. The coefficient table is
``data/nord2000_road.csv`` (its header names the source). Speeds are in m/s.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.decibel import energetic_sum, to_energy, to_level
from hvsumo.emission.tables import data_table
from hvsumo.octaves import N_BANDS, third_octave_weights

#: Nord2000 reference speed v_ref = 70 km/h [m/s].
REFERENCE_SPEED = 70.0 / 3.6
#: Lowest speed at which rolling noise is evaluated [m/s]; below it the Nord2000 regression has
#: no meaning and lg(v) diverges. At 1 m/s the rolling level is > 40 dB below the engine's.
MIN_ROLLING_SPEED = 1.0

#: Vehicle categories of Nord2000: 1 light vehicles, 3 heavy multi-axle vehicles.
CATEGORIES = (1, 3)


def band_frequencies() -> np.ndarray:
    """Third-octave band centre frequencies 25 Hz … 10 kHz [Hz], shape (27,)."""
    return data_table("nord2000_road.csv")["f_Hz"].to_numpy(float)


@cache
def _a_weighting() -> np.ndarray:
    weights = data_table("a_weighting.csv")["A_dB"].to_numpy(float)
    weights.flags.writeable = False
    return weights


def a_weighting() -> np.ndarray:
    """A-weighting at the band centre frequencies [dB], shape (27,) (IEC 61672-1, Table 2)."""
    return _a_weighting().copy()


@cache
def _coefficients(category: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(a_R + Δa_R, b_R, a_P, b_P) per band for Nord2000 *category* (1 or 3)."""
    if category not in CATEGORIES:
        raise ValueError(f"Nord2000 category must be one of {CATEGORIES}, got {category!r}")
    t = data_table("nord2000_road.csv")
    a_r = t["aR_cat1" if category == 1 else "aR_cat3_4axle"] + t["dAR_nordic"]
    return (a_r.to_numpy(float), t["bR"].to_numpy(float),
            t[f"aP_cat{category}"].to_numpy(float), t[f"bP_cat{category}"].to_numpy(float))


def rolling_noise_spectrum(speed: ArrayLike, axles: ArrayLike = 4, category: int = 3) -> np.ndarray:
    """Nord2000 rolling-noise sound power per third-octave band (the paper's Eq. 1).

    Parameters
    ----------
    speed : array_like
        Vehicle speed [m/s]; values below :data:`MIN_ROLLING_SPEED` are evaluated there.
    axles : array_like, default 4
        Number of axles N [-]; the term 10·lg(N/4) [dB] applies to category 3 only
        (3 dB per doubling of axles, Jonasson 2006, Sec. 3.2).
    category : {1, 3}
        Nord2000 vehicle category: 1 light vehicles, 3 heavy vehicles.

    Returns
    -------
    numpy.ndarray
        L_WR,i [dB re 1 pW], unweighted, shape ``broadcast(speed, axles).shape + (27,)``:
        ``a_R,i + Δa_R,i + b_R,i·lg(v/v_ref) + 10·lg(N/4)`` with v_ref = 70 km/h and the
        Nordic (Swedish/Norwegian/Finnish) road correction Δa_R of Table A.2.

    References
    ----------
    H. Jonasson, "Acoustic source modelling of Nordic road vehicles", SP Rapport 2006:12,
    Eq. (3.1), Tables A.1 and A.2.
    """
    a_r, b_r, _, _ = _coefficients(category)
    v = np.maximum(np.asarray(speed, dtype=float), MIN_ROLLING_SPEED)
    level = a_r + b_r * np.log10(v / REFERENCE_SPEED)[..., None]
    if category == 3:
        level = level + (10.0 * np.log10(np.asarray(axles, dtype=float) / 4.0))[..., None]
    return level


def propulsion_noise_spectrum(speed: ArrayLike, category: int = 3) -> np.ndarray:
    """Nord2000 propulsion (engine, exhaust, transmission) sound power per band, part load.

    Parameters
    ----------
    speed : array_like
        Vehicle speed [m/s].
    category : {1, 3}
        Nord2000 vehicle category.

    Returns
    -------
    numpy.ndarray
        L_WP,i = a_P,i + b_P,i·(v − v_ref)/v_ref [dB re 1 pW], unweighted, shape
        ``speed.shape + (27,)``, v_ref = 70 km/h (Jonasson 2006, Eq. (3.3), Table A.1; constant
        speed, no acceleration term).
    """
    _, _, a_p, b_p = _coefficients(category)
    v = np.asarray(speed, dtype=float)
    return a_p + b_p * ((v - REFERENCE_SPEED) / REFERENCE_SPEED)[..., None]


def a_weighted_total(spectrum_db: ArrayLike) -> np.ndarray:
    """A-weighted total L_A = 10·lg Σ_i 10^((L_i + A_i)/10) [dB(A)] over the last (band) axis."""
    return energetic_sum(np.asarray(spectrum_db) + _a_weighting(), axis=-1)


@cache
def _slope_groups(category: int, part: str, octaves: bool) -> tuple[np.ndarray, np.ndarray]:
    """Band energies of a level L_i = a_i + b_i·t, grouped by slope b.

    Σ_i w_i·10^(L_i/10) = Σ_g C_g · 10^(b_g·t/10) with C_g = Σ_{i: b_i = b_g} w_i·10^(a_i/10):
    the same sum, with one power per distinct slope instead of one per band (2 for category 3
    propulsion, 21 for rolling). With *octaves* False, w_i is the A-weighting 10^(A_i/10) and
    C_g a scalar (the A-weighted total); with *octaves* True, w_i selects the octave band of
    third octave i in each octave (:func:`~hvsumo.octaves.third_octave_weights`: the
    octaves of :func:`~hvsumo.octaves.third_octaves_to_octaves`) and C_g has shape (8,).
    Returns (b_g, C_g).
    """
    a_r, b_r, a_p, b_p = _coefficients(category)
    a, b = (a_r, b_r) if part == "rolling" else (a_p, b_p)
    slopes, group = np.unique(b, return_inverse=True)
    if not octaves:
        return slopes, np.bincount(group, weights=to_energy(a + _a_weighting()))
    weights = np.zeros((len(slopes), N_BANDS))
    np.add.at(weights, group, to_energy(a)[:, None] * third_octave_weights())
    return slopes, weights


def _a_weighted_level(category: int, part: str, t: np.ndarray) -> np.ndarray:
    """10·lg Σ_g C_g·10^(b_g·t/10) [dB(A)]: the A-weighted total of a_i + b_i·t, shape of t."""
    slopes, weights = _slope_groups(category, part, False)
    return to_level(to_energy(np.multiply.outer(t, slopes)) @ weights)


def rolling_noise_level(speed: ArrayLike, axles: ArrayLike = 4, category: int = 3) -> np.ndarray:
    """A-weighted rolling-noise sound power level L_WA,rolling [dB(A)] (the paper's Eq. 1).

    Parameters
    ----------
    speed : array_like
        Vehicle speed [m/s].
    axles : array_like, default 4
        Number of axles N [-] (category 3 only).
    category : {1, 3}
        Nord2000 category.

    Returns
    -------
    numpy.ndarray
        A-weighted sum of :func:`rolling_noise_spectrum` [dB(A) re 1 pW]. For a 9-axle truck:
        110.9 dB(A) at 70 km/h, 100.7 dB(A) at 35 km/h, 94.6 dB(A) at 22.5 km/h.

    Notes
    -----
    Evaluated without forming the spectrum: the bands are grouped by their slope b_R
    (the same sum, one power per distinct slope).
    """
    v = np.maximum(np.asarray(speed, dtype=float), MIN_ROLLING_SPEED)
    level = _a_weighted_level(category, "rolling", np.log10(v / REFERENCE_SPEED))
    if category == 3:
        level = level + 10.0 * np.log10(np.asarray(axles, dtype=float) / 4.0)
    return level


def propulsion_noise_level(speed: ArrayLike, category: int = 3) -> np.ndarray:
    """A-weighted Nord2000 part-load propulsion sound power level [dB(A) re 1 pW].

    See :func:`propulsion_noise_spectrum`; speed in [m/s]. Evaluated without forming the
    spectrum (bands grouped by their slope b_P, as in :func:`rolling_noise_level`).
    """
    if category not in CATEGORIES:
        raise ValueError(f"Nord2000 category must be one of {CATEGORIES}, got {category!r}")
    v = np.asarray(speed, dtype=float)
    return _a_weighted_level(category, "propulsion", (v - REFERENCE_SPEED) / REFERENCE_SPEED)


def band_sums(category: int, part: str, t: np.ndarray, width: int) -> np.ndarray:
    """Σ_i w_i·10^((a_i + b_i·t)/10) by slope group (:func:`_slope_groups`), shape
    t.shape + (width,): column 0 with the A-weighting [pW], then (width 9) per octave [pW]."""
    slopes, weights = _band_weights(category, part)
    return to_energy(np.multiply.outer(t, slopes)) @ weights[:, :width]


@cache
def _band_weights(category: int, part: str) -> tuple[np.ndarray, np.ndarray]:
    """(the distinct slopes b_g, their weights C_g: column 0 A-weighted, then per octave)."""
    slopes, a_weighted = _slope_groups(category, part, False)
    _, octaves = _slope_groups(category, part, True)
    return slopes, np.column_stack([a_weighted, octaves])
