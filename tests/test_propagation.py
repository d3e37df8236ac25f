"""ISO 9613-2 point-source propagation against the standard's tables and hand-worked formulas."""

import numpy as np
import pytest

from hvsumo.decibel import energetic_sum
from hvsumo.emission import a_weighted_total, band_frequencies, engine_noise_spectrum
from hvsumo.errors import InputError
from hvsumo.propagation import (
    EXACT_OCTAVE_BANDS_HZ,
    OCTAVE_BANDS_HZ,
    atmospheric_absorption,
    attenuation_matrix,
    divergence,
    ground_attenuation,
    octave_a_weighting,
    point_source_attenuation,
    receiver_level,
    third_octaves_to_octaves,
)

# ISO 9613-2:1996 Table 2, α [dB/km] at 63 … 8000 Hz, 101.325 kPa. The 10 °C, 20 °C and 15 °C 80 %
# rows are in the shared reference notes; all six rows are transcribed identically by several
# independent public implementations (the standard's own text was not read).
ISO_9613_2_TABLE_2 = {
    (10.0, 70.0): [0.1, 0.4, 1.0, 1.9, 3.7, 9.7, 32.8, 117.0],
    (20.0, 70.0): [0.1, 0.3, 1.1, 2.8, 5.0, 9.0, 22.9, 76.6],
    (30.0, 70.0): [0.1, 0.3, 1.0, 3.1, 7.4, 12.7, 23.1, 59.3],
    (15.0, 20.0): [0.3, 0.6, 1.2, 2.7, 8.2, 28.2, 88.8, 202.0],
    (15.0, 50.0): [0.1, 0.5, 1.2, 2.2, 4.2, 10.8, 36.2, 129.0],
    (15.0, 80.0): [0.1, 0.3, 1.1, 2.4, 4.1, 8.3, 23.7, 82.8],
}


@pytest.mark.parametrize(("temperature_c", "humidity_pct"), list(ISO_9613_2_TABLE_2))
def test_air_absorption_reproduces_iso_9613_2_table_2(temperature_c, humidity_pct):
    # Table 2 prints one decimal below 100 dB/km and three significant figures above, so the
    # formula must lie within half a last digit: ±0.05 and ±0.5 dB/km. One exception: 15 °C,
    # 80 %, 1 kHz computes 4.151 dB/km (4.2 rounded, the table prints 4.1; 1 kHz is exact, so
    # no choice of frequency changes it): allowed one last digit, ±0.1.
    table = np.array(ISO_9613_2_TABLE_2[temperature_c, humidity_pct])
    alpha_km = 1000 * atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ, temperature_c, humidity_pct)
    tolerance = np.where(table >= 100, 0.5, 0.05)
    if (temperature_c, humidity_pct) == (15.0, 80.0):
        tolerance[4] = 0.1
    assert np.all(np.abs(alpha_km - table) <= tolerance), alpha_km


def test_table_2_needs_the_exact_mid_band_frequencies():
    # at the nominal 8000 Hz, 10 °C 70 % gives 118.4 dB/km (table 117); at 1000·10^0.9 = 7943 Hz
    # 116.9 dB/km
    assert 1000 * atmospheric_absorption(8000.0) == pytest.approx(118.4, abs=0.05)
    assert 1000 * atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ[-1]) == pytest.approx(117, abs=0.5)
    assert np.allclose(EXACT_OCTAVE_BANDS_HZ / OCTAVE_BANDS_HZ, 1, atol=0.01)


def test_air_absorption_broadcasts_over_conditions():
    alpha = atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ, np.array([10.0, 20.0])[:, None], 70.0)
    assert alpha.shape == (2, 8)
    assert alpha[1, -1] * 1000 == pytest.approx(76.6, abs=0.05)  # Table 2, 20 °C 70 %, 8 kHz


