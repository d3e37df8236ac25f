"""Outdoor sound propagation from a point source: ISO 9613-2:1996, octave bands 63 Hz … 8 kHz.

The sound pressure level at a receiver, per octave band, is (ISO 9613-2, Eqs. 3 and 4)::

    L_p = L_W + D_c − A,    A = A_div + A_atm + A_gr + A_bar + A_misc

with here D_c = 0 dB (omnidirectional source radiating into free space; the ground reflection is
in A_gr), no barrier (A_bar = 0) and no miscellaneous term (A_misc = 0):

* geometrical divergence A_div = 20·lg(d / 1 m) + 11 dB (§7.1, Eq. 7);
* atmospheric absorption A_atm = α·d (§7.2, Eq. 8), α from ISO 9613-1:1993 (Eqs. 3–5, Annex B)
  at the exact octave mid-band frequencies (see :data:`EXACT_OCTAVE_BANDS_HZ`);
* ground attenuation A_gr = A_s + A_r + A_m by the general method over flat ground (§7.3.1,
  Eq. 9, Table 3).

ISO 9613-2 predicts the downwind level (moderate temperature inversion); no meteorological
correction C_met is applied. Its stated accuracy is ±3 dB for d ≤ 1000 m (§9, Table 5).

Everything here is a pure, vectorised numpy function; the band axis is the last one, of length 8,
in the order of :data:`OCTAVE_BANDS_HZ`. Distances are in m, temperatures in °C, relative
humidity in %, pressure in kPa, levels and attenuations in dB.

Typical use for a road of point sources and a set of receivers::

    a = attenuation_matrix(road_xyz, receiver_xyz, 0.5, receiver_height_m, ground=(0, 1, 1))
    lw = third_octaves_to_octaves(vehicle_bands)      # (n_src, 8) from the emission model
    lap = receiver_level(lw, a)                       # (n_rec, n_src) in dB(A)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from hvsumo.errors import InputError
from hvsumo.octaves import (  # noqa: F401 (the octave bands of this module's results)
    N_BANDS,
    OCTAVE_BANDS_HZ,
    octave_a_weighted_total,
    octave_a_weighting,
    third_octaves_to_octaves,
)

#: Exact octave mid-band frequencies f_m = 1000 Hz · 10^(3k/10), k = −4 … 3 (IEC 61260, base 10)
#: [Hz]: 63.1, 125.9, 251.2, 501.2, 1000, 1995, 3981, 7943 Hz. ISO 9613-1 (Note to §6.4) computes
#: its tables at exact mid-band frequencies, and ISO 9613-2 Table 2 is reproduced with these; the
#: nominal frequencies give α up to 1.4 dB/km too high at 8 kHz (off the table's rounding there).
EXACT_OCTAVE_BANDS_HZ = 1000.0 * 10.0 ** (0.3 * np.arange(-4, 4))
EXACT_OCTAVE_BANDS_HZ.flags.writeable = False

#: Reference ambient pressure p_r = 101.325 kPa (ISO 9613-1, §6.2).
REFERENCE_PRESSURE_KPA = 101.325
#: Reference air temperature T_0 = 293.15 K (ISO 9613-1, §6.2).
REFERENCE_TEMPERATURE_K = 293.15
#: Triple-point isotherm temperature T_01 = 273.16 K (ISO 9613-1, Annex B, Eq. B.3).
TRIPLE_POINT_K = 273.16
#: 0 °C in kelvin.
_ZERO_CELSIUS_K = 273.15

#: The regions near the source and the receiver extend 30·h_s and 30·h_r over the ground
#: (ISO 9613-2, §7.3.1, Figure 3).
_REGION_FACTOR = 30.0


def atmospheric_absorption(f_Hz: ArrayLike, temperature_c: ArrayLike = 10.0,
                           humidity_pct: ArrayLike = 70.0,
                           pressure_kpa: ArrayLike = REFERENCE_PRESSURE_KPA) -> np.ndarray:
    """Pure-tone atmospheric absorption coefficient α (ISO 9613-1:1993).

    With T the air temperature [K], p_a the pressure, f the frequency [Hz] and h the molar
    concentration of water vapour [%]::

        α = 8.686·f²·{1.84e−11·(p_a/p_r)^−1·(T/T_0)^(1/2)
                      + (T/T_0)^(−5/2)·[0.01275·e^(−2239.1/T)·(f_rO + f²/f_rO)^−1
                                       + 0.1068·e^(−3352.0/T)·(f_rN + f²/f_rN)^−1]}  [dB/m]

    (Eq. 5), with the relaxation frequencies of oxygen and nitrogen [Hz]::

        f_rO = (p_a/p_r)·(24 + 4.04e4·h·(0.02 + h)/(0.391 + h))                     (Eq. 3)
        f_rN = (p_a/p_r)·(T/T_0)^(−1/2)·(9 + 280·h·e^(−4.170·((T/T_0)^(−1/3) − 1)))  (Eq. 4)

    and h from the relative humidity h_r (Annex B, Eqs. B.1–B.3)::

        h = h_r·(p_sat/p_r)/(p_a/p_r),  p_sat/p_r = 10^C,  C = −6.8346·(T_01/T)^1.261 + 4.6151

    with p_r = 101.325 kPa, T_0 = 293.15 K, T_01 = 273.16 K.

    Parameters
    ----------
    f_Hz : array_like
        Frequency [Hz]. For octave bands pass :data:`EXACT_OCTAVE_BANDS_HZ`, as ISO 9613-2
        Table 2 does.
    temperature_c : array_like, default 10.0
        Air temperature [°C]; ISO 9613-1 covers −20 … +50 °C.
    humidity_pct : array_like, default 70.0
        Relative humidity h_r [%]; ISO 9613-1 covers 10 … 100 %.
    pressure_kpa : array_like, default 101.325
        Atmospheric pressure p_a [kPa].

    Returns
    -------
    numpy.ndarray
        α [dB/m], shape ``broadcast(f_Hz, temperature_c, humidity_pct, pressure_kpa)``. At
        10 °C, 70 % and the exact octave frequencies: 0.12, 0.41, 1.04, 1.93, 3.66, 9.66, 32.8,
        117 dB/km (ISO 9613-2, Table 2: 0.1, 0.4, 1.0, 1.9, 3.7, 9.7, 32.8, 117).

    References
    ----------
    ISO 9613-1:1993, Eqs. (3), (4), (5) and Annex B, Eqs. (B.1)–(B.3).
    """
    f = np.asarray(f_Hz, dtype=float)
    t = np.asarray(temperature_c, dtype=float) + _ZERO_CELSIUS_K
    p = np.asarray(pressure_kpa, dtype=float) / REFERENCE_PRESSURE_KPA  # p_a / p_r
    c = -6.8346 * (TRIPLE_POINT_K / t) ** 1.261 + 4.6151  # Eq. (B.3)
    h = np.asarray(humidity_pct, dtype=float) * 10.0**c / p  # Eqs. (B.1), (B.2) [%]
    tr = t / REFERENCE_TEMPERATURE_K
    fr_o = p * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h))  # Eq. (3)
    fr_n = p * tr**-0.5 * (9.0 + 280.0 * h * np.exp(-4.170 * (tr ** (-1.0 / 3.0) - 1.0)))  # (4)
    return 8.686 * f**2 * (  # Eq. (5)
        1.84e-11 / p * tr**0.5
        + tr**-2.5 * (0.01275 * np.exp(-2239.1 / t) / (fr_o + f**2 / fr_o)
                      + 0.1068 * np.exp(-3352.0 / t) / (fr_n + f**2 / fr_n)))


def divergence(distance_m: ArrayLike) -> np.ndarray:
    """Attenuation by geometrical divergence A_div = 20·lg(d / d_0) + 11 dB, d_0 = 1 m.

    Spherical spreading from a point source in free field; 6.02 dB per doubling of distance.

    Parameters
    ----------
    distance_m : array_like
        Source-to-receiver distance d [m], > 0.

    Returns
    -------
    numpy.ndarray
        A_div [dB], same shape as *distance_m*.

    References
    ----------
    ISO 9613-2:1996, §7.1, Eq. (7).
    """
    d = np.asarray(distance_m, dtype=float)
    if np.any(~(d > 0)):
        raise InputError(f"distance_m: expected distances > 0 m, got min {np.min(d)!r}")
    return 20.0 * np.log10(d) + 11.0


def _ground_factors(ground) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(G_s, G_m, G_r) from a scalar G or a 3-tuple, each checked to lie in [0, 1]."""
    if isinstance(ground, tuple):
        if len(ground) != 3:
            raise InputError(f"ground: expected G or a tuple (G_s, G_m, G_r), got {ground!r}")
        factors = tuple(np.asarray(g, dtype=float) for g in ground)
    else:
        g = np.asarray(ground, dtype=float)
        factors = (g, g, g)
    for name, g in zip(("G_s", "G_m", "G_r"), factors, strict=True):
        if np.any(~((g >= 0) & (g <= 1))):
            raise InputError(f"ground: {name} must lie in [0, 1] (0 hard, 1 porous), got {g!r}")
    return factors


