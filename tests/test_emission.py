"""Emission models against the paper and the reference values computed from the Nord2000 tables."""

import numpy as np
import pytest

from hvsumo.dynamics import crawl_speed
from hvsumo.emission import (
    a_weighted_total,
    band_frequencies,
    engine_noise_level,
    engine_noise_spectrum,
    propulsion_noise_level,
    propulsion_noise_spectrum,
    rolling_noise_level,
    rolling_noise_spectrum,
)

KMH = 1 / 3.6


def test_bands_are_the_27_third_octaves():
    f = band_frequencies()
    assert len(f) == 27 and f[0] == 25 and f[-1] == 10000


def test_rolling_9_axles_at_70_kmh():
    # shared/reference README: Nord2000 cat 3 + Nordic correction + 10·lg(9/4) = 110.9 dB(A)
    # (the paper's Fig. 1 shows 111.6 with its final coefficient set)
    assert rolling_noise_level(70 * KMH, 9) == pytest.approx(110.9, abs=0.2)


def test_rolling_drops_10_dB_from_70_to_35_kmh():
    # paper Sec. 2: "Below 35 km/h ... engine noise is shown to be 10 dB higher"; reference: 100.7
    drop = rolling_noise_level(70 * KMH, 9) - rolling_noise_level(35 * KMH, 9)
    assert drop >= 10.0
    assert rolling_noise_level(35 * KMH, 9) == pytest.approx(100.7, abs=0.2)


def test_engine_is_tnm_full_throttle_constant():
    # TNM C = 80 dB(A) at 15.24 m → 80 + 10·lg(2π·15.24²) = 111.64 dB(A); paper Eq. (2): 111.6
    assert engine_noise_level() == pytest.approx(111.64, abs=0.01)
    assert a_weighted_total(engine_noise_spectrum()) == pytest.approx(engine_noise_level())


def test_crossover_near_70_kmh():
    # paper: "At 70 km/h, rolling noise is equal to engine noise" (its coefficients); with the
    # tables shipped here the reference README computes 73.3 km/h for the rounded 111.6 dB(A)
    v = np.linspace(50, 100, 5001) * KMH
    crossing = v[np.argmin(np.abs(rolling_noise_level(v, 9) - 111.6))] / KMH
    assert crossing == pytest.approx(73.3, abs=0.1)


def test_engine_15_dB_above_rolling_at_8pct_crawl(bdouble):
    # paper Sec. 4: on 8 % at 22.5 km/h "engine noise ... more than 15 dB above rolling noise"
    v = crawl_speed(bdouble, 0.08)
    assert engine_noise_level() - rolling_noise_level(v, 9) > 15.0


def test_axle_term_is_3_dB_per_doubling():
    # paper Eq. (1): 10·lg(N/4); every band shifts by the same amount
    diff = rolling_noise_spectrum(20.0, 8) - rolling_noise_spectrum(20.0, 4)
    assert np.allclose(diff, 10 * np.log10(2))


def test_rolling_increases_monotonically_with_speed():
    levels = rolling_noise_level(np.linspace(5, 30, 50), 9)
    assert np.all(np.diff(levels) > 0)


def test_vectorised_shapes_and_light_vehicles():
    v = np.array([[10.0, 20.0], [25.0, 30.0]])
    assert rolling_noise_spectrum(v, 9).shape == (2, 2, 27)
    assert rolling_noise_level(v, category=1).shape == (2, 2)
    # a car (category 1) is quieter than a 9-axle truck at the same speed
    assert np.all(rolling_noise_level(v, category=1) < rolling_noise_level(v, 9))
    assert np.all(propulsion_noise_level(v, category=1) < propulsion_noise_level(v, category=3))


def test_zero_speed_is_finite():
    assert np.isfinite(rolling_noise_level(0.0, 9))


def test_vehicle_levels_engine_between_part_load_and_full_throttle():
    from hvsumo.emission import vehicle_levels

    v = np.full(3, 60 * KMH)
    heavy = np.array([True, True, False])
    e = vehicle_levels(v, heavy, 9, np.array([1.0, 0.0, 1.0]), bands=True)
    rolling, engine, total, bands = e.rolling_dBA, e.engine_dBA, e.total_dBA, e.bands
    assert engine[0] == pytest.approx(engine_noise_level())  # load 1: TNM full throttle
    assert engine[1] == pytest.approx(propulsion_noise_level(v[1], 3))  # load 0: Nord2000
    assert engine[2] == pytest.approx(propulsion_noise_level(v[2], 1))  # a car ignores load
    assert rolling[0] == pytest.approx(rolling_noise_level(v[0], 9))
    assert np.allclose(total, 10 * np.log10(10 ** (rolling / 10) + 10 ** (engine / 10)))
    assert np.allclose(a_weighted_total(bands), total)  # the spectra sum to the totals
    half = vehicle_levels(v[:1], heavy[:1], 9, 0.5).engine_dBA[0]
    assert engine[1] < half < engine[0]


