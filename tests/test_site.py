"""The receivers' site (issue 21, item 4): barriers, buildings and ground areas from a scenario's
tables and GIS files, the DEM, in network coordinates, and their bad inputs.

Expected values come from the definitions: a corridor barrier on the reference line's left
normal at its offset, its top height_m above the road surface there (the bundled net's z at
that chainage) or above the DEM; a GIS file in another CRS lands where pyproj puts its points,
plus the network's netOffset.
"""

from pathlib import Path

import numpy as np
import pytest

from hvsumo.cli import main
from hvsumo.errors import InputError
from hvsumo.run.receivers import place_receivers
from hvsumo.run.site import Site, build_site
from hvsumo.scenario import PropagationSpec, Receiver, load_scenario
from hvsumo.site_inputs import read_site_file
from hvsumo.sumo.layout import NetworkLayout

ROOT = Path(__file__).resolve().parents[1]
NET = ROOT / "networks" / "mount_ousley" / "mount_ousley.net.xml"
UTM56S = "+proj=utm +zone=56 +south +ellps=GRS80 +units=m +no_defs"
GOOD = f"""
[scenario]
network = "{NET.as_posix()}"
duration_s = 60
[trucks.bdouble]
preset = "b-double-9"
[[flows]]
vehicle = "bdouble"
number = 1
depart_speed_kmh = 100
[[receivers]]
name = "house"
chainage_m = 2100
offset_m = 40
"""


@pytest.fixture(scope="module")
def layout() -> NetworkLayout:
    return NetworkLayout.from_net(NET)


def _gpkg(path: Path, geometries, crs=None, **columns) -> Path:
    import warnings

    import geopandas as gpd

    with warnings.catch_warnings():  # no CRS: network coordinates, deliberately
        warnings.filterwarnings("ignore", message="'crs' was not provided")
        gpd.GeoDataFrame(columns, geometry=geometries, crs=crs).to_file(path, engine="pyogrio")
    return path


def _dem(path: Path, x0: float, y0: float, nx: int, ny: int, z, step: float = 10.0) -> Path:
    """A north-up GeoTIFF without CRS (network coordinates), pixel (i, j) centred at
    (x0 + (j + 0.5)·step, y0 − (i + 0.5)·step)."""
    import rasterio
    from affine import Affine

    from hvsumo.proj_data import own_proj_data

    with own_proj_data(), rasterio.open(
            path, "w", driver="GTiff", width=nx, height=ny, count=1, dtype="float32",
            transform=Affine(step, 0, x0, 0, -step, y0)) as dst:
        dst.write(np.broadcast_to(np.asarray(z, np.float32), (ny, nx))[None])
    return path