def _region_attenuation(g: np.ndarray, h: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """A_s (or A_r) of ISO 9613-2 Table 3 for ground factor *g*, height *h* [m], d_p [m]."""
    near = 1.0 - np.exp(-dp / 50.0)
    a = (1.5 + 3.0 * np.exp(-0.12 * (h - 5.0) ** 2) * near
         + 5.7 * np.exp(-0.09 * h**2) * (1.0 - np.exp(-2.8e-6 * dp**2)))
    b = 1.5 + 8.6 * np.exp(-0.09 * h**2) * near
    c = 1.5 + 14.0 * np.exp(-0.46 * h**2) * near
    d = 1.5 + 5.0 * np.exp(-0.9 * h**2) * near
    high = -1.5 * (1.0 - g)
    shape = np.broadcast_shapes(g.shape, h.shape, dp.shape)
    return np.stack(np.broadcast_arrays(
        np.full(shape, -1.5), -1.5 + g * a, -1.5 + g * b, -1.5 + g * c, -1.5 + g * d,
        high, high, high), axis=-1)


def ground_attenuation(plan_distance_m: ArrayLike, source_height_m: ArrayLike,
                       receiver_height_m: ArrayLike, ground=0.0) -> np.ndarray:
    """Ground attenuation A_gr = A_s + A_r + A_m by the general method (ISO 9613-2, §7.3.1).

    The ground between source and receiver is split into a source region (30·h_s from the
    source), a receiver region (30·h_r from the receiver) and the middle region between them
    (none if they overlap). Each has a ground factor G: 0 hard (paving, water, concrete),
    1 porous (grass, crops, trees), in between the porous fraction. Per octave band (Table 3),
    with h = h_s, G = G_s for A_s and h = h_r, G = G_r for A_r::

        band      A_s or A_r [dB]              A_m [dB]
        63 Hz     −1.5                         −3q
        125 Hz    −1.5 + G·a′(h)               −3q·(1 − G_m)
        250 Hz    −1.5 + G·b′(h)               −3q·(1 − G_m)
        500 Hz    −1.5 + G·c′(h)               −3q·(1 − G_m)
        1 kHz     −1.5 + G·d′(h)               −3q·(1 − G_m)
        2–8 kHz   −1.5·(1 − G)                 −3q·(1 − G_m)

        a′(h) = 1.5 + 3.0·e^(−0.12(h−5)²)·(1 − e^(−d_p/50)) + 5.7·e^(−0.09h²)·(1 − e^(−2.8e−6·d_p²))
        b′(h) = 1.5 + 8.6·e^(−0.09h²)·(1 − e^(−d_p/50))
        c′(h) = 1.5 + 14.0·e^(−0.46h²)·(1 − e^(−d_p/50))
        d′(h) = 1.5 + 5.0·e^(−0.9h²)·(1 − e^(−d_p/50))
        q = 0 if d_p ≤ 30(h_s + h_r), else 1 − 30(h_s + h_r)/d_p

    (h, d_p in m). Hard ground everywhere gives −3 − 3q in every band; negative values are a
    gain from the ground reflection. The method is for ground that is flat, horizontal or of
    constant slope, and for downwind propagation.

    Parameters
    ----------
    plan_distance_m : array_like
        Source-to-receiver distance projected on the ground plane d_p [m], ≥ 0.
    source_height_m : array_like
        Source height above the ground h_s [m], ≥ 0.
    receiver_height_m : array_like
        Receiver height above the ground h_r [m], ≥ 0.
    ground : float or array_like or tuple of 3, default 0.0
        One G for all three regions, or a tuple (G_s, G_m, G_r) [-]; each in [0, 1] and
        broadcast with the geometry (an array, not a tuple, is one G per position).

    Returns
    -------
    numpy.ndarray
        A_gr [dB], shape ``broadcast(plan_distance_m, source_height_m, receiver_height_m, G) +
        (8,)``.

    References
    ----------
    ISO 9613-2:1996, §7.3.1, Eq. (9), Table 3, Figure 3.
    """
    dp = np.asarray(plan_distance_m, dtype=float)
    hs = np.asarray(source_height_m, dtype=float)
    hr = np.asarray(receiver_height_m, dtype=float)
    for name, x in (("plan_distance_m", dp), ("source_height_m", hs),
                    ("receiver_height_m", hr)):
        if np.any(~(x >= 0)):
            raise InputError(f"{name}: expected values ≥ 0 m, got min {np.min(x)!r}")
    gs, gm, gr = _ground_factors(ground)
    reach = _REGION_FACTOR * (hs + hr)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(dp > reach, 1.0 - reach / np.where(dp > 0, dp, 1.0), 0.0)
    a_m = -3.0 * q[..., None] * np.where(np.arange(N_BANDS) == 0, 1.0, (1.0 - gm)[..., None])
    return _region_attenuation(gs, hs, dp) + _region_attenuation(gr, hr, dp) + a_m


def point_source_attenuation(distance_m: ArrayLike, plan_distance_m: ArrayLike,
                             source_height_m: ArrayLike, receiver_height_m: ArrayLike,
                             ground=0.0, temperature_c: float = 10.0, humidity_pct: float = 70.0,
                             pressure_kpa: float = REFERENCE_PRESSURE_KPA) -> np.ndarray:
    """Total attenuation A = A_div + A_atm + A_gr per octave band (ISO 9613-2, Eq. 4).

    ``L_p = L_W − A`` (Eq. 3 with D_c = 0, A_bar = A_misc = 0); A_atm = α·d (§7.2, Eq. 8) with α
    from :func:`atmospheric_absorption` at :data:`EXACT_OCTAVE_BANDS_HZ`.

    Parameters
    ----------
    distance_m : array_like
        Source-to-receiver distance d [m], > 0.
    plan_distance_m : array_like
        Its projection on the ground plane d_p [m].
    source_height_m, receiver_height_m : array_like
        h_s, h_r above the ground [m].
    ground : float or array_like or tuple of 3, default 0.0
        G or (G_s, G_m, G_r), see :func:`ground_attenuation`.
    temperature_c : float, default 10.0
        Air temperature [°C].
    humidity_pct : float, default 70.0
        Relative humidity [%].
    pressure_kpa : float, default 101.325
        Atmospheric pressure [kPa].

    Returns
    -------
    numpy.ndarray
        A [dB], shape ``broadcast(inputs) + (8,)``.

    References
    ----------
    ISO 9613-2:1996, Eqs. (3), (4), (7), (8), (9); ISO 9613-1:1993, Eq. (5).
    """
    d = np.asarray(distance_m, dtype=float)
    alpha = atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ, temperature_c, humidity_pct,
                                   pressure_kpa)
    return (divergence(d)[..., None] + alpha * d[..., None]
            + ground_attenuation(plan_distance_m, source_height_m, receiver_height_m, ground))


