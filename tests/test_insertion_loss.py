"""The screens' insertion loss at the receivers by the energy path (issue 21, item 6).

Expected values: the definition, IL = 10·lg(Σ E·10^((A_f − A_open)/10) / Σ E·10^((A_f −
A_screened)/10)) with A from path_attenuation (ISO 9613-2, tests/test_iso17534.py) for every
element and source; and, in SUMO, the difference of the receivers' own LAeq (their step levels)
between a run without and a run with the wall.
"""

import numpy as np
import pandas as pd
import pytest

from hvsumo.element_emission import ElementEmission
from hvsumo.octaves import octave_a_weighting
from hvsumo.propagation import path_attenuation
from hvsumo.run.insertion_loss import insertion_loss


def test_insertion_loss_is_the_energy_ratio_open_to_screened():
    # five 10 m elements along x, a rolling source at 0.01 m and an engine at 3.66 m each, a
    # 3 m wall 10 m from the road, a house 30 m away behind it; two 15-minute slices
    xyz = np.column_stack([np.arange(5) * 10.0 + 5.0, np.zeros(5), np.zeros(5)])
    heights = np.array([0.01, 3.66])
    emission = ElementEmission(5, 2, 900.0)
    rng = np.random.default_rng(3)
    energy = rng.uniform(1e6, 1e8, (2, 5, 2, 8))  # [pW·s] per slice, element, source, band
    p, e, s = (a.ravel() for a in np.meshgrid(range(2), range(5), range(2), indexing="ij"))
    emission.add(np.arange(0.0, 1800.0, 1.0), 1.0, p * 900.0, e, s, energy[p, e, s])
    wall = np.array([[-50.0, 10.0, 3.0], [100.0, 10.0, 3.0]])
    house = [25.0, 30.0, 1.5]
    w = octave_a_weighting()

    def factors(**kw):  # as the receivers' tables give them: (elements, heights, rec, band)
        return lambda used: np.stack([
            10 ** ((w - path_attenuation(xyz[used] + [0, 0, h], house, ground=0.5, **kw)) / 10)
            for h in heights], axis=1)[:, :, None, :]

    got = insertion_loss(emission, heights, 0.0, ["house"], factors(),
                         factors(barriers=[wall]), heights)

    def received(**kw):
        total = 0.0
        for s, h in enumerate(heights):
            a = path_attenuation(xyz + [0, 0, h], house, ground=0.5, **kw)
            total += np.sum(energy[:, :, s, :] * 10 ** ((w - a) / 10))
        return total

    expected = 10 * np.log10(received() / received(barriers=[wall]))
    assert got.insertion_loss_dB.iloc[0] == pytest.approx(expected, abs=1e-9)
    assert expected > 5.0  # the wall screens
    # an hour at midnight covers neither the NSW day nor its night whole
    assert np.isnan(got.insertion_loss_15h_day_dB.iloc[0])
    assert np.isnan(got.insertion_loss_9h_night_dB.iloc[0])


BASE = """
[scenario]
profile = "road.csv"
lanes = 1
duration_s = 300
seed = 3
[trucks.bdouble]
preset = "b-double-9"
[cars.car]
speedDev = 0
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 120
depart_speed_kmh = 80
[[flows]]
vehicle = "car"
vehs_per_hour = 600
depart_speed_kmh = 90
[output]
figures = false
[propagation]
ground_factor = 0.5
[[receivers]]
name = "house"
chainage_m = 600
offset_m = 30
{walls}
"""


@pytest.mark.sumo
def test_run_insertion_loss_matches_the_receivers_own_levels(tmp_path):
    # the same traffic with and without a 4 m wall 10 m from the road (600 m long, centred on
    # the house): the energy path's insertion loss against the difference of the receivers'
    # LAeq from their step levels (element middles against vehicle positions: within 0.5 dB)
    from hvsumo.run import run_scenario
    from hvsumo.scenario import load_scenario

    (tmp_path / "road.csv").write_text("start_m,end_m,grade_pct\n0,400,0\n400,1200,6\n")
    wall = ("[[barriers]]\nfrom_chainage_m = 300\nto_chainage_m = 900\noffset_m = 10\n"
            "height_m = 4\n")
    out = {}
    for name, walls in (("open", ""), ("wall", wall)):
        path = tmp_path / f"{name}.toml"
        path.write_text(BASE.format(walls=walls))
        run_scenario(load_scenario(path), tmp_path / name, progress=False,
                     cache_dir=tmp_path / "cache")
        out[name] = pd.read_csv(tmp_path / name / "receivers.csv", comment="#").iloc[0]
    assert "insertion_loss_dB" not in out["open"]
    loss = out["wall"].insertion_loss_dB
    assert loss > 3.0
    assert loss == pytest.approx(out["open"].LAeq_dBA - out["wall"].LAeq_dBA, abs=0.5)
