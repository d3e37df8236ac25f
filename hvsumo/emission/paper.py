"""The paper's emission model: Nord2000 rolling noise, FHWA TNM full-throttle engine noise.

Each vehicle is a point source whose A-weighted sound power level L_WA [dB(A) re 1 pW] is the
energetic sum of a rolling (tyre/road) and an engine (propulsion) part, as in the paper:

* rolling, the paper's Eq. (1): Nord2000 per third-octave band with the axle term
  (:func:`~hvsumo.emission.nord2000.rolling_noise_spectrum`);
* engine, the paper's Eq. (2): 111.6 dB(A) at full throttle whatever the speed and grade (FHWA
  TNM, :func:`~hvsumo.emission.tnm.engine_noise_level`); below full throttle (hvsumo's
  assumption) interpolated in energy by the engine load down to Nord2000 constant-speed
  propulsion (:func:`~hvsumo.emission.nord2000.propulsion_noise_spectrum`);
* light vehicles: Nord2000 category 1 rolling and propulsion.

Registered as the emission model ``"nord2000"`` (:func:`paper_emission`). Speeds are in m/s.
"""

from __future__ import annotations

import numpy as np

from hvsumo.decibel import energetic_sum, to_energy, to_level
from hvsumo.emission.nord2000 import (
    MIN_ROLLING_SPEED,
    REFERENCE_SPEED,
    band_sums,
    propulsion_noise_spectrum,
    rolling_noise_spectrum,
)
from hvsumo.emission.registry import (
    EmissionSpec,
    VehicleEmission,
    VehicleRows,
    register_emission_model,
)
from hvsumo.emission.tnm import engine_noise_level, engine_noise_spectrum, engine_octave_power
from hvsumo.octaves import N_BANDS, THIRD_OCTAVE_BANDS_HZ


def vehicle_levels(speed, heavy, axles, engine_load, bands: bool = False, engine_brake_db=None,
                   octaves: bool = False) -> VehicleEmission:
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
    VehicleEmission
        ``rolling_dBA``, ``engine_dBA``, ``total_dBA``: L_WA [dB(A) re 1 pW], shape (n,), total
        their energetic sum; with *bands*, ``bands``: the total L_W per third-octave band
        [dB re 1 pW], shape (n, 27); with *octaves*, ``rolling_w`` and ``engine_w``: the two
        parts' sound power per octave band 63 Hz – 8 kHz [pW], shape (n, 8).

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
    rolling_s[heavy] = band_sums(3, "rolling", t[heavy], width) * (axles[heavy] / 4.0)[:, None]
    rolling_s[light] = band_sums(1, "rolling", t[light], width)
    part_s[heavy] = band_sums(3, "propulsion", s[heavy], width)
    part_s[light] = band_sums(1, "propulsion", s[light], width)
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
        engine_b = to_level((1 - wb) * to_energy(part_b) + wb * to_energy(engine_noise_spectrum()))
        engine_b[braking] = part_b[braking] + brake[braking][:, None]
        spectrum = energetic_sum(np.stack([rolling_b, engine_b]), axis=0)
    if not octaves:
        return VehicleEmission(rolling, engine, total, bands=spectrum)
    part_w = part_s[:, 1:]
    engine_w = part_w.copy()  # load 0 (cars, coasting): the part-load powers as they are
    loaded = w > 0
    engine_w[loaded] = ((1.0 - w[loaded, None]) * part_w[loaded]
                        + w[loaded, None] * engine_octave_power())
    engine_w[braking] = part_w[braking] * to_energy(brake[braking])[:, None]
    return VehicleEmission(rolling, engine, total, rolling_s[:, 1:], engine_w, spectrum)


def octave_sound_power(speed, heavy, axles, engine_load, engine_brake_db=None):
    """Rolling and engine sound power per octave band 63 Hz – 8 kHz of a mix of vehicles.

    The octave-band form of :func:`vehicle_levels` (same models, same engine-load
    interpolation, same engine brake), for propagation (:mod:`hvsumo.run.receivers`): each octave
    is its third octaves' A-weighted power weighted back at its centre, so that the octaves keep
    the A-weighted total (:func:`~hvsumo.octaves.third_octaves_to_octaves`), computed without
    forming the 27 bands (grouped by slope, as :func:`rolling_noise_level`).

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
    emission = vehicle_levels(speed, heavy, axles, engine_load, engine_brake_db=engine_brake_db,
                              octaves=True)
    return emission.rolling_w, emission.engine_w


def paper_emission(rows: VehicleRows, spec: EmissionSpec, octaves: bool = False,
                   bands: bool = False) -> VehicleEmission:
    """The emission model ``"nord2000"``: :func:`vehicle_levels` of *rows* (its grade unused:
    the engine load carries the climb; *spec* has no setting for it), bands the 27 third
    octaves 25 Hz – 10 kHz."""
    return vehicle_levels(rows.speed, rows.heavy, rows.axles, rows.engine_load, bands,
                          rows.engine_brake_db, octaves)


register_emission_model("nord2000", paper_emission, THIRD_OCTAVE_BANDS_HZ)