def attenuation_matrix(source_xyz: ArrayLike, receiver_xyz: ArrayLike, source_height_m: ArrayLike,
                       receiver_height_m: ArrayLike, ground=0.0, temperature_c: float = 10.0,
                       humidity_pct: float = 70.0, pressure_kpa: float = REFERENCE_PRESSURE_KPA,
                       dtype: DTypeLike = np.float32) -> np.ndarray:
    """Attenuation A per receiver, source and octave band, for a precomputed lookup table.

    The point source i sits *source_height_m* above the road-surface point ``source_xyz[i]``;
    receiver j is at ``receiver_xyz[j]``. For each pair::

        d   = |receiver_xyz[j] − (source_xyz[i] + h_s,i·ẑ)|      3-D distance [m]
        d_p = |(x, y) of receiver_xyz[j] − (x, y) of source_xyz[i]|  plan distance [m]
        A   = A_div(d) + α·d + A_gr(d_p, h_s,i, h_r,j)          (:func:`point_source_attenuation`)

    ISO 9613-2 §7.3.1 assumes flat ground (horizontal or of constant slope) between source and
    receiver. Over terrain, h_s and h_r are taken as the heights above each one's *local* ground
    (the road surface, the receiver's own ground), not above a common plane: the flat-ground
    ground term is applied with local heights, while the divergence and absorption use the true
    3-D distance between source and receiver. This is hvsumo's choice; it ignores screening by
    terrain (A_bar = 0) and the larger mean propagation height over a valley.

    Parameters
    ----------
    source_xyz : array_like
        Points on the road surface (x, y, z) [m], shape (n_src, 3), e.g. the lane centre at
        regular chainage steps.
    receiver_xyz : array_like
        Receiver positions (x, y, z) [m], shape (n_rec, 3); z is the receiver's own elevation
        (its ground plus its height).
    source_height_m : array_like
        Source height above the road surface h_s [m], scalar or shape (n_src,) (hvsumo's road
        sources use a small height such as 0.5 m; any value ≥ 0 is accepted).
    receiver_height_m : array_like
        Receiver height above its local ground h_r [m], scalar or shape (n_rec,).
    ground : float or array_like or tuple of 3, default 0.0
        G or (G_s, G_m, G_r) [-] in [0, 1]; each broadcast to (n_rec, n_src).
    temperature_c, humidity_pct, pressure_kpa : float
        Air temperature [°C], relative humidity [%] and pressure [kPa] for α.
    dtype : numpy dtype, default numpy.float32
        Type of the result. float32 (the default) halves the memory of a large table and keeps
        A to about 1e−5 dB; the computation itself is in float64.

    Returns
    -------
    numpy.ndarray
        A [dB], shape (n_rec, n_src, 8), of *dtype*. Vectorised over sources; one pass per
        receiver, so the temporary memory is that of one (n_src, 8) row.

    References
    ----------
    ISO 9613-2:1996, Eqs. (3), (4), (7), (8), (9), Table 3.
    """
    src = np.asarray(source_xyz, dtype=float)
    rec = np.asarray(receiver_xyz, dtype=float)
    for name, xyz in (("source_xyz", src), ("receiver_xyz", rec)):
        if xyz.ndim != 2 or xyz.shape[1] != 3:
            raise InputError(f"{name}: expected shape (n, 3), got {xyz.shape}")
    n_src, n_rec = len(src), len(rec)
    hs = np.broadcast_to(np.asarray(source_height_m, dtype=float), (n_src,))
    hr = np.broadcast_to(np.asarray(receiver_height_m, dtype=float), (n_rec,))
    gs, gm, gr = (np.broadcast_to(g, (n_rec, n_src)) for g in _ground_factors(ground))
    raised = src + np.stack([np.zeros(n_src), np.zeros(n_src), hs], axis=-1)
    out = np.empty((n_rec, n_src, N_BANDS), dtype=dtype)
    for j in range(n_rec):
        plan = np.hypot(rec[j, 0] - src[:, 0], rec[j, 1] - src[:, 1])
        dist = np.linalg.norm(rec[j] - raised, axis=-1)
        out[j] = point_source_attenuation(dist, plan, hs, hr[j], (gs[j], gm[j], gr[j]),
                                          temperature_c, humidity_pct, pressure_kpa)
    return out