def test_a_weighting_matches_the_iec_61672_formula():
    # IEC 61672-1 Eq. (E.6): A(f) = 20·lg(12194² f⁴ / ((f² + 20.6²) √((f² + 107.7²)(f² + 737.9²))
    # (f² + 12194²))) + 2.00 dB, at the exact base-10 band centre frequencies; table to 0.1 dB
    from hvsumo.emission import a_weighting

    f = 1000.0 * 10 ** (np.arange(-16, 11) / 10)
    f2 = f * f
    ra = 12194**2 * f2**2 / ((f2 + 20.6**2) * np.sqrt((f2 + 107.7**2) * (f2 + 737.9**2))
                             * (f2 + 12194**2))
    assert np.allclose(a_weighting(), 20 * np.log10(ra) + 2.0, atol=0.1)
    assert a_weighting()[band_frequencies() == 1000] == 0.0


def test_levels_are_the_a_weighted_sums_of_the_spectra():
    # rolling_noise_level and propulsion_noise_level group the bands by slope (no spectrum):
    # the same sum Σ 10^((L_i + A_i)/10), so equal to the spectra's A-weighted totals
    v = np.linspace(0.5, 40.0, 2001)
    for axles in (2, 9, 14):
        np.testing.assert_allclose(rolling_noise_level(v, axles),
                                   a_weighted_total(rolling_noise_spectrum(v, axles)), atol=1e-10)
    for category in (1, 3):
        np.testing.assert_allclose(
            rolling_noise_level(v, category=category),
            a_weighted_total(rolling_noise_spectrum(v, category=category)), atol=1e-10)
        np.testing.assert_allclose(
            propulsion_noise_level(v, category),
            a_weighted_total(propulsion_noise_spectrum(v, category)), atol=1e-10)


def test_octave_sound_power_is_the_octaves_of_the_third_octave_bands():
    # octave_sound_power is vehicle_levels' spectrum taken to octaves (each octave its thirds'
    # A-weighted power weighted back at its centre, octaves.third_octaves_to_octaves), rolling
    # and engine apart: full throttle, part load, a light vehicle, a loud engine brake, a crawl
    # at 1 m/s
    from hvsumo.decibel import to_level
    from hvsumo.emission import octave_sound_power, vehicle_levels
    from hvsumo.octaves import third_octaves_to_octaves

    v = np.array([5.0, 10.0, 20.0, 25.0, 1.0])
    heavy = np.array([True, True, False, True, True])
    axles, load = np.array([9, 6, 4, 3, 9.0]), np.array([1.0, 0.3, 0.0, 0.0, 0.5])
    brake = np.array([0, 0, 0, 10.0, 0])
    rolling, engine = octave_sound_power(v, heavy, axles, load, brake)
    bands = vehicle_levels(v, heavy, axles, load, True, brake).bands
    np.testing.assert_allclose(to_level(rolling + engine), third_octaves_to_octaves(bands),
                               atol=1e-9)
    # and the engine part alone: at full throttle TNM's 111.64 dB(A) (less the 25–40 Hz bands,
    # < 0.05 dB: octaves.py)
    from hvsumo.octaves import octave_a_weighted_total
    assert octave_a_weighted_total(to_level(engine[0])) == pytest.approx(111.64, abs=0.05)


def test_levels_with_octaves_are_the_levels_and_the_octave_powers():
    # issue 9: the passes with receivers take the levels and the octave powers from one call
    # (vehicle_levels(octaves=True), the band sums shared): the same levels as without octaves
    # and as the per-part functions (paper Eqs. 1, 2), the same powers as octave_sound_power
    from hvsumo.emission import engine_noise_level, octave_sound_power, vehicle_levels

    rng = np.random.default_rng(9)
    n = 2000
    v = rng.uniform(0.0, 35.0, n)
    heavy = rng.random(n) < 0.4
    axles = rng.choice([3.0, 6.0, 9.0, 11.0], n)
    load = rng.uniform(0.0, 1.0, n)
    load[::7] = 1.0
    brake = np.where(rng.random(n) < 0.1, 10.0, 0.0)
    with_octaves = vehicle_levels(v, heavy, axles, load, False, brake, octaves=True)
    without = vehicle_levels(v, heavy, axles, load, False, brake)
    for part in ("rolling_dBA", "engine_dBA", "total_dBA"):
        np.testing.assert_allclose(getattr(with_octaves, part), getattr(without, part), rtol=0,
                                   atol=1e-12)
    assert with_octaves.bands is None and without.bands is None
    assert without.rolling_w is None and without.engine_w is None  # octaves only when asked
    rolling = np.where(heavy, rolling_noise_level(v, axles, 3), rolling_noise_level(v, category=1))
    np.testing.assert_allclose(with_octaves.rolling_dBA, rolling, rtol=0, atol=1e-12)
    full = heavy & (load == 1.0) & (brake == 0)
    assert (with_octaves.engine_dBA[full] == engine_noise_level()).all()  # exactly TNM's level
    for a, b in zip((with_octaves.rolling_w, with_octaves.engine_w),
                    octave_sound_power(v, heavy, axles, load, brake), strict=True):
        np.testing.assert_array_equal(a, b)
