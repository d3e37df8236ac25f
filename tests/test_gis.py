"""Tests of hvsumo.run.gis: the GeoPackage of a run's receivers and point-source map.

The network is built here by hvsumo.sumo.network.build_network (no SUMO stepping): a 2-segment
profile, 3 % for 200 m then −2 % to 500 m, two-way. Expected positions come from that build's
documented geometry: the road runs along +x from (0, 0) with x = chainage, the northbound centre
line at y = 0 and the opposite carriageway's at y = −(2 lanes · 3.2 m + 3.0 m median) = −9.4 m
(left-hand traffic), both at the profile's elevation. SUMO's <location> semantics (network =
projected + netOffset) are SUMO's own (sumolib.net.Net.convertXY2LonLat subtracts netOffset).
"""

from __future__ import annotations

import gzip
import re
from pathlib import Path

import geopandas as gpd
import numpy as np
import pandas as pd
import pyogrio
import pytest
from pyproj import CRS

from hvsumo.errors import InputError
from hvsumo.profile import GradeProfile
from hvsumo.run.gis import network_crs, write_geopackage
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.network import build_network

PROFILE = GradeProfile.from_segments([0, 200], [200, 500], [3.0, -2.0], elevation0_m=10.0)
SOUTH_Y_M = -(2 * 3.2 + 3.0)  # opposite carriageway's centre line (hvsumo.sumo.network._opposite)
UTM56S = "+proj=utm +zone=56 +south +ellps=GRS80 +units=m +no_defs"
OFFSET = (-300000.0, 6190000.0)  # netOffset written into the projected copy


@pytest.fixture(scope="module")
def net(tmp_path_factory) -> Path:
    return build_network(PROFILE, tmp_path_factory.mktemp("gisnet"), name="g", two_way=True)


@pytest.fixture(scope="module")
def projected_net(net, tmp_path_factory) -> Path:
    """A copy of *net* whose <location> says UTM zone 56 S with a net offset."""
    text = net.read_text()
    text, n = re.subn(r"<location [^>]*/>",
                      f'<location netOffset="{OFFSET[0]:.2f},{OFFSET[1]:.2f}" '
                      'convBoundary="0.00,-9.40,500.00,0.00" '
                      'origBoundary="150.0,-34.0,151.0,-33.0" '
                      f'projParameter="{UTM56S}"/>', text, count=1)
    assert n == 1
    out = tmp_path_factory.mktemp("gisproj") / "g.net.xml"
    out.write_text(text)
    return out


@pytest.fixture(scope="module")
def layout(net) -> NetworkLayout:
    return NetworkLayout.from_net(net)


def receivers_frame() -> pd.DataFrame:
    """Two receivers with made-up metrics, in the columns of receivers.csv (plus one extra)."""
    return pd.DataFrame({
        "name": ["R1", "R2"], "x_m": [100.0, 350.0], "y_m": [30.0, -45.5],
        "z_m": [14.5, 20.25], "chainage_m": [100.0, 350.0], "offset_m": [30.0, -45.5],
        "height_m": [1.5, 4.5], "facade": [False, True],
        "LAeq_dBA": [61.2, 55.0], "LA10_dBA": [64.0, 57.5], "LA90_dBA": [50.1, 45.0],
        "LAmax_dBA": [80.0, 72.3], "LAeq_15h_day_dBA": [np.nan, np.nan],
        "LAeq_9h_night_dBA": [np.nan, np.nan], "LA10_18h_dBA": [np.nan, np.nan],
        "max_LAeq_1h_dBA": [61.2, 55.0], "heavy_energy_share": [0.7, 0.65],
        "extra_column": [1, 2],
    })