def receiver_level(sound_power_octaves_db: ArrayLike, attenuation_db: ArrayLike) -> np.ndarray:
    """A-weighted sound pressure level at the receiver L_Ap [dB(A)] (ISO 9613-2, Eqs. 3 and 5).

    ``L_Ap = 10·lg Σ_k 10^((L_W,k − A_k + A_f,k)/10)`` over the octave bands k, with A_f the
    A-weighting (:func:`octave_a_weighting`).

    Parameters
    ----------
    sound_power_octaves_db : array_like
        Unweighted sound power per octave band L_W [dB re 1 pW], shape (..., 8), e.g. from
        :func:`third_octaves_to_octaves`.
    attenuation_db : array_like
        A per octave band [dB], shape (..., 8), broadcast with *sound_power_octaves_db* (e.g.
        L_W of shape (n_src, 8) with A of shape (n_rec, n_src, 8)).

    Returns
    -------
    numpy.ndarray
        L_Ap [dB(A) re 20 µPa], shape ``broadcast(...)`` without the band axis. Sum it
        energetically over sources with :func:`hvsumo.decibel.energetic_sum`.
    """
    lw = np.asarray(sound_power_octaves_db, dtype=float)
    a = np.asarray(attenuation_db, dtype=float)
    if lw.shape[-1:] != (N_BANDS,) or a.shape[-1:] != (N_BANDS,):
        raise InputError(f"expected {N_BANDS} octave bands on the last axis, got shapes "
                         f"{lw.shape} and {a.shape}")
    return octave_a_weighted_total(lw - a)