def test_ground_term_matches_table_3_by_hand():
    # h_s = 0.5 m, h_r = 1.5 m, d_p = 100 m. ISO 9613-2 Table 3:
    # 1 − e^(−100/50) = 0.864665, 1 − e^(−2.8e−6·100²) = 0.027612, q = 1 − 30·2/100 = 0.4
    # h = 0.5: e^(−0.12·4.5²) = 0.088037, e^(−0.09·0.25) = 0.977751, e^(−0.46·0.25) = 0.891366,
    #          e^(−0.9·0.25) = 0.798516
    #   a′ = 1.5 + 3.0·0.088037·0.864665 + 5.7·0.977751·0.027612 = 1.88225
    #   b′ = 1.5 + 8.6·0.977751·0.864665 = 8.77067,  c′ = 1.5 + 14·0.891366·0.864665 = 12.29026
    #   d′ = 1.5 + 5·0.798516·0.864665 = 4.95224
    # h = 1.5: e^(−0.12·3.5²) = 0.229925, e^(−0.09·2.25) = 0.816686, e^(−0.46·2.25) = 0.355226,
    #          e^(−0.9·2.25) = 0.131994
    #   a′ = 1.5 + 3.0·0.229925·0.864665 + 5.7·0.816686·0.027612 = 2.22496
    #   b′ = 1.5 + 8.6·0.816686·0.864665 = 7.57298,  c′ = 1.5 + 14·0.355226·0.864665 = 5.80012
    #   d′ = 1.5 + 5·0.131994·0.864665 = 2.07065
    # G = 1: A_s + A_r = −3 + a′(0.5) + a′(1.5) etc., above 1 kHz −1.5·0 twice; A_m = −3·0.4 = −1.2
    # at 63 Hz, −1.2·(1 − 1) = 0 above:
    #   63: −1.5 − 1.5 − 1.2 = −4.2;   125: −3 + 1.88225 + 2.22496 = 1.10721
    #   250: −3 + 8.77067 + 7.57298 = 13.34365;  500: −3 + 12.29026 + 5.80012 = 15.09038
    #   1k: −3 + 4.95224 + 2.07065 = 4.02289;  2k–8k: 0
    expected_1 = [-4.2, 1.10721, 13.34365, 15.09038, 4.02289, 0.0, 0.0, 0.0]
    assert ground_attenuation(100.0, 0.5, 1.5, 1.0) == pytest.approx(expected_1, abs=1e-4)
    # G = 0.5: A_s + A_r = −3 + 0.5·(x′(0.5) + x′(1.5)); above 1 kHz 2·(−0.75);
    # A_m = −1.2 at 63 Hz, −1.2·0.5 = −0.6 above:
    #   63: −4.2;  125: −3 + 0.5·4.10721 − 0.6 = −1.54640;  250: −3 + 0.5·16.34365 − 0.6 = 4.57183
    #   500: −3 + 0.5·18.09038 − 0.6 = 5.44519;  1k: −3 + 0.5·7.02289 − 0.6 = −0.08856
    #   2k–8k: −1.5 − 0.6 = −2.1
    expected_half = [-4.2, -1.54640, 4.57183, 5.44519, -0.08856, -2.1, -2.1, -2.1]
    assert ground_attenuation(100.0, 0.5, 1.5, 0.5) == pytest.approx(expected_half, abs=1e-4)
    # (G_s, G_m, G_r) = (0, 1, 0.5): A_s = −1.5 in every band, A_m = [−1.2, 0 …],
    # A_r = −1.5 + 0.5·x′(1.5), −1.5·0.5 = −0.75 above 1 kHz:
    #   63: −1.5 − 1.5 − 1.2 = −4.2;  125: −3 + 0.5·2.22496 = −1.88752
    #   250: −3 + 0.5·7.57298 = 0.78649;  500: −3 + 0.5·5.80012 = −0.09994
    #   1k: −3 + 0.5·2.07065 = −1.96468;  2k–8k: −1.5 − 0.75 = −2.25
    expected_mixed = [-4.2, -1.88752, 0.78649, -0.09994, -1.96468, -2.25, -2.25, -2.25]
    assert ground_attenuation(100.0, 0.5, 1.5, (0.0, 1.0, 0.5)) == pytest.approx(
        expected_mixed, abs=1e-4)


def test_hard_ground_is_minus_3_minus_3q_in_every_band():
    # Table 3 with G = 0: A_s = A_r = −1.5, A_m = −3q in every band
    hs, hr = 0.5, np.array([1.5, 4.0, 10.0])
    dp = np.array([[20.0], [60.0], [100.0], [400.0], [2000.0]])
    reach = 30 * (hs + hr)  # 60, 135, 315 m
    q = np.where(dp > reach, 1 - reach / dp, 0.0)  # e.g. d_p = 100, h_r = 1.5: q = 0.4 → −4.2
    got = ground_attenuation(dp, hs, hr, 0.0)
    assert got.shape == (5, 3, 8)
    np.testing.assert_allclose(got, np.broadcast_to((-3 - 3 * q)[..., None], got.shape))
    # d_p ≤ 30(h_s + h_r): no middle region, exactly −3 dB (d_p = 20 m and the 60 m boundary)
    assert np.all(got[:2, 0] == -3.0)
    assert got[2, 0] == pytest.approx(np.full(8, -4.2))