def map_frame() -> pd.DataFrame:
    """Five point sources over two periods and both directions, in PointSourceMap's columns."""
    n = 5
    return pd.DataFrame({
        "period": np.array([0, 0, 1, 1, 0], np.int64),
        "period_start_s": [0.0, 0.0, 900.0, 900.0, 0.0],
        "period_covered_s": [900.0, 900.0, 300.0, 300.0, 900.0],
        "source_m": [0.5, 199.5, 250.5, 499.5, 120.5],
        "LWeq_dBA": [90.0, 95.5, 88.0, 85.25, 91.0],
        "LWeq_per_m_dBA": [90.0, 95.5, 88.0, 85.25, 91.0],
        "heavy_energy_share": np.linspace(0.1, 0.9, n),
        "engine_energy_share": np.linspace(0.2, 0.6, n),
        "engine_brake_energy_share": np.zeros(n),
        "energy_share_b-double-9": np.linspace(0.1, 0.9, n),
        "passbys": np.array([3, 4, 1, 2, 5], np.int64),
        "mean_passby_LWA_dBA": np.full(n, 100.0),
        "max_passby_LWA_dBA": np.full(n, 105.0),
        "heavy_passbys": np.array([1, 1, 0, 2, 3], np.int64),
        "heavy_mean_speed_kmh": [60.0, 40.0, 0.0, 80.0, 55.0],
        "heavy_passby_rolling_dBA": np.full(n, 98.0),
        "heavy_passby_engine_dBA": np.full(n, 99.0),
        "direction": ["north", "north", "north", "north", "south"],
    })


def read(path: Path, layer: str) -> gpd.GeoDataFrame:
    return gpd.read_file(path, layer=layer, engine="pyogrio")


def assert_columns_kept(read_back: gpd.GeoDataFrame, frame: pd.DataFrame) -> None:
    """Every column, in order, with its values (GeoPackage has no int64/bool distinction
    beyond what OGR keeps, so dtypes are compared loosely)."""
    table = pd.DataFrame(read_back.drop(columns="geometry"))
    assert list(table.columns) == list(frame.columns)
    pd.testing.assert_frame_equal(table, frame, check_dtype=False)


def xyz(gdf: gpd.GeoDataFrame) -> np.ndarray:
    return np.column_stack([gdf.geometry.x, gdf.geometry.y, gdf.geometry.z])


# ---------------------------------------------------------------------------------------------
# network_crs


def test_network_crs_without_projection(net):
    # build_network runs netconvert on plain XML: projParameter="!" and netOffset 0,0
    assert network_crs(net) == (None, (0.0, 0.0))


def test_network_crs_with_projection(projected_net, tmp_path):
    # the values written into the copy's <location>
    assert network_crs(projected_net) == (UTM56S, OFFSET)
    gz = tmp_path / "g.net.xml.gz"
    gz.write_bytes(gzip.compress(projected_net.read_bytes()))
    assert network_crs(gz) == (UTM56S, OFFSET)


def test_network_crs_missing_location_and_bad_files(tmp_path):
    bare = tmp_path / "bare.net.xml"
    bare.write_text('<net version="1.20"><edge id="e"/></net>\n')
    assert network_crs(bare) == (None, (0.0, 0.0))  # no <location>: nothing to shift
    bad = tmp_path / "bad.net.xml"
    bad.write_text('<net><location netOffset="1;2" projParameter="!"/></net>\n')
    with pytest.raises(InputError, match="netOffset"):
        network_crs(bad)
    with pytest.raises(InputError, match="not a SUMO"):
        (tmp_path / "junk.net.xml").write_text("not xml <")
        network_crs(tmp_path / "junk.net.xml")
    with pytest.raises(InputError, match="not found"):
        network_crs(tmp_path / "none.net.xml")


# ---------------------------------------------------------------------------------------------
# write_geopackage