# --- the alternative ground method and paths over terrain, past barriers and buildings ---------

#: The ground methods of :func:`path_attenuation`.
GROUND_METHODS = ("general", "alternative")
#: Paths whose rays :func:`path_attenuation` constructs at once (bounds the temporary memory:
#: block × (obstacle edges + terrain samples) points).
_PATH_BLOCK = 512


def alternative_ground_attenuation(distance_m: ArrayLike, mean_height_m: ArrayLike
                                   ) -> np.ndarray:
    """A_gr by the alternative method, A-weighted levels over porous ground (ISO 9613-2, §7.3.2).

    ``A_gr = 4.8 − (2·h_m/d)·(17 + 300/d) ≥ 0 dB`` (Eq. 10), h_m the mean height of the
    propagation path above the ground [m] (the area between the path and the ground in the
    vertical plane divided by d, ISO 9613-2 Figure 4), d the source–receiver distance [m]. The
    same value in every band (the method is for the A-weighted level; ISO/TR 17534-3's T05 and
    T07 apply it band by band).

    Returns
    -------
    numpy.ndarray
        A_gr [dB] ≥ 0, shape ``broadcast(distance_m, mean_height_m) + (8,)``.

    References
    ----------
    ISO 9613-2:1996, §7.3.2, Eq. (10).
    """
    d = np.asarray(distance_m, float)
    hm = np.asarray(mean_height_m, float)
    a = np.maximum(4.8 - (2.0 * hm / d) * (17.0 + 300.0 / d), 0.0)
    return np.repeat(a[..., None], N_BANDS, axis=-1)


