"""Noise maps by the energy path (issue 22): receiver grids, their periods, their outputs.

The energy path sums, per road element, the energy it emitted times the attenuation to the
point (hvsumo.noise_map); the receivers sum every vehicle-step's power times the attenuation
from its own position (hvsumo.run.receivers). Both use the same ISO 9613-2 function, the same
octave powers and A-weighting, so at a grid point that is also a receiver they differ only by
where a vehicle radiates from: its element's middle, or its own position to 1 m.
"""

import numpy as np
import pandas as pd
import pytest

from hvsumo.noise_map import (
    class_labels,
    level_class,
    map_periods,
    period_levels,
)
from hvsumo.run import run_scenario
from hvsumo.scenario import load_scenario

SCENARIO = """
[scenario]
profile = "road.csv"
lanes = 1
duration_s = 600
step_s = 0.5
seed = 5
[trucks.bdouble]
preset = "b-double-9"
[cars.car]
[[flows]]
vehicle = "car"
vehs_per_hour = 600
depart_speed_kmh = 90
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 60
depart_speed_kmh = 60
[propagation]
ground_factor = 0.5
{barriers}
[output]
point_spacing_m = {spacing}
period_s = 300
figures = {figures}
{receivers}
[[receiver_grids]]
name = "g"
spacing_m = 10
height_m = 1.5
bbox_m = {bbox}
"""
#: Receivers on grid points (x, y) [m]: the road is x = chainage, y = 0 (a profile's net).
AT = ((500, 20), (500, -50), (600, 100), (400, 200), (650, 10))


#: A 4 m wall 7 m to the left of the road (y = +7 m), chainage 420-620 m.
WALL = """[[barriers]]
name = "wall"
from_chainage_m = 420
to_chainage_m = 620
offset_m = 7
height_m = 4
"""


def _run(tmp_path, spacing=10, figures="false", name="out", barriers="",
         bbox="[300, -200, 700, 200]"):
    (tmp_path / "road.csv").write_text("start_m,end_m,grade_pct\n0,400,0\n400,1000,8\n")
    receivers = "".join(f'[[receivers]]\nname = "r{x}_{y}"\nx_m = {x}\ny_m = {y}\n'
                        f"height_m = 1.5\n" for x, y in AT)
    path = tmp_path / f"{name}.toml"
    path.write_text(SCENARIO.format(spacing=spacing, figures=figures, receivers=receivers,
                                    barriers=barriers, bbox=bbox))
    return run_scenario(load_scenario(path), tmp_path / name, progress=False,
                        cache_dir=tmp_path / "cache").out_dir


def _at_receivers(out, at=AT):
    grid = pd.read_parquet(out / "grid_levels.parquet")
    receivers = pd.read_csv(out / "receivers.csv", comment="#").set_index("name")
    got = {}
    for x, y in at:
        row = grid[(grid.x_m == x) & (grid.y_m == y)]
        assert len(row) == 1
        got[f"r{x}_{y}"] = float(row.LAeq_dBA.iloc[0])
    return pd.Series(got), receivers