def test_geopackage_in_network_coordinates(tmp_path, net, layout):
    receivers, sources = receivers_frame(), map_frame()
    out = write_geopackage(tmp_path / "run.gpkg", receivers, sources, layout, net)
    assert out == tmp_path / "run.gpkg"
    assert [tuple(r) for r in pyogrio.list_layers(out)] == [
        ("receivers", "Point Z"), ("point_sources", "Point Z")]
    assert [p.name for p in tmp_path.iterdir()] == ["run.gpkg"]  # no temporary left

    got = read(out, "receivers")
    assert got.crs is None  # projParameter "!"
    assert len(got) == 2
    # the receivers stand at their own x_m, y_m, z_m (network coordinates)
    np.testing.assert_array_equal(xyz(got), receivers[["x_m", "y_m", "z_m"]].to_numpy())
    assert_columns_kept(got, receivers)

    got = read(out, "point_sources")
    assert got.crs is None
    assert len(got) == 5
    assert_columns_kept(got, sources)
    # layout.centre_at of each source_m on its direction's carriageway
    expected = np.concatenate([layout.centre_at("north", sources.source_m[:4]),
                               layout.centre_at("south", sources.source_m[4:])])
    np.testing.assert_allclose(xyz(got), expected, rtol=0, atol=1e-9)
    # and that is the built geometry: x = chainage, y = 0 north / −9.4 m south, z = profile
    s = sources.source_m.to_numpy()
    np.testing.assert_allclose(got.geometry.x, s, atol=1e-6)
    np.testing.assert_allclose(got.geometry.y, [0, 0, 0, 0, SOUTH_Y_M], atol=1e-6)
    np.testing.assert_allclose(got.geometry.z, PROFILE.elevation_at(s), atol=1e-3)


def test_geopackage_in_the_network_projection(tmp_path, projected_net):
    layout = NetworkLayout.from_net(projected_net)
    receivers, sources = receivers_frame(), map_frame()
    out = write_geopackage(tmp_path / "run.gpkg", receivers, sources, layout, projected_net)
    for layer in ("receivers", "point_sources"):
        crs = read(out, layer).crs
        # the proj string names UTM zone 56 S on GRS80 without a datum; pyproj identifies it
        # as an EPSG CRS (7856, GDA2020 / MGA zone 56, today) and the GeoPackage keeps that
        # code. Whatever the code, the projection is UTM 56 S's: transverse Mercator on GRS80,
        # central meridian 6·56 − 183 = 153°, k 0.9996, 500 km east, 10 000 km north (south)
        assert crs is not None and crs.to_epsg() is not None
        assert crs.to_epsg() == CRS.from_user_input(UTM56S).to_epsg()
        assert crs.ellipsoid.name == "GRS 1980"
        operation = crs.coordinate_operation
        assert operation.method_name == "Transverse Mercator"
        assert [p.value for p in operation.params] == [0.0, 153.0, 0.9996, 500000.0, 1e7]
    got = read(out, "receivers")
    # projected = network − netOffset (SUMO: network = projected + netOffset); z unchanged
    shift = np.array([OFFSET[0], OFFSET[1], 0.0])
    np.testing.assert_allclose(xyz(got), receivers[["x_m", "y_m", "z_m"]].to_numpy() - shift,
                               rtol=0, atol=1e-9)
    assert_columns_kept(got, receivers)  # x_m, y_m, z_m stay network coordinates
    got = read(out, "point_sources")
    expected = np.concatenate([layout.centre_at("north", sources.source_m[:4]),
                               layout.centre_at("south", sources.source_m[4:])]) - shift
    np.testing.assert_allclose(xyz(got), expected, rtol=0, atol=1e-9)
    assert got.geometry.x.min() > 300000  # eastings of zone 56, as the offset makes them


def test_geopackage_barriers_and_buildings_layers(tmp_path, projected_net):
    # issue 21: the receivers' site as two more layers, in the layers' CRS (network − offset)
    from hvsumo.run.site import Site

    layout = NetworkLayout.from_net(projected_net)
    top = np.array([[100.0, 8.0, 14.0], [200.0, 8.0, 16.0]])
    footprint = np.array([[120.0, 40.0], [150.0, 40.0], [150.0, 60.0], [120.0, 60.0]])
    site = Site(barriers=(top,), barrier_ground=(np.array([10.0, 11.0]),),
                barrier_names=("wall",), buildings=((footprint, 7.5),),
                building_names=("house",))
    out = write_geopackage(tmp_path / "run.gpkg", receivers_frame(), map_frame(), layout,
                           projected_net, site=site)
    assert [tuple(r) for r in pyogrio.list_layers(out)][2:] == [
        ("barriers", "LineString Z"), ("buildings", "Polygon")]
    wall, house = read(out, "barriers"), read(out, "buildings")
    assert wall.name.tolist() == ["wall"] and wall.height_m.tolist() == [4.5]  # (4 + 5)/2
    np.testing.assert_allclose(np.asarray(wall.geometry[0].coords),
                               top - [OFFSET[0], OFFSET[1], 0.0], atol=1e-9)
    assert house.height_m.tolist() == [7.5] and wall.crs == house.crs is not None
    np.testing.assert_allclose(np.asarray(house.geometry[0].exterior.coords)[:-1],
                               footprint - OFFSET, atol=1e-9)


