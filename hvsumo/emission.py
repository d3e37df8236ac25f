"""Road-vehicle sound power: Nord2000 rolling and propulsion noise, FHWA TNM full-throttle engine.

Each vehicle is a point source whose A-weighted sound power level L_WA [dB(A) re 1 pW] is the
energetic sum of a rolling (tyre/road) and a propulsion (engine) part, as in the paper:

* rolling, the paper's Eq. (1) with Nord2000 coefficients per third-octave band i::

      L_WR,i = a_R,i + Δa_R,i + b_R,i · lg(v / 70 km/h) + 10 · lg(N / 4)

  (Jonasson 2006, SP Rapport 2006:12, Eq. (3.1) and Tables A.1, A.2; the axle term applies to
  heavy vehicles, category 3, whose a_R is tabulated for 4 axles);
* propulsion, Nord2000 ``L_WP,i = a_P,i + b_P,i · (v − 70 km/h) / 70 km/h`` (ibid., Eq. (3.3)),
  used for cars and for trucks that are not at full throttle;
* full-throttle engine, the paper's Eq. (2): 111.6 dB(A) whatever the speed and grade (FHWA TNM).

The CNOSSOS-EU road emission (:mod:`hvsumo.cnossos`, :func:`cnossos_spectrum`) is the other
model a scenario may choose (``[emission] model = "cnossos"``): :func:`cnossos_vehicle_levels`
gives a mix of vehicles its levels as :func:`vehicle_levels` does for the paper's model.

Speeds are in m/s; km/h appear only inside the reference speed of the tables.
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.cnossos import category_for_axles
from hvsumo.cnossos import cnossos_spectrum as cnossos_spectrum  # the API's name for it here
from hvsumo.cnossos import propulsion_spectrum as cnossos_propulsion
from hvsumo.cnossos import rolling_spectrum as cnossos_rolling
from hvsumo.decibel import energetic_sum, to_energy, to_level
from hvsumo.octaves import N_BANDS, N_THIRD_OCTAVES, octave_a_weighting, third_octaves_to_octaves

if TYPE_CHECKING:
    import pandas as pd

#: Emission models a scenario may choose.
EMISSION_MODELS = ("nord2000", "cnossos")
#: Nord2000 reference speed v_ref = 70 km/h [m/s].
REFERENCE_SPEED = 70.0 / 3.6
#: Lowest speed at which rolling noise is evaluated [m/s]; below it the Nord2000 regression has
#: no meaning and lg(v) diverges. At 1 m/s the rolling level is > 40 dB below the engine's.
MIN_ROLLING_SPEED = 1.0
#: Distance of TNM's reference emission levels, 50 ft [m] (FHWA TNM Technical Manual, Sec. 2.1).
TNM_REFERENCE_DISTANCE = 15.24

#: Vehicle categories of Nord2000: 1 light vehicles, 3 heavy multi-axle vehicles.
CATEGORIES = (1, 3)


@cache
def _table(name: str) -> pd.DataFrame:
    import pandas as pd  # here: a run's parent process steps SUMO without pandas

    with resources.files("hvsumo").joinpath("data", name).open() as f:
        return pd.read_csv(f, comment="#")


def band_frequencies() -> np.ndarray:
    """Third-octave band centre frequencies 25 Hz … 10 kHz [Hz], shape (27,)."""
    return _table("nord2000_road.csv")["f_Hz"].to_numpy(float)


@cache
def _a_weighting() -> np.ndarray:
    weights = _table("a_weighting.csv")["A_dB"].to_numpy(float)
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
    t = _table("nord2000_road.csv")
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
    third octave i (:func:`~hvsumo.octaves.third_octaves_to_octaves`) and C_g has shape (8,).
    Returns (b_g, C_g).
    """
    a_r, b_r, a_p, b_p = _coefficients(category)
    a, b = (a_r, b_r) if part == "rolling" else (a_p, b_p)
    slopes, group = np.unique(b, return_inverse=True)
    if not octaves:
        return slopes, np.bincount(group, weights=to_energy(a + _a_weighting()))
    weights = np.zeros((len(slopes), N_BANDS))
    kept = np.arange(N_THIRD_OCTAVES - 3 * N_BANDS, N_THIRD_OCTAVES)  # 50 Hz … 10 kHz
    np.add.at(weights, (group[kept], np.arange(len(kept)) // 3), to_energy(a[kept]))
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
    tnm = _table("tnm_remel.csv").set_index("vehicle")
    level_at_r = float(tnm.loc["heavy_truck", "C_full_throttle"])
    return float(level_at_r + 10.0 * np.log10(2.0 * np.pi * TNM_REFERENCE_DISTANCE**2))


@cache
def _engine_noise_spectrum() -> np.ndarray:
    shape = propulsion_noise_spectrum(REFERENCE_SPEED, 3)
    return shape + (engine_noise_level() - a_weighted_total(shape))


def engine_noise_spectrum() -> np.ndarray:
    """Full-throttle engine sound power per band [dB re 1 pW], shape (27,).

    TNM gives only an A-weighted level; the band shape here is Nord2000's category 3 propulsion
    spectrum at 70 km/h (Table A.1), shifted so that its A-weighted total is
    :func:`engine_noise_level`.
    """
    return _engine_noise_spectrum().copy()


def vehicle_levels(speed, heavy, axles, engine_load, bands: bool = False, engine_brake_db=None,
                   octaves: bool = False):
    """Rolling, engine and total L_WA [dB(A)] of a mix of vehicles (and per-band L_W [dB]).

    Heavy vehicles: Nord2000 category 3 rolling with the axle term (paper Eq. 1); engine noise
    between Nord2000 category 3 constant-speed propulsion (load 0: what a speed-limit model
    uses) and the TNM full-throttle level of the paper's Eq. (2) (load 1), interpolated in energy
    with the engine load: E = E_part + load·(E_full − E_part). The interpolation is hvsumo's
    assumption for trucks that hold their cruise speed or are held back by traffic; at full
    throttle, as in the paper, the engine level is 111.6 dB(A) whatever the speed.
    Light vehicles: Nord2000 category 1 rolling and propulsion.

    Parameters
    ----------
    speed : numpy.ndarray
        Speed [m/s], shape (n,).
    heavy : numpy.ndarray
        bool, shape (n,).
    axles : numpy.ndarray
        Number of axles (used for heavy vehicles), shape (n,).
    engine_load : numpy.ndarray
        Engine load in [0, 1] (used for heavy vehicles), shape (n,);
        see :func:`hvsumo.dynamics.engine_load`.
    bands : bool
        Also return the unweighted total spectrum, shape (n, 27).
    engine_brake_db : numpy.ndarray, optional
        Where > 0, a loud engine brake works: the engine level is the Nord2000 propulsion level
        at that speed plus this [dB] (ΔL_eb, about 10 dB: NZ Transport Agency), load ignored.
    octaves : bool
        Also return the octave-band sound powers of :func:`octave_sound_power`, from the same
        band sums (each speed's powers 10^(b_g·t/10) computed once for both).

    Returns
    -------
    rolling, engine, total : numpy.ndarray
        L_WA [dB(A) re 1 pW], shape (n,); total is their energetic sum.
    bands : numpy.ndarray or None
        Total L_W per third-octave band [dB re 1 pW], shape (n, 27), if *bands*.
    rolling_w, engine_w : numpy.ndarray
        With *octaves* only: sound power per octave band 63 Hz – 8 kHz [pW], shape (n, 8).

    Notes
    -----
    Evaluated without forming the 27 bands (unless *bands*): per category and part, the bands
    are grouped by their slope (:func:`rolling_noise_level`), and one product with the groups'
    weights gives the A-weighted total and, with *octaves*, the octave sums.
    """
    speed, heavy = np.asarray(speed, float), np.asarray(heavy, bool)
    axles = np.broadcast_to(np.asarray(axles, float), speed.shape)
    load = np.broadcast_to(np.clip(np.asarray(engine_load, float), 0.0, 1.0), speed.shape)
    brake = (np.zeros(speed.shape) if engine_brake_db is None
             else np.broadcast_to(np.asarray(engine_brake_db, float), speed.shape))
    light, braking = ~heavy, brake > 0
    t = np.log10(np.maximum(speed, MIN_ROLLING_SPEED) / REFERENCE_SPEED)  # Eq. (3.1)
    s = (speed - REFERENCE_SPEED) / REFERENCE_SPEED                      # Eq. (3.3)
    width = 1 + N_BANDS if octaves else 1  # column 0: A-weighted; then the octaves
    rolling_s, part_s = np.empty(speed.shape + (width,)), np.empty(speed.shape + (width,))
    rolling_s[heavy] = _band_sums(3, "rolling", t[heavy], width) * (axles[heavy] / 4.0)[:, None]
    rolling_s[light] = _band_sums(1, "rolling", t[light], width)
    part_s[heavy] = _band_sums(3, "propulsion", s[heavy], width)
    part_s[light] = _band_sums(1, "propulsion", s[light], width)
    rolling, part = to_level(rolling_s[:, 0]), to_level(part_s[:, 0])
    w = np.where(heavy & ~braking, load, 0.0)
    engine = to_level((1 - w) * part_s[:, 0] + w * to_energy(engine_noise_level()))
    engine[w == 1.0] = engine_noise_level()  # at full throttle exactly the TNM level
    engine[braking] = part[braking] + brake[braking]
    total = energetic_sum(np.stack([rolling, engine]), axis=0)
    spectrum = None
    if bands:
        rolling_b = np.empty(speed.shape + (27,))
        part_b = np.empty(speed.shape + (27,))
        rolling_b[heavy] = rolling_noise_spectrum(speed[heavy], axles[heavy], 3)
        rolling_b[light] = rolling_noise_spectrum(speed[light], category=1)
        part_b[heavy] = propulsion_noise_spectrum(speed[heavy], 3)
        part_b[light] = propulsion_noise_spectrum(speed[light], 1)
        wb = w[:, None]
        engine_b = to_level((1 - wb) * to_energy(part_b) + wb * to_energy(_engine_noise_spectrum()))
        engine_b[braking] = part_b[braking] + brake[braking][:, None]
        spectrum = energetic_sum(np.stack([rolling_b, engine_b]), axis=0)
    if not octaves:
        return rolling, engine, total, spectrum
    part_w = part_s[:, 1:]
    engine_w = part_w.copy()  # load 0 (cars, coasting): the part-load powers as they are
    loaded = w > 0
    engine_w[loaded] = ((1.0 - w[loaded, None]) * part_w[loaded]
                        + w[loaded, None] * _engine_octave_power())
    engine_w[braking] = part_w[braking] * to_energy(brake[braking])[:, None]
    return rolling, engine, total, spectrum, rolling_s[:, 1:], engine_w


def octave_sound_power(speed, heavy, axles, engine_load, engine_brake_db=None):
    """Rolling and engine sound power per octave band 63 Hz – 8 kHz of a mix of vehicles.

    The octave-band form of :func:`vehicle_levels` (same models, same engine-load
    interpolation, same engine brake), for propagation (:mod:`hvsumo.receivers`): each octave
    is the energetic sum of its three third octaves
    (:func:`~hvsumo.octaves.third_octaves_to_octaves`), computed without forming the 27 bands
    (grouped by slope, as :func:`rolling_noise_level`).

    Parameters
    ----------
    speed, heavy, axles, engine_load, engine_brake_db
        As for :func:`vehicle_levels`: speed [m/s], heavy flag, axles [-], engine load [0..1]
        and the engine brake's ΔL [dB] (where > 0), each shape (n,) or scalar.

    Returns
    -------
    rolling, engine : numpy.ndarray
        Unweighted sound power per octave band W_k = 10^(L_W,k/10) [pW], shape (n, 8), in the
        order of :data:`~hvsumo.octaves.OCTAVE_BANDS_HZ`.
    """
    speed = np.atleast_1d(np.asarray(speed, float))
    return vehicle_levels(speed, heavy, axles, engine_load, engine_brake_db=engine_brake_db,
                          octaves=True)[4:]


def _band_sums(category: int, part: str, t: np.ndarray, width: int) -> np.ndarray:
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


@cache
def _engine_octave_power() -> np.ndarray:
    return to_energy(third_octaves_to_octaves(_engine_noise_spectrum()))


def cnossos_octave_sound_power(speed, heavy, axles, grade, temperature_c: float = 20.0,
                               coefficients: str = "2021", engine_brake_db=None):
    """Rolling and propulsion sound power per octave band of a mix of vehicles, CNOSSOS-EU.

    Heavy vehicles are CNOSSOS category 2 or 3 by their axles
    (:func:`~hvsumo.cnossos.category_for_axles`: 3 from 3 axles), light vehicles category 1.
    CNOSSOS-EU has no engine load: its propulsion noise depends on speed and grade only (the
    gradient correction, Eqs. 2.2.13–2.2.16), whatever the truck's throttle.

    Parameters
    ----------
    speed : numpy.ndarray
        Speed [m/s], shape (n,).
    heavy : numpy.ndarray
        bool, shape (n,).
    axles : numpy.ndarray
        Number of axles (used for heavy vehicles), shape (n,).
    grade : numpy.ndarray
        Grade in the direction of travel [-], shape (n,); zeros leave the gradient correction
        out.
    temperature_c : float
        Air temperature [°C].
    coefficients : {"2021", "2015"}
        Coefficient set (:mod:`hvsumo.cnossos`).
    engine_brake_db : numpy.ndarray, optional
        Where > 0, a loud engine brake works: propulsion plus this [dB].

    Returns
    -------
    rolling, propulsion : numpy.ndarray
        Unweighted sound power per octave band W_k = 10^(L_W,k/10) [pW], shape (n, 8)
        (Eqs. 2.2.4 and 2.2.11).
    """
    speed, heavy = np.asarray(speed, float), np.asarray(heavy, bool)
    grade = np.broadcast_to(np.asarray(grade, float), speed.shape)
    category = np.where(heavy, category_for_axles(np.maximum(np.broadcast_to(
        np.asarray(axles, float), speed.shape), 2)), 1)
    brake = (np.zeros(speed.shape) if engine_brake_db is None
             else np.broadcast_to(np.asarray(engine_brake_db, float), speed.shape))
    rolling, propulsion = np.empty(speed.shape + (N_BANDS,)), np.empty(speed.shape + (N_BANDS,))
    for cat in np.unique(category):
        rows = category == cat
        rolling[rows] = to_energy(cnossos_rolling(speed[rows], int(cat), temperature_c,
                                                  coefficients))
        propulsion[rows] = to_energy(cnossos_propulsion(speed[rows], int(cat), grade[rows],
                                                        coefficients) + brake[rows][:, None])
    return rolling, propulsion


def cnossos_vehicle_levels(speed, heavy, axles, grade, temperature_c: float = 20.0,
                           coefficients: str = "2021", bands: bool = False,
                           engine_brake_db=None):
    """Rolling, propulsion and total L_WA [dB(A)] of a mix of vehicles under CNOSSOS-EU.

    The A-weighted totals of :func:`cnossos_octave_sound_power` (same parameters), with
    *bands*: also the total spectrum per octave band 63 Hz – 8 kHz.

    Returns
    -------
    rolling, propulsion, total : numpy.ndarray
        L_WA [dB(A) re 1 pW], shape (n,).
    bands : numpy.ndarray or None
        Total L_W per octave band [dB re 1 pW], shape (n, 8), if *bands*.
    """
    return octave_power_levels(*cnossos_octave_sound_power(
        speed, heavy, axles, grade, temperature_c, coefficients, engine_brake_db), bands)


def octave_power_levels(rolling_w: np.ndarray, engine_w: np.ndarray, bands: bool = False):
    """Rolling, engine and total L_WA [dB(A)] of octave-band sound powers (and the bands).

    Parameters
    ----------
    rolling_w, engine_w : numpy.ndarray
        Sound power per octave band 63 Hz – 8 kHz [pW], shape (n, 8), e.g. from
        :func:`cnossos_octave_sound_power`.
    bands : bool
        Also return the total L_W per octave band [dB re 1 pW], shape (n, 8).

    Returns
    -------
    rolling, engine, total : numpy.ndarray
        L_WA = 10·lg Σ_k W_k·10^(A_k/10) [dB(A) re 1 pW] with the octave A-weighting A_k
        (IEC 61672-1), shape (n,); total is their energetic sum.
    bands : numpy.ndarray or None
    """
    weights = to_energy(octave_a_weighting())
    rolling, engine = to_level(rolling_w @ weights), to_level(engine_w @ weights)
    total = energetic_sum(np.stack([rolling, engine]), axis=0)
    return rolling, engine, total, to_level(rolling_w + engine_w) if bands else None
