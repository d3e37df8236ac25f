"""The run's tables over screens and terrain (hvsumo.road_attenuation): exact at samples,
interpolated in energy between them, measured against path_attenuation at every road point.

Expected values: path_attenuation itself (ISO 9613-2, conformant to ISO/TR 17534-3 in
tests/test_iso17534.py) at every point of a 600 m road, and attenuation_matrix where nothing
screens.
"""

import numpy as np
import pytest

from hvsumo.octaves import octave_a_weighting
from hvsumo.propagation import attenuation_matrix, path_attenuation
from hvsumo.road_attenuation import REFINE_DB, road_attenuation
from hvsumo.terrain import Terrain

X = np.arange(0.0, 601.0, 1.0)
ROAD = np.column_stack([X, np.zeros_like(X), np.zeros_like(X)])  # flat road along x, z = 0
RECEIVERS = np.array([[250.0, 40.0, 1.5], [420.0, 25.0, 4.0], [100.0, -60.0, 1.5]])
HR = RECEIVERS[:, 2]
HEIGHTS = (0.01, 3.66)
#: a 4 m wall 8-9 m to the left of the road from x = 150 m to 350 m: receivers 0 and 1 see
#: its end
WALL = [np.array([[150.0, 8.0, 4.0], [250.0, 9.0, 4.0], [350.0, 8.0, 4.0]])]


def _ridge() -> Terrain:
    """Flat ground at z = 0 with a 3 m ridge along x at y = −35 m (before receiver 2)."""
    gx, gy = np.arange(-50.0, 651.0, 10.0), np.arange(-150.0, 151.0, 10.0)
    y = np.meshgrid(gx, gy)[1]
    return Terrain(gx, gy, np.where(y < -20, 3.0 * np.exp(-((y + 35) / 6) ** 2), 0.0))


def _exact(**kw) -> np.ndarray:
    out = np.empty((len(HEIGHTS), len(RECEIVERS), len(X), 8))
    for h, height in enumerate(HEIGHTS):
        src = ROAD + [0.0, 0.0, height]
        for j, r in enumerate(RECEIVERS):
            out[h, j] = path_attenuation(src, np.broadcast_to(r, src.shape), ground=0.5, **kw)
    return out


def _pass_by_level(a: np.ndarray) -> np.ndarray:
    """The A-weighted energy summed over the road's points (a pass-by's SEL up to a constant)
    per height and receiver [dB]."""
    return 10 * np.log10(np.sum(10 ** ((octave_a_weighting() - a) / 10), axis=(-1, -2)))


def test_without_screens_the_flat_table():
    a = road_attenuation(ROAD, RECEIVERS, HEIGHTS, HR, ground=0.5)
    for h, height in enumerate(HEIGHTS):
        np.testing.assert_array_equal(a[h], attenuation_matrix(ROAD, RECEIVERS, height, HR, 0.5))


@pytest.mark.parametrize("case", ["wall", "ridge", "both"])
def test_sampled_tables_within_their_bound(case):
    # measured: the wall's band values within 0.38 dB of the exact ones (its end, seen from
    # 40 m), 99 % of them within 0.04 dB; the ridge's within 0.02 dB; the pass-by energy of
    # each receiver and height within 0.001 dB
    kw = {"wall": {"barriers": WALL}, "ridge": {"terrain": _ridge()},
          "both": {"barriers": WALL, "terrain": _ridge()}}[case]
    a = road_attenuation(ROAD, RECEIVERS, HEIGHTS, HR, ground=0.5, **kw)
    exact = _exact(**kw)
    error = np.abs(a - exact)
    assert error.max() < REFINE_DB / 2
    assert np.percentile(error, 99) < 0.05
    np.testing.assert_allclose(_pass_by_level(a), _pass_by_level(exact), atol=0.002)
    # and the screen matters: the wall takes ≥ 5 dB off the pass-by at receiver 0 (tyres)
    if case != "ridge":
        flat = road_attenuation(ROAD, RECEIVERS, HEIGHTS, HR, ground=0.5)
        assert _pass_by_level(flat)[0, 0] - _pass_by_level(a)[0, 0] > 5.0


def test_interpolation_stays_within_each_run():
    # two runs (lanes) end to end: the table of each run is that of the run alone
    kw = {"barriers": WALL, "ground": 0.5}
    runs = (X > 300).astype(int)
    both = road_attenuation(ROAD, RECEIVERS, HEIGHTS, HR, runs=runs, **kw)
    first = road_attenuation(ROAD[:301], RECEIVERS, HEIGHTS, HR, **kw)
    np.testing.assert_allclose(both[:, :, :301], first, atol=1e-5)
