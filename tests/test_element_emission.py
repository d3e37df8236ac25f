"""The element emission (issue 22, step 1): per road element, source, octave band and period,
the emitted energy, against the point-source map's emitted energy of the same run.

Both put each vehicle-step's energy L·Δt into the element under its front, so per element and
period the A-weighted sum over parts and octave bands, 10·lg Σ_s Σ_k 10^((L_W,k + A_k)/10),
is the map's LWeq_dBA: for CNOSSOS-EU its L_WA is that sum
(:func:`hvsumo.emission.octave_power_emission`); the paper's model (``nord2000``) gives its
L_WA from third octaves, whose octaves keep the A-weighted energy
(:func:`hvsumo.octaves.third_octaves_to_octaves`).
"""

import numpy as np
import pandas as pd
import pytest

from hvsumo.decibel import energetic_sum
from hvsumo.element_emission import ElementEmission, element_sources
from hvsumo.octaves import octave_a_weighting
from hvsumo.run import run_scenario
from hvsumo.run.sinks import ELEMENT_BAND_COLUMNS
from hvsumo.scenario import load_scenario

SCENARIO = """
[scenario]
profile = "road.csv"
lanes = 2
two_way = true
duration_s = 300
step_s = 0.5
seed = 7
[trucks.bdouble]
preset = "b-double-9"
[cars.car]
[[flows]]
vehicle = "car"
vehs_per_hour = 900
depart_speed_kmh = "max"
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 120
depart_speed_kmh = 60
[[flows]]
vehicle = "car"
vehs_per_hour = 600
direction = "south"
[emission]
model = "{model}"
[output]
point_spacing_m = 20
period_s = 60
figures = false
"""


def _a_weighted(frame: pd.DataFrame, keys: list[str]) -> pd.Series:
    """10·lg Σ over parts and bands of 10^((L_W,k + A_k)/10) per (period, element) [dB(A)]."""
    level = frame[list(ELEMENT_BAND_COLUMNS)].to_numpy() + octave_a_weighting()
    frame = frame.assign(_LA=energetic_sum(level, axis=1))
    return frame.groupby(["period_start_s", *keys])._LA.apply(
        lambda x: float(energetic_sum(x.to_numpy())))


def _run(tmp_path, model):
    (tmp_path / "road.csv").write_text("start_m,end_m,grade_pct\n0,300,0\n300,1000,8\n")
    path = tmp_path / f"{model}.toml"
    path.write_text(SCENARIO.format(model=model))
    out = run_scenario(load_scenario(path), tmp_path / model, progress=False,
                       cache_dir=tmp_path / "cache").out_dir
    return (pd.read_parquet(out / "element_emission.parquet"),
            pd.read_csv(out / "point_source_map.csv", comment="#"))


@pytest.mark.sumo
def test_the_element_emission_is_the_maps_energy_per_element_and_period(tmp_path):
    elements, source_map = _run(tmp_path, "cnossos")
    assert {"rolling", "engine"} == set(elements.part)
    # the run's source heights (hvsumo.emission.heights): the car's tyres 0.01 m and engine
    # 0.30 m (Harmonoise/Nord2000), the B-double's tyres 0.01 m and stack 3.66 m (TNM)
    assert set(zip(elements.part, elements.source_height_m, strict=True)) == {
        ("rolling", 0.01), ("engine", 0.30), ("engine", 3.66)}
    assert set(elements.direction) == {"north", "south"}
    # the map's period index, T_p and the element's middle on its carriageway's centre line
    assert set(elements.period_s) == {60.0}
    keys = ["direction", "source_m"]
    ours = _a_weighted(elements, keys)  # over the parts and their heights
    theirs = source_map[source_map.LWeq_dBA != 0].set_index(
        ["period_start_s", *keys]).LWeq_dBA
    assert len(ours) == len(theirs) and len(ours) > 100
    np.testing.assert_allclose(ours.loc[theirs.index].to_numpy(), theirs.to_numpy(), atol=0.01)
    # the northbound centre line of a profile's net is x = chainage, y = 0 (hvsumo.sumo.network)
    north = elements[elements.direction == "north"]
    np.testing.assert_allclose(north.x_m, north.source_m, atol=0.01)
    np.testing.assert_allclose(north.y_m, 0.0, atol=0.01)


@pytest.mark.sumo
def test_the_papers_model_per_element_and_period_too(tmp_path):
    elements, source_map = _run(tmp_path, "nord2000")
    keys = ["direction", "source_m"]
    ours = _a_weighted(elements, keys)
    theirs = source_map[source_map.LWeq_dBA != 0].set_index(
        ["period_start_s", *keys]).LWeq_dBA
    difference = ours.loc[theirs.index].to_numpy() - theirs.to_numpy()
    assert np.abs(difference).max() < 0.01  # issue 22's 0.01 dB


def test_energy_per_slice_element_and_source():
    # two rows in one cell, one in another slice; a row off the elements is left out;
    # L_W = 10·lg(E / T_p), T_p the simulated time of the slice (here two steps of 1 s)
    acc = ElementEmission(n_elements=3, n_sources=2, period_s=2.0)
    power = np.full((4, 8), 100.0)
    acc.add([0.0, 1.0, 2.0, 3.0], 1.0, [0.0, 1.0, 2.0, 2.0], [1, 1, 2, -1], [0, 0, 1, 0], power)
    cells, level = acc.levels()
    assert cells.tolist() == [[0, 1, 0], [1, 2, 1]]
    np.testing.assert_allclose(level[0], 10 * np.log10(200.0 / 2.0))
    np.testing.assert_allclose(level[1], 10 * np.log10(100.0 / 2.0))
    np.testing.assert_allclose(acc.covered_s, [2.0, 2.0])


def test_sources_are_the_distinct_parts_and_heights():
    part, height, rolling, engine = element_sources([0.5, 0.5, 0.3], [0.5, 1.5, 1.5])
    assert part.tolist() == [0, 0, 1, 1] and height.tolist() == [0.3, 0.5, 0.5, 1.5]
    assert rolling.tolist() == [1, 1, 0] and engine.tolist() == [2, 3, 3]