@pytest.mark.sumo
def test_the_energy_path_is_the_receivers_laeq(tmp_path):
    # elements of 2 m: a vehicle radiates within 1 m of where the receivers hear it from
    # (their table's 1 m bins), at every receiver from 10 m of the road
    out = _run(tmp_path, spacing=2, figures="true")
    grid_laeq, receivers = _at_receivers(out)
    # the same heights above the road (flat ground at the road's height, as placed)
    grid = pd.read_parquet(out / "grid_levels.parquet")
    np.testing.assert_allclose(grid.z_m - 1.5, np.interp(grid.x_m, [0, 400, 1000],
                                                         [0, 0, 48]), atol=0.5)
    difference = grid_laeq - receivers.LAeq_dBA.loc[grid_laeq.index]
    assert np.abs(difference).max() < 0.05, difference
    # a 10-minute run covers no NSW day or night period, no L_den
    assert grid[["LAeq_15h_day_dBA", "LAeq_9h_night_dBA", "Lden_dB",
                 "Lnight_dB"]].isna().all().all()
    # the points on the carriageway (half width 1.6 m of its centre line y = 0) are dropped;
    # the grid is the bbox's 41 × 41 points
    assert not (grid.y_m == 0).any() and len(grid) == 41 * 41 - 41

    # the GeoTIFFs hold the same levels, NaN on the dropped points (no projection: network
    # coordinates, said in the tags)
    import rasterio

    with rasterio.open(out / "noise_maps" / "g_LAeq.tif") as src:
        image = src.read(1)
        assert src.crs is None and "no projection" in src.tags()["coordinates"]
        row, col = src.index(500, 20)
        assert image[row, col] == pytest.approx(grid_laeq["r500_20"], abs=1e-4)
        assert np.isnan(image[src.index(500, 0)])
    hours = sorted(p.name for p in (out / "noise_maps").glob("g_LAeq_1h_*.tif"))
    assert hours == ["g_LAeq_1h_00.tif"]

    # the contours: the 5 dB classes of the kept points, as a GeoPackage layer
    import geopandas as gpd

    polygons = gpd.read_file(out / "run.gpkg", layer="noise_contours")
    assert set(polygons.period) == {"LAeq"} and set(polygons["class"]) <= set(class_labels())
    classes = level_class(grid.LAeq_dBA)
    area = polygons.assign(a=polygons.area).groupby("class").a.sum()
    for k, label in enumerate(class_labels()):  # each class: its points' 10 m × 10 m cells
        assert area.get(label, 0.0) == pytest.approx(100.0 * (classes == k).sum())
    assert (out / "noise_map_g_LAeq.png").is_file()


@pytest.mark.sumo
def test_what_the_element_size_costs(tmp_path):
    # the default elements of 10 m: from 50 m of the road (5 elements) within 0.01 dB of the
    # receivers; at 10 m and 20 m the energy path differs by 0.1-0.15 dB (README, Noise maps:
    # where in its element a vehicle's samples fall matters there)
    grid_laeq, receivers = _at_receivers(_run(tmp_path, spacing=10))
    difference = (grid_laeq - receivers.LAeq_dBA.loc[grid_laeq.index]).abs()
    far = [f"r{x}_{y}" for x, y in AT if abs(y) >= 50]
    assert difference.loc[far].max() < 0.01
    assert difference.max() < 0.2


@pytest.mark.sumo
def test_behind_a_wall(tmp_path):
    # the same screened propagation as the receivers' (hvsumo.road_attenuation over the run's
    # site): behind the wall the energy path gives the receivers' LAeq within 0.1 dB (both
    # interpolate the wall's correction between sampled road points, the receivers' every
    # metre, the grid's every 2 m element: measured 0.05 dB at most); the wall takes more than
    # 5 dB off 20 m behind it, nothing across the road
    # (a small grid around three receivers: the screened table costs 50 times the flat one)
    small, at = "[480, -60, 620, 110]", ((500, 20), (500, -50), (600, 100))
    out = _run(tmp_path, spacing=2, barriers=WALL, name="wall", figures="true", bbox=small)
    screened, receivers = _at_receivers(out, at)
    assert (screened - receivers.LAeq_dBA.loc[screened.index]).abs().max() < 0.1
    open_road, _ = _at_receivers(_run(tmp_path, spacing=2, name="open", bbox=small), at)
    assert open_road["r500_20"] - screened["r500_20"] > 5.0
    assert abs(open_road["r500_-50"] - screened["r500_-50"]) < 0.05
    assert (out / "noise_map_g_LAeq.png").is_file()