def test_geopackage_of_a_non_epsg_projection(tmp_path, net, layout):
    # a custom transverse Mercator: pyproj finds no EPSG code, so the CRS is written as WKT
    # and reads back equal to the proj string's
    proj = "+proj=tmerc +lat_0=0 +lon_0=150.5 +k=1 +x_0=50000 +y_0=0 +ellps=GRS80 +units=m"
    assert CRS.from_user_input(proj).to_epsg() is None
    copy = tmp_path / "tm.net.xml"
    copy.write_text(net.read_text().replace('projParameter="!"', f'projParameter="{proj}"', 1))
    out = write_geopackage(tmp_path / "run.gpkg", None, map_frame(), layout, copy)
    crs = read(out, "point_sources").crs
    assert crs.equals(CRS.from_user_input(proj))
    np.testing.assert_allclose(read(out, "point_sources").geometry.x,
                               map_frame().source_m, atol=1e-6)  # netOffset 0,0


def test_without_receivers_and_one_direction(tmp_path, net, layout):
    # PointSourceMap.to_frame has no direction column: its sources are on "north"
    sources = map_frame().drop(columns="direction").iloc[:4]
    out = write_geopackage(tmp_path / "run.gpkg", None, sources, layout, net)
    assert [r[0] for r in pyogrio.list_layers(out)] == ["point_sources"]
    got = read(out, "point_sources")
    np.testing.assert_allclose(xyz(got), layout.centre_at("north", sources.source_m), atol=1e-9)
    assert_columns_kept(got, sources)


def test_rewrite_replaces_the_whole_file(tmp_path, net, layout, monkeypatch):
    path = tmp_path / "run.gpkg"
    write_geopackage(path, receivers_frame(), map_frame(), layout, net)
    # a second run without receivers: the old receivers layer must not survive
    write_geopackage(path, None, map_frame().iloc[:2], layout, net)
    assert [r[0] for r in pyogrio.list_layers(path)] == ["point_sources"]
    assert len(read(path, "point_sources")) == 2
    before = path.read_bytes()

    # a failure while writing the second layer leaves the previous file as it was, no temporary
    calls = []
    original = gpd.GeoDataFrame.to_file

    def failing(self, *args, **kwargs):
        calls.append(kwargs.get("layer"))
        if len(calls) == 2:
            raise OSError("disk full")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(gpd.GeoDataFrame, "to_file", failing)
    with pytest.raises(OSError, match="disk full"):
        write_geopackage(path, receivers_frame(), map_frame(), layout, net)
    assert calls == ["receivers", "point_sources"]
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["run.gpkg"]


def test_bad_inputs(tmp_path, net, layout):
    with pytest.raises(InputError, match="missing column.*z_m"):
        write_geopackage(tmp_path / "a.gpkg", receivers_frame().drop(columns="z_m"),
                         map_frame(), layout, net)
    one_way = NetworkLayout.from_net(build_network(PROFILE, tmp_path / "n1", name="one"))
    with pytest.raises(InputError, match="direction 'south'"):
        write_geopackage(tmp_path / "a.gpkg", None, map_frame(), one_way, net)
    bad = tmp_path / "bad.net.xml"
    bad.write_text(net.read_text().replace('projParameter="!"', 'projParameter="+proj=nope"', 1))
    with pytest.raises(InputError, match="projParameter"):
        write_geopackage(tmp_path / "a.gpkg", None, map_frame(), layout, bad)
    assert not (tmp_path / "a.gpkg").exists()