def test_divergence_is_6_dB_per_doubling():
    # ISO 9613-2 Eq. (7): 20·lg(2) = 6.0206 dB per doubling; 20·lg(1) + 11 = 11 dB at 1 m
    d = 15.24 * 2.0 ** np.arange(6)
    assert np.diff(divergence(d)) == pytest.approx(np.full(5, 6.0206), abs=1e-4)
    assert divergence(1.0) == pytest.approx(11.0)
    with pytest.raises(InputError):
        divergence([10.0, 0.0])


def test_octave_a_weighting_and_bands():
    # IEC 61672-1 Table 2 at 63 … 8000 Hz, the octave centres among the third-octave weights
    assert octave_a_weighting() == pytest.approx([-26.2, -16.1, -8.6, -3.2, 0.0, 1.2, 1.0, -1.1])
    assert list(OCTAVE_BANDS_HZ) == [63, 125, 250, 500, 1000, 2000, 4000, 8000]
    assert list(band_frequencies()[4::3]) == list(OCTAVE_BANDS_HZ)


def test_third_octaves_to_octaves():
    # 50/63/80 Hz at 90 dB each, A-weighted −30.2/−26.2/−22.5 dB (IEC 61672-1), weighted back
    # at the 63 Hz octave's −26.2 dB: 10·lg(10^−0.4 + 1 + 10^0.37) + 90 = 94.98 dB; the 25-40 Hz
    # bands (−44.7/−39.4/−34.6 dB) count in the 63 Hz octave too
    levels = np.full(27, 90.0)
    expected_63 = 90 + 10 * np.log10(sum(10 ** ((a + 26.2) / 10) for a in
                                         (-44.7, -39.4, -34.6, -30.2, -26.2, -22.5)))
    assert third_octaves_to_octaves(levels)[0] == pytest.approx(expected_63, abs=1e-9)
    # 1 kHz octave: 800/1000/1250 Hz at −0.8/0/+0.6 dB against 0 dB at its centre
    expected_1k = 90 + 10 * np.log10(10 ** -0.08 + 1 + 10 ** 0.06)
    assert third_octaves_to_octaves(levels)[4] == pytest.approx(expected_1k, abs=1e-9)
    assert third_octaves_to_octaves(np.zeros((4, 2, 27))).shape == (4, 2, 8)
    with pytest.raises(InputError):
        third_octaves_to_octaves(np.zeros(24))


def test_octaves_keep_the_a_weighted_total():
    # the octaves weighted with the octave A-weights give the third-octave spectrum's L_WA
    # exactly (engine spectrum: 111.64 dB(A), the paper's Eq. 2; and random spectra)
    spectrum = engine_noise_spectrum()
    octave_total = energetic_sum(third_octaves_to_octaves(spectrum) + octave_a_weighting())
    assert octave_total == pytest.approx(a_weighted_total(spectrum), abs=1e-9)
    random = np.random.default_rng(3).uniform(40, 110, (50, 27))
    np.testing.assert_allclose(
        energetic_sum(third_octaves_to_octaves(random) + octave_a_weighting(), axis=-1),
        a_weighted_total(random), atol=1e-9)


def test_tnm_reference_level_is_recovered_over_hard_ground():
    # the paper's Eq. (2) inverted: L_WA = 80 + 10·lg(2π·15.24²) = 111.64 dB(A). ISO 9613-2 with
    # h_s = h_r = 1.5 m, d = d_p = 15.24 m, G = 0: A_div = 20·lg(15.24) + 11 = 34.66 dB,
    # A_gr = −3 dB (q = 0 as 15.24 ≤ 30·3 = 90 m), A_atm = α·15.24 m ≤ 1.8 dB at 8 kHz, ≈ 0.1 dB
    # A-weighted; so L_Ap ≈ 111.64 − 34.66 + 3 − 0.1 = 79.88 dB(A) (10·lg 2π = 7.98 vs 11 − 3 = 8)
    lw = third_octaves_to_octaves(engine_noise_spectrum())
    a = point_source_attenuation(15.24, 15.24, 1.5, 1.5, ground=0.0)
    assert receiver_level(lw, a) == pytest.approx(80.0, abs=0.5)