def solid_angle_index(plan_distance_m: ArrayLike, source_height_m: ArrayLike,
                      receiver_height_m: ArrayLike) -> np.ndarray:
    """D_Ω, the reflection off the ground near the source with the alternative method [dB].

    ``D_Ω = 10·lg(1 + (d_p² + (h_s − h_r)²) / (d_p² + (h_s + h_r)²))`` (ISO 9613-2, Eq. 11);
    it enters D_c (L_p = L_W + D_c − A), so :func:`path_attenuation` subtracts it from A.

    Returns
    -------
    numpy.ndarray
        D_Ω [dB], 0 … 3.01, shape ``broadcast(inputs)``.

    References
    ----------
    ISO 9613-2:1996, §7.3.2, Eq. (11).
    """
    dp = np.asarray(plan_distance_m, float)
    hs = np.asarray(source_height_m, float)
    hr = np.asarray(receiver_height_m, float)
    return 10.0 * np.log10(1.0 + (dp**2 + (hs - hr) ** 2) / (dp**2 + (hs + hr) ** 2))


def _barrier_obstacles(barriers, terrain):
    from hvsumo.screening import Obstacle

    out = []
    for i, b in enumerate(barriers):
        top = np.asarray(b, dtype=float)
        if top.ndim != 2 or top.shape[1] != 3 or len(top) < 2:
            raise InputError(f"barriers[{i}]: expected a top edge of at least 2 points "
                             f"(x, y, z_top) [m], shape (k, 3), got shape {top.shape}")
        under = terrain.height(top[:, 0], top[:, 1]) if terrain is not None else 0.0
        if np.any(top[:, 2] < under):
            raise InputError(f"barriers[{i}]: its top edge lies below the ground under it "
                             f"(a negative height)")
        out.append(Obstacle(top[:, :2].copy(), top[:, 2].copy(), closed=False))
    return out


def _self_intersects(xy: np.ndarray) -> bool:
    """Whether two non-adjacent edges of the closed polygon *xy* (k, 2) cross or touch."""
    k = len(xy)
    a, b = xy, np.roll(xy, -1, axis=0)

    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - \
            (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])

    a1, b1, a2, b2 = a[:, None], b[:, None], a[None, :], b[None, :]
    hit = ((cross(a1, b1, a2) * cross(a1, b1, b2) <= 0)
           & (cross(a2, b2, a1) * cross(a2, b2, b1) <= 0))
    i, j = np.triu_indices(k, 2)
    adjacent = (j - i == k - 1)
    return bool(np.any(hit[i, j] & ~adjacent))


def _building_obstacles(buildings, terrain):
    from hvsumo.ground_areas import polygon_pair
    from hvsumo.screening import Obstacle

    out = []
    for i, item in enumerate(buildings):
        xy, height = polygon_pair(item, f"buildings[{i}]", "footprint", "height")
        if _self_intersects(xy):
            raise InputError(f"buildings[{i}]: its footprint intersects itself; expected a "
                             f"simple polygon")
        if not height > 0:
            raise InputError(f"buildings[{i}]: expected a height > 0 m, got {height!r}")
        ground = float(np.mean(terrain.height(xy[:, 0], xy[:, 1]))) if terrain is not None else 0
        out.append(Obstacle(xy.copy(), np.full(len(xy), ground + height), closed=True))
    return out