#: A building of 40 m × 20 m, 30 m to the left of the road, and a façade line 1 m in front of
#: its walls every 10 m: its wall facing the road, (500, 30)-(540, 30), in 4 parts, their
#: middles at x = 505, 515, 525, 535 m, y = 29 m (hvsumo.run.noise_maps.facade_points).
BUILDING = """[[buildings]]
name = "house"
footprint_m = [[500, 30], [540, 30], [540, 50], [500, 50], [500, 30]]
height_m = 6
[[facade_receivers]]
name = "walls"
spacing_m = 10
height_m = 1.5
"""


@pytest.mark.sumo
def test_facade_receivers_and_a_building_on_the_grid(tmp_path):
    out = _run(tmp_path, spacing=2, barriers=BUILDING + '[[receivers]]\nname = "front"\n'
               "x_m = 515\ny_m = 29\nheight_m = 1.5\nfacade = true\n", name="house",
               bbox="[450, -30, 590, 100]")
    facades = pd.read_parquet(out / "facade_levels.parquet")
    # 4 + 2 + 4 + 2 points around the 40 m × 20 m footprint, all of the one building
    assert len(facades) == 12 and set(facades.building) == {"house"}
    front = facades[(facades.x_m.round(6) == 515) & (facades.y_m.round(6) == 29)]
    receivers = pd.read_csv(out / "receivers.csv", comment="#").set_index("name")
    # the façade term as for a receiver with facade = true (+2.5 dB), the same propagation
    assert front.LAeq_dBA.iloc[0] == pytest.approx(receivers.loc["front", "LAeq_dBA"],
                                                   abs=0.05)
    # the far façade, in the building's shadow, is quieter than the one facing the road
    back = facades[(facades.x_m.round(6) == 515) & (facades.y_m.round(6) == 51)]
    assert back.LAeq_dBA.iloc[0] < front.LAeq_dBA.iloc[0] - 5.0
    # no grid point inside the building or on its walls
    grid = pd.read_parquet(out / "grid_levels.parquet")
    inside = grid.x_m.between(500, 540) & grid.y_m.between(30, 50)
    # the bbox's 15 × 14 points less the carriageway's 15 and the building's 5 × 3
    assert not inside.any() and len(grid) == 15 * 14 - 15 - 5 * 3


def test_periods_of_a_day_of_hourly_slices():
    # a constant level L over 24 h from 00:00: LAeq = L in every period, and
    # L_den = L + 10·lg((12 + 4·10^0.5 + 8·10^1) / 24) = L + 6.395 dB (Directive 2002/49/EC)
    start = np.arange(24) * 3600.0
    covered = np.full(24, 3600.0)
    periods = map_periods(start, covered, 3600.0)
    assert periods["LAeq_15h_day"].sum() == 15 and periods["LAeq_9h_night"].sum() == 9
    assert (periods["day"].sum(), periods["evening"].sum(), periods["night"].sum()) == (12, 4, 8)
    received = np.full((24, 2), 1e6 * 3600.0)  # 60 dB(A) at both points
    levels = period_levels(received, covered, periods)
    for name in ("LAeq", "LAeq_15h_day", "LAeq_9h_night", "Lnight", "LAeq_1h_7"):
        np.testing.assert_allclose(levels[name], 60.0)
    np.testing.assert_allclose(levels["Lden"], 60.0 + 6.395, atol=0.001)
    # slices of 15 min from 06:00: the day is whole, the NSW night (22–07) is not covered
    start = np.arange(4 * 18) * 900.0
    periods = map_periods(start, np.full(len(start), 900.0), 900.0, start_clock_s=6 * 3600.0)
    assert periods["LAeq_15h_day"].sum() == 60 and not periods["LAeq_9h_night"].any()
    assert periods["hour_6"].sum() == 4


def test_classes():
    # NF S31-130's classes: a level on an edge is in the class above it
    assert class_labels()[0] == "<45" and class_labels()[-1] == ">=75"
    assert level_class([44.9, 45.0, 74.99, 75.0, np.nan]).tolist() == [0, 1, 6, 7, -1]