def test_point_source_attenuation_is_the_sum_of_its_terms():
    # Eq. (4): A = A_div + α·d + A_gr, here at 200 m, d_p = 199.9 m, 20 °C 70 %, G = 1
    a = point_source_attenuation(200.0, 199.9, 0.5, 4.0, 1.0, 20.0, 70.0)
    expected = (divergence(200.0) + 200 * atmospheric_absorption(EXACT_OCTAVE_BANDS_HZ, 20, 70)
                + ground_attenuation(199.9, 0.5, 4.0, 1.0))
    assert a == pytest.approx(expected)
    # 8 kHz: 57.02 + 0.2·76.6 + 0 = 72.34 dB (Table 2: 76.6 dB/km)
    assert a[-1] == pytest.approx(20 * np.log10(200) + 11 + 0.2 * 76.6, abs=0.02)


def test_attenuation_matrix_matches_pair_by_pair():
    rng = np.random.default_rng(1)
    n_src, n_rec = 7, 4
    chainage = np.arange(n_src) * 10.0
    src = np.stack([chainage, np.zeros(n_src), 100 - 0.08 * chainage], axis=-1)  # 8 % descent
    rec_height = np.array([1.5, 4.0, 1.5, 12.0])
    rec = np.column_stack([rng.uniform(-50, 100, n_rec), rng.uniform(10, 300, n_rec),
                           rng.uniform(50, 150, n_rec) + rec_height])
    hs = np.linspace(0.3, 1.0, n_src)
    ground = (0.0, 0.7, np.array([[0.0], [1.0], [0.5], [1.0]]))  # G_r per receiver
    got = attenuation_matrix(src, rec, hs, rec_height, ground, 15.0, 80.0)
    assert got.shape == (n_rec, n_src, 8) and got.dtype == np.float32
    exact = attenuation_matrix(src, rec, hs, rec_height, ground, 15.0, 80.0, dtype=np.float64)
    assert exact.dtype == np.float64
    np.testing.assert_allclose(got, exact, atol=1e-4)
    for j in range(n_rec):
        for i in range(n_src):
            top = src[i] + [0, 0, hs[i]]
            d = np.linalg.norm(rec[j] - top)
            dp = np.hypot(*(rec[j, :2] - src[i, :2]))
            pair = point_source_attenuation(d, dp, hs[i], rec_height[j],
                                            (0.0, 0.7, ground[2][j, 0]), 15.0, 80.0)
            np.testing.assert_allclose(exact[j, i], pair, rtol=0, atol=1e-9)


@pytest.mark.parametrize("g", [0.0, 0.5, 1.0, (0.0, 1.0, 1.0)])
def test_farther_receivers_never_get_louder(g):
    # a straight road of sources 0.5 m high along x, receivers 1.5 m high on the perpendicular
    # line x = 0 from 5 m to 1 km: per source and in total the A-weighted level (engine spectrum)
    # must not increase with distance
    xs = np.arange(-500.0, 501.0, 20.0)
    src = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    y = np.geomspace(5.0, 1000.0, 60)
    rec = np.column_stack([np.zeros_like(y), y, np.full_like(y, 1.5)])
    lw = third_octaves_to_octaves(engine_noise_spectrum())
    lap = receiver_level(lw, attenuation_matrix(src, rec, 0.5, 1.5, g))  # (n_rec, n_src)
    assert np.all(np.diff(lap, axis=0) <= 1e-9)
    assert np.all(np.diff(energetic_sum(lap, axis=1)) < 0)


def test_bad_ground_and_geometry_are_refused():
    with pytest.raises(InputError):
        ground_attenuation(100.0, 0.5, 1.5, 1.2)
    with pytest.raises(InputError):
        ground_attenuation(100.0, 0.5, 1.5, (0.0, 1.0))
    with pytest.raises(InputError):
        ground_attenuation(100.0, -0.5, 1.5)
    with pytest.raises(InputError):
        attenuation_matrix(np.zeros((3, 2)), np.zeros((1, 3)), 0.5, 1.5)