def path_attenuation(source_xyz: ArrayLike, receiver_xyz: ArrayLike, *, ground=0.0,
                     ground_areas=(), barriers=(), buildings=(), terrain=None,
                     ground_method: str = "general", temperature_c: float = 10.0,
                     humidity_pct: float = 70.0) -> np.ndarray:
    """Attenuation A per octave band of point-to-point paths with ground, screens and terrain.

    ISO 9613-2:1996 (Eq. 4): ``A = A_div + A_atm + A_gr + A_bar`` (− D_Ω with the alternative
    ground method), so ``L_p = L_W − A`` for an omnidirectional point source of sound power
    L_W. Path i runs from ``source_xyz[i]`` to ``receiver_xyz[i]`` (both absolute, broadcast):

    * A_div = 20·lg(d) + 11 and A_atm = α·d (ISO 9613-1, at 1 atm) with d the 3-D distance;
    * A_gr, ``ground_method="general"`` (§7.3.1, :func:`ground_attenuation`): the source and
      receiver regions and q from the plan distance d_p; h_s, h_r the heights of source and
      receiver above the ground under each (over terrain too, as ISO/TR 17534-3's T06 takes
      them: heights above a least-squares mean plane, 3.83 m and 6.17 m there, would miss the
      TR's levels, which follow 1 m and 4 m); G_s, G_m, G_r from *ground*, or where
      *ground_areas* cover the path from the fractions of each region they cover
      (:func:`hvsumo.ground_areas.region_ground_factors`);
    * A_gr, ``ground_method="alternative"`` (§7.3.2, :func:`alternative_ground_attenuation`):
      h_m the area between the path and the ground profile over d (ISO/TR 17534-3, T07:
      4.99 m), with D_Ω (Eq. 11, :func:`solid_angle_index`) taken off A; *ground* and
      *ground_areas* do not enter (the method is for porous ground);
    * A_bar (§7.4, :mod:`hvsumo.screening`): the path over the top of barriers, buildings and
      terrain ridges (one rubber band in the vertical plane), and where no terrain screens the
      paths around the vertical edges of barriers and buildings; the choices of
      ISO/TR 17534-3:2015 clause 5 are listed in :mod:`hvsumo.screening`.

    Reflections (§7.5) are not modelled; a lateral path is supported only by obstacle edges
    where its plane runs above the terrain, but its straight legs between them are not checked
    against the terrain. The path over the top is constructed for blocks of paths at once
    (:func:`hvsumo.screening.top_paths`, the paths sorted by length so that their terrain
    profiles are of similar size); the lateral paths and the ground areas' G one path at a
    time, the lateral ones only where an obstacle blocks; the acoustics is vectorised over
    paths and bands.

    Parameters
    ----------
    source_xyz, receiver_xyz : array_like
        Absolute positions (x, y, z) [m], shapes (…, 3), broadcast against each other; over
        flat ground (``terrain=None``) the ground is at z = 0, so z is the height above it.
    ground : float or array_like or tuple of 3, default 0.0
        G or (G_s, G_m, G_r) [-] in [0, 1], broadcast over the paths (as
        :func:`ground_attenuation`); with *ground_areas* one G, the ground outside the areas.
    ground_areas : sequence of (polygon (k, 2), G), default ()
        Areas with their own G (the last listed wins where they overlap).
    barriers : sequence of array_like, default ()
        Thin screens, each the polyline of its top edge, (k, 3) absolute (x, y, z_top) [m],
        k ≥ 2, not below the ground.
    buildings : sequence of (footprint (k, 2), height), default ()
        Flat-roofed blocks: footprint polygon [m] and height above the ground under it [m]
        (over terrain, the mean ground height at the footprint's corners).
    terrain : hvsumo.terrain.Terrain or None, default None
        The ground heights; None for flat ground at z = 0.
    ground_method : {"general", "alternative"}, default "general"
        §7.3.1 per octave band, or §7.3.2.
    temperature_c : float, default 10.0
        Air temperature [°C] for α.
    humidity_pct : float, default 70.0
        Relative humidity [%] for α.

    Returns
    -------
    numpy.ndarray
        A [dB], shape ``broadcast(source_xyz, receiver_xyz)[:-1] + (8,)``, octaves 63 Hz–8 kHz.

    Raises
    ------
    InputError
        A source or receiver below the ground or inside a building, a barrier with fewer than
        two points or below the ground, a building footprint with fewer than three points or
        that intersects itself, a building height ≤ 0, G outside [0, 1], an unknown method.

    References
    ----------
    ISO 9613-2:1996, Eqs. (4), (7)–(18); ISO 9613-1:1993; ISO/TR 17534-3:2015, clause 5.
    """
    from hvsumo.ground_areas import check_ground_areas, inside_polygon, region_ground_factors
    from hvsumo.screening import (
        Edges,
        combined_barrier_attenuation,
        diffraction_attenuation,
        lateral_paths,
        lateral_paths_many,
        top_paths,
        vertical_sections,
    )

    if ground_method not in GROUND_METHODS:
        raise InputError(f"ground_method: expected one of {GROUND_METHODS}, got "
                         f"{ground_method!r}")
    src, rec = np.broadcast_arrays(np.asarray(source_xyz, float), np.asarray(receiver_xyz, float))
    if src.shape[-1:] != (3,):
        raise InputError(f"source_xyz, receiver_xyz: expected shape (…, 3), got {src.shape}")
    shape = src.shape[:-1]
    src, rec = src.reshape(-1, 3), rec.reshape(-1, 3)
    n = len(src)
    areas = check_ground_areas(ground_areas)
    if areas and isinstance(ground, tuple):
        raise InputError("ground: with ground_areas give one G (the ground outside them), "
                         "not (G_s, G_m, G_r)")
    factors = [np.broadcast_to(g, shape).reshape(-1) for g in _ground_factors(ground)]
    obstacles = _barrier_obstacles(barriers, terrain) + _building_obstacles(buildings, terrain)
    edges = Edges.of(obstacles)

    if terrain is not None:
        g_src = terrain.height(src[:, 0], src[:, 1])
        g_rec = terrain.height(rec[:, 0], rec[:, 1])
    else:
        g_src = g_rec = np.zeros(n)
    hs, hr = src[:, 2] - g_src, rec[:, 2] - g_rec
    for name, h in (("source", hs), ("receiver", hr)):
        if np.any(h < -1e-6):
            raise InputError(f"{name}_xyz: a {name} lies below the ground "
                             f"({np.min(h):.3g} m above it)")
    hs, hr = np.maximum(hs, 0.0), np.maximum(hr, 0.0)
    for k, o in enumerate(o for o in obstacles if o.closed):
        for name, pts in (("source", src), ("receiver", rec)):
            inside = inside_polygon(pts[:, :2], o.xy) & (pts[:, 2] < o.top[0])
            if inside.any():
                raise InputError(f"{name}_xyz: a {name} lies inside building {k} (below its "
                                 f"roof)")
    dp = np.hypot(rec[:, 0] - src[:, 0], rec[:, 1] - src[:, 1])
    d = np.linalg.norm(rec - src, axis=-1)

    gs, gm, gr = (f.astype(float).copy() for f in factors)
    mean_height = (hs + hr) / 2.0 * dp / np.where(d > 0, d, 1.0)
    top = np.zeros((n, 4))  # z, d_ss, d_sr, e
    has_top = np.zeros(n, bool)
    lat = np.zeros((n, 2, 4))
    has_lat = np.zeros((n, 2), bool)
    for i in range(n if areas else 0):  # the ground areas each path crosses
        gs[i], gm[i], gr[i] = region_ground_factors(src[i], rec[i], hs[i], hr[i], areas, gs[i])
    ground_height = terrain.height if terrain is not None else None
    terrain_id = edges.count  # the owner of the terrain's points
    by_length = np.argsort(dp, kind="stable")  # blocks of paths of similar length
    for block in range(0, n if edges.count or terrain is not None else 0, _PATH_BLOCK):
        at = by_length[block:block + _PATH_BLOCK]
        ss, sz, hit = vertical_sections(src[at], rec[at], edges)
        owner = np.where(hit, edges.owner[None, :], -1)
        if terrain is not None:
            ps, pz = terrain.profiles(src[at, :2], rec[at, :2])
            ray = src[at, 2:3] + (rec[at, 2] - src[at, 2])[:, None] * ps / np.maximum(
                dp[at], 1e-12)[:, None]
            mean_height[at] = np.trapezoid(ray - pz, ps, axis=1) / np.maximum(d[at], 1e-12)
            ss, sz = np.concatenate([ss, ps], axis=1), np.concatenate([sz, pz], axis=1)
            owner = np.concatenate([owner, np.full(ps.shape, terrain_id)], axis=1)
        paths = top_paths(dp[at], src[at, 2], rec[at, 2], ss, sz, owner, terrain_id + 1)
        has_top[at] = paths.exists
        top[at] = np.stack([paths.z, paths.d_ss, paths.d_sr, paths.e], axis=-1)
        # the paths around the ends, where obstacles block and no terrain screens (TR 17534-3)
        blocking = paths.used[:, :edges.count] & ~paths.used[:, terrain_id:]
        blocked = np.flatnonzero(paths.exists & blocking.any(axis=1))
        if not len(blocked):
            continue
        i = at[blocked]
        left, right, joined = lateral_paths_many(src[i], rec[i], edges, blocking[blocked],
                                                ground_height)
        for side, p in enumerate((left, right)):
            has_lat[i, side] = p.exists
            lat[i, side] = np.stack([p.z, p.d_ss, p.d_sr, p.e], axis=-1)
        for k in np.flatnonzero(joined):  # another obstacle may join the band: path by path
            used = np.flatnonzero(blocking[blocked[k]])
            for side, p in enumerate(lateral_paths(src[i[k]], rec[i[k]], edges, used,
                                                   ground_height)):
                has_lat[i[k], side] = p is not None
                lat[i[k], side] = (p.z, p.d_ss, p.d_sr, p.e) if p is not None else 0.0

    alpha = atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ, temperature_c, humidity_pct)
    a = divergence(d)[:, None] + alpha * d[:, None]
    if ground_method == "general":
        for name, g in (("G_s", gs), ("G_m", gm), ("G_r", gr)):
            if np.any(~((g >= 0) & (g <= 1))):
                raise InputError(f"ground: {name} must lie in [0, 1], got {g!r}")
        a_gr = ground_attenuation(dp, hs, hr, (gs, gm, gr))
        a_extra = 0.0
    else:
        a_gr = alternative_ground_attenuation(d, mean_height)
        a_extra = -solid_angle_index(dp, hs, hr)[:, None]
    a_bar = np.zeros((n, N_BANDS))
    if has_top.any():
        dz_top = diffraction_attenuation(top[:, 0], top[:, 1], top[:, 2], d, top[:, 3])
        dz_lat = diffraction_attenuation(lat[..., 0], lat[..., 1], lat[..., 2], d[:, None],
                                         lat[..., 3], lateral=True)
        a_bar = combined_barrier_attenuation(dz_top, has_top, dz_lat, has_lat, a_gr)
    return (a + a_gr + a_extra + a_bar).reshape(shape + (N_BANDS,))