def test_scenario_tables_are_read(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(GOOD + """
[propagation]
ground_factor = 0.5
ground_method = "alternative"
[[barriers]]
name = "w1"
xy_m = [[2000, 20], [2200, 20]]
top_z_m = [300, 310]
[[barriers]]
from_chainage_m = 1900
to_chainage_m = 2300
offset_m = 10
height_m = 4
[[buildings]]
footprint_m = [[2050, 60], [2080, 60], [2080, 80], [2050, 80], [2050, 60]]
height_m = 7
[[ground_areas]]
polygon_m = [[0, 5], [5000, 5], [5000, 500]]
ground_factor = 1
""")
    spec = load_scenario(path).propagation
    assert spec.ground_method == "alternative" and spec.screened
    w1, corridor = spec.barriers
    assert w1.name == "w1" and w1.top_z_m == (300.0, 310.0) and w1.height_m is None
    assert corridor.name == "barrier_2" and corridor.chainage_m == (1900.0, 2300.0)
    assert len(spec.buildings[0].footprint_m) == 4  # the repeated first point dropped
    assert spec.ground_areas[0].ground_factor == 1.0


def test_corridor_barrier_follows_the_road(tmp_path, layout):
    path = tmp_path / "s.toml"
    path.write_text(GOOD + "[[barriers]]\nfrom_chainage_m = 1900\nto_chainage_m = 2300\n"
                    "offset_m = 10\nheight_m = 4\n")
    spec = load_scenario(path).propagation
    site = build_site(spec, layout, NET, np.array([[2100.0, 40.0]]), ["house"], "s.toml")
    top = site.barriers[0]
    c = np.arange(1900.0, 2301.0, 10.0)
    line = layout.centre_at("north", c)
    np.testing.assert_allclose(top[:, :2], line[:, :2] + 10 * layout.left_normals(c))
    np.testing.assert_allclose(top[:, 2], line[:, 2] + 4.0)  # on the climbing road
    np.testing.assert_allclose(site.barrier_tops()[0][:, 2], 4.0)  # over flat ground at z = 0
    assert site.describe() == "ISO 9613-2, flat ground, 1 barrier"
    assert Site().describe() == "ISO 9613-2, flat ground, no barriers"


def test_gis_files_in_another_crs_are_reprojected(tmp_path):
    import pyproj
    import shapely

    lon, lat = [150.85, 150.86], [-34.40, -34.40]
    _gpkg(tmp_path / "walls.gpkg", [shapely.LineString(zip(lon, lat, strict=True))],
          crs="EPSG:4326", height_m=[4.0], name=["noise wall"])
    offset = (-300000.0, 6190000.0)
    (wall,) = read_site_file(tmp_path / "walls.gpkg", "barriers", UTM56S, offset)
    x, y = pyproj.Transformer.from_crs("EPSG:4326", UTM56S, always_xy=True).transform(lon, lat)
    np.testing.assert_allclose(wall.xy_m, np.column_stack([x, y]) + offset, atol=1e-6)
    assert wall.name == "noise wall" and wall.height_m == 4.0
    # without a projection on the network the file's coordinates are the network's
    (same,) = read_site_file(tmp_path / "walls.gpkg", "barriers")
    np.testing.assert_allclose(same.xy_m, np.column_stack([lon, lat]))


def test_gis_file_bad_items(tmp_path):
    import shapely

    square = shapely.Polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
    _gpkg(tmp_path / "b.gpkg", [square], height=[5.0])
    with pytest.raises(InputError, match=r"b\.gpkg: expected a 'height_m' attribute on every "
                       r"building \(did you mean 'height'\?\)"):
        read_site_file(tmp_path / "b.gpkg", "buildings")
    _gpkg(tmp_path / "g.gpkg", [square], ground_factor=[1.5])
    with pytest.raises(InputError, match=r"g\.gpkg: feature 0 ground_factor: expected G in "
                       r"\[0, 1\]"):
        read_site_file(tmp_path / "g.gpkg", "ground_areas")
    _gpkg(tmp_path / "open.gpkg", [shapely.LineString([(0, 0), (10, 0), (10, 10)])],
          height_m=[5.0])
    with pytest.raises(InputError, match=r"open\.gpkg: feature 0: is not closed"):
        read_site_file(tmp_path / "open.gpkg", "buildings")
    _gpkg(tmp_path / "pts.gpkg", [shapely.Point(0, 0)], height_m=[5.0])
    with pytest.raises(InputError, match=r"pts\.gpkg: feature 0: is a Point; expected lines"):
        read_site_file(tmp_path / "pts.gpkg", "barriers")


def test_receivers_stand_on_the_dem(tmp_path, layout):
    # a DEM 12 m above the road's own flat start: a receiver's height_m is above it
    dem = _dem(tmp_path / "dem.tif", -100.0, 300.0, 100, 60, 12.0)
    spec = PropagationSpec(terrain=dem, cutoff_m=300.0)  # the road it hears within the DEM
    site = build_site(spec, layout, NET, np.array([[200.0, 40.0]]), ["h"], "s.toml")
    placed = place_receivers((Receiver("h", chainage_m=200.0, offset_m=40.0),), layout,
                             terrain=site.terrain)
    assert placed.z_m.iloc[0] == pytest.approx(13.5) and placed.height_m.iloc[0] == 1.5
    assert site.describe() == "ISO 9613-2, terrain from dem.tif, no barriers"


def test_a_dem_that_misses_the_receiver_stops_the_run(tmp_path, capsys):
    # the DEM covers x −100 … 900 m only, the house stands at chainage 2100 m: one line, exit
    # status 2, nothing of the run written
    _dem(tmp_path / "dem.tif", -100.0, 300.0, 100, 60, 0.0)
    path = tmp_path / "s.toml"
    path.write_text(GOOD + '[propagation]\nterrain = "dem.tif"\n')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "dem.tif: the DEM does not cover receiver 'house' at " \
        "(2100.0, 40.0)" in err, err
    written = [p for p in (tmp_path / "out").rglob("*") if p.is_file()]
    assert not written, written  # (SUMO's stepping process made its empty sumo/ folder)


def test_a_dem_in_another_crs_is_resampled_into_network_coordinates(tmp_path):
    # the bundled net with a UTM 56 S projection and a netOffset; a DEM in longitude and
    # latitude (EPSG:4326) whose heights are linear in them: resampled onto a grid in network
    # coordinates, the terrain at a network point is that function at the point's longitude
    # and latitude (network − offset, then pyproj), to the bilinear sampling's error
    import re

    import pyproj
    import rasterio
    from affine import Affine

    from hvsumo.proj_data import own_proj_data
    from hvsumo.run.site import place_terrain

    offset = (-300000.0, -6190000.0)  # projected = network − offset: (300 km E, 6190 km N)
    text = re.sub(r"<location [^>]*/>", f'<location netOffset="{offset[0]:.2f},{offset[1]:.2f}" '
                  'convBoundary="0.00,-9.40,5000.00,0.00" origBoundary="150.0,-34.0,151.0,-33.0" '
                  f'projParameter="{UTM56S}"/>', NET.read_text(), count=1)
    net = tmp_path / "p.net.xml"
    net.write_text(text)
    to_lonlat = pyproj.Transformer.from_crs(UTM56S, "EPSG:4326", always_xy=True)
    lon0, lat0 = to_lonlat.transform(0.0 - offset[0], 0.0 - offset[1])
    step = 0.0005  # ≈ 50 m
    x0, y0 = lon0 - 0.01, lat0 + 0.01
    n = 60
    lon = x0 + (np.arange(n) + 0.5) * step
    lat = y0 - (np.arange(n) + 0.5) * step

    def height(lo, la):
        return 100.0 + 2000.0 * (lo - lon0) - 3000.0 * (la - lat0)

    z = height(lon[None, :], lat[:, None]).astype(np.float32)
    path = tmp_path / "dem.tif"
    with own_proj_data(), rasterio.open(path, "w", driver="GTiff", width=n, height=n, count=1,
                                        dtype="float32", crs="EPSG:4326",
                                        transform=Affine(step, 0, x0, 0, -step, y0)) as dst:
        dst.write(z[None])
    points = np.array([[100.0, 50.0], [400.0, -200.0], [800.0, 300.0]])
    terrain = place_terrain(path, net, (points, points), "s.toml")
    lo, la = to_lonlat.transform(points[:, 0] - offset[0], points[:, 1] - offset[1])
    np.testing.assert_allclose(terrain.height(points[:, 0], points[:, 1]), height(lo, la),
                               atol=0.01)
