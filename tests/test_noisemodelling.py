"""Tests of hvsumo.run.noisemodelling: a run's emission as NoiseModelling's SOURCES_GEOM and
SOURCES_EMISSION.

The synthetic tables here follow element_emission.parquet's contract (one row per period,
element and part; octave sound powers per part); expected values are that input's own: the
NoiseModelling tables must carry every part's spectrum unchanged, so the A-weighted energy per
element and period (A-weighting of IEC 61672-1 at the octave centres, hvsumo.octaves) is the
input's. Table and column names, the Z convention (height above the ground, NoiseModelling adds
its DEM) and the GeoJSON ``crs`` member are NoiseModelling 6.0.1's (Docs/Input_source.rst,
Docs/Tutorial_Noise_Map_From_Point_Source.rst; see the module's docstring). SUMO's <location>
semantics (network = projected + netOffset) are SUMO's own.
"""

from __future__ import annotations

import json

import geopandas as gpd
import numpy as np
import pandas as pd
import pytest

from hvsumo.cli import main
from hvsumo.decibel import energetic_sum
from hvsumo.errors import InputError
from hvsumo.files import write_table
from hvsumo.octaves import octave_a_weighted_total
from hvsumo.run.noisemodelling import (
    ELEMENT_EMISSION_FILE,
    HZ_COLUMNS,
    LW_COLUMNS,
    MANIFEST_FILE,
    SILENT_BAND_DB,
    SOURCES_EMISSION_FILE,
    SOURCES_GEOM_FILE,
    noisemodelling_tables,
    period_names,
    write_noisemodelling,
)

UTM56S = "+proj=utm +zone=56 +south +ellps=GRS80 +units=m +no_defs"
OFFSET = (-300000.0, 6190000.0)
HEIGHTS = {"rolling": 0.01, "engine": 0.75}


def element_emission(periods=(0.0, 900.0), period_s=900.0) -> pd.DataFrame:
    """Three lane elements (two on one lane) × two parts × *periods*, with distinct spectra."""
    rng = np.random.default_rng(7)
    elements = pd.DataFrame({"edge": ["a", "a", "b"], "lane_id": ["a_0", "a_0", "b_0"],
                             "pos_m": [0.0, 10.0, 0.0], "length_m": [10.0, 10.0, 7.5],
                             "x_m": [5.0, 15.0, 3.75], "y_m": [0.0, 0.0, 20.0],
                             "z_m": [100.0, 100.6, 101.0]})
    rows = []
    for start in periods:
        for _, e in elements.iterrows():
            for part, height in HEIGHTS.items():
                rows.append({"period_start_s": start, "period_s": period_s, **e.to_dict(),
                             "part": part, "source_height_m": height,
                             **dict(zip(LW_COLUMNS, 70 + 20 * rng.random(8), strict=True))})
    return pd.DataFrame(rows)


def location_net(tmp_path, proj="!", offset=(0.0, 0.0)):
    """A .net.xml holding only its <location> (all hvsumo.run.gis.network_crs reads)."""
    path = tmp_path / "n.net.xml"
    path.write_text(f'<net><location netOffset="{offset[0]:.2f},{offset[1]:.2f}" '
                    f'projParameter="{proj}"/></net>\n')
    return path


def read_tables(out):
    geom = gpd.read_file(out / SOURCES_GEOM_FILE, engine="pyogrio")
    levels = pd.read_csv(out / SOURCES_EMISSION_FILE, dtype={"PERIOD": str})
    return geom, levels


def test_tables_keep_every_spectrum_and_the_a_weighted_energy(tmp_path):
    emission = element_emission()
    out = write_noisemodelling(emission, tmp_path / "nm", location_net(tmp_path))
    geom, levels = read_tables(out)
    # NoiseModelling's columns, in its documented order (Docs/Input_source.rst)
    assert list(levels.columns) == ["IDSOURCE", "PERIOD", *HZ_COLUMNS]
    assert HZ_COLUMNS == ("HZ63", "HZ125", "HZ250", "HZ500", "HZ1000", "HZ2000", "HZ4000",
                          "HZ8000")
    assert sorted(set(levels.PERIOD)) == ["0", "900"]
    # one source per element and part; PK 1..n, every IDSOURCE one of them
    assert len(geom) == 3 * 2 and sorted(geom.PK) == list(range(1, 7))
    assert set(levels.IDSOURCE) == set(geom.PK)
    assert not levels.duplicated(["IDSOURCE", "PERIOD"]).any()
    assert len(levels) == len(emission)
    # each row's spectrum unchanged, found back through the element key, part and period
    joined = levels.merge(geom.drop(columns="geometry"), left_on="IDSOURCE", right_on="PK")
    joined["period_start_s"] = joined.PERIOD.astype(float)
    merged = emission.merge(joined, left_on=["period_start_s", "edge", "lane_id", "pos_m",
                                             "part"],
                            right_on=["period_start_s", "EDGE", "LANE_ID", "POS_M", "PART"])
    assert len(merged) == len(emission)
    np.testing.assert_allclose(merged[list(HZ_COLUMNS)].to_numpy(),
                               merged[list(LW_COLUMNS)].to_numpy(), rtol=0, atol=1e-9)
    # A-weighted energy per element and period: the input's (parts summed), to 1e-9 dB
    lwa = octave_a_weighted_total(merged[list(HZ_COLUMNS)].to_numpy())
    got = merged.assign(lwa=lwa).groupby(["period_start_s", "lane_id", "pos_m"]).lwa.apply(
        lambda v: float(energetic_sum(v.to_numpy())))
    want = emission.assign(lwa=octave_a_weighted_total(emission[list(LW_COLUMNS)].to_numpy())
                           ).groupby(["period_start_s", "lane_id", "pos_m"]).lwa.apply(
        lambda v: float(energetic_sum(v.to_numpy())))
    pd.testing.assert_series_equal(got.sort_index(), want.sort_index(), rtol=0, atol=1e-9)


def test_geometry_height_above_ground_in_network_coordinates(tmp_path):
    emission = element_emission(periods=(0.0,))
    out = write_noisemodelling(emission, tmp_path / "nm", location_net(tmp_path))
    geom, _ = read_tables(out)
    # a network without projection: network coordinates and no crs member (a GeoJSON reader
    # then assumes WGS 84, as GDAL does here and Import_File without an inputSRID)
    assert '"crs"' not in (out / SOURCES_GEOM_FILE).read_text()
    assert (geom.geometry.geom_type == "Point").all() and geom.geometry.has_z.all()
    by_part = geom.set_index(["LANE_ID", "POS_M", "PART"])
    for _, row in emission.iterrows():
        point = by_part.loc[(row.lane_id, row.pos_m, row.part), "geometry"]
        # Z: the source's height above the road (NoiseModelling adds its DEM's ground there)
        assert (point.x, point.y, point.z) == (row.x_m, row.y_m, row.source_height_m)
        assert by_part.loc[(row.lane_id, row.pos_m, row.part), "Z_ROAD_M"] == row.z_m
        assert by_part.loc[(row.lane_id, row.pos_m, row.part), "HEIGHT_M"] == row.source_height_m
    manifest = json.loads((out / MANIFEST_FILE).read_text())
    assert manifest["srid"] is None and manifest["crs_wkt"] is None
    assert manifest["periods"] == [{"PERIOD": "0", "start_s": 0.0, "period_s": 900.0}]


def test_geometry_in_the_network_projection(tmp_path):
    emission = element_emission(periods=(0.0,))
    out = write_noisemodelling(emission, tmp_path / "nm", location_net(tmp_path, UTM56S, OFFSET))
    text = (out / SOURCES_GEOM_FILE).read_text()
    # the crs member NoiseModelling's tutorial shows, which Import_File reads as the SRID;
    # pyproj identifies the datum-less UTM 56 S string as EPSG:7856 (see tests/test_gis.py)
    assert '"crs": { "type": "name", "properties": { "name": "urn:ogc:def:crs:EPSG::7856" } }' \
        in text
    geom, _ = read_tables(out)
    assert geom.crs.to_epsg() == 7856
    got = geom.set_index(["LANE_ID", "POS_M", "PART"]).geometry
    for _, row in emission.iterrows():
        point = got.loc[(row.lane_id, row.pos_m, row.part)]
        # projected = network − netOffset; Z stays the height above the road
        assert point.x == pytest.approx(row.x_m - OFFSET[0], abs=1e-9)
        assert point.y == pytest.approx(row.y_m - OFFSET[1], abs=1e-9)
        assert point.z == row.source_height_m
    assert json.loads((out / MANIFEST_FILE).read_text())["srid"] == 7856


def test_corridor_keys_and_period_names():
    corridor = element_emission(periods=(0.0, 3600.0)).drop(
        columns=["edge", "lane_id", "pos_m", "length_m"]).assign(direction="north",
                                                                  source_m=5.0)
    corridor["source_m"] = np.tile([5.0, 5.0, 15.0, 15.0, 25.0, 25.0], 2)
    sources, levels = noisemodelling_tables(corridor)
    assert list(sources.columns[:3]) == ["PK", "DIRECTION", "SOURCE_M"]
    assert len(sources) == 6 and list(levels.PERIOD.unique()) == ["0", "3600"]
    # NoiseModelling's PERIOD is text: SUMO's time of the period's start [s]
    assert list(period_names([0.0, 3600.0, 86400.0, 0.5])) == ["0", "3600", "86400", "0.5"]


def test_bad_tables():
    emission = element_emission()
    with pytest.raises(InputError, match="missing column.*LW_63Hz_dB"):
        noisemodelling_tables(emission.drop(columns="LW_63Hz_dB"))
    with pytest.raises(InputError, match="no element key columns"):
        noisemodelling_tables(emission.drop(columns=["edge", "lane_id", "pos_m", "length_m"]))
    bad = emission.copy()
    bad.loc[3, "LW_500Hz_dB"] = np.nan
    with pytest.raises(InputError, match="LW_500Hz_dB: expected a level"):
        noisemodelling_tables(bad)


def test_a_band_without_energy_is_written_as_a_number():
    # element_emission.parquet has −inf in a band without energy; NoiseModelling needs a number
    emission = element_emission(periods=(0.0,))
    emission.loc[0, "LW_63Hz_dB"] = -np.inf
    _, levels = noisemodelling_tables(emission)
    assert np.isfinite(levels[list(HZ_COLUMNS)].to_numpy()).all()
    assert levels.HZ63.min() == SILENT_BAND_DB == -99.0


def test_cli_bad_input_one_line_exit_2(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    assert main(["export-noisemodelling", str(run), "--out", str(tmp_path / "nm")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(run / ELEMENT_EMISSION_FILE) in err[0]
    write_table(run / ELEMENT_EMISSION_FILE, element_emission(), {"seed": "1"})
    (run / "summary.json").write_text(json.dumps({"network": str(location_net(tmp_path))}))
    full = tmp_path / "full"
    full.mkdir()
    (full / "x.txt").write_text("")
    assert main(["export-noisemodelling", str(run), "--out", str(full)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(full) in err[0] and "empty folder" in err[0]
    assert sorted(p.name for p in full.iterdir()) == ["x.txt"]
    # the export itself: the three files, the run's metadata kept, nothing else left behind
    assert main(["export-noisemodelling", str(run), "--out", str(tmp_path / "nm")]) == 0
    assert "6 point sources, 2 periods (12 emission rows)" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "nm").iterdir()) == sorted(
        [SOURCES_GEOM_FILE, SOURCES_EMISSION_FILE, MANIFEST_FILE])
    assert json.loads((tmp_path / "nm" / MANIFEST_FILE).read_text())["run"]["seed"] == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full", "n.net.xml", "nm", "run"]


# --- a real SUMO run ------------------------------------------------------------------------
# A fork: a (0, 0, 0) → b (600, 0, 36) is a 6 % climb, then b → c (1200, 0, 36) and the branch
# b → d (1000, −400, 40); its <location> is given UTM 56 S with a net offset after netconvert
# (the projection only maps network to projected coordinates; SUMO drives the same). CNOSSOS-EU
# is defined per octave band, so its L_WA is the A-weighted sum of its octave powers
# (tests/test_element_emission.py) and the map's LWeq_dBA must come back from the export.
NODES = """<nodes>
  <node id="a" x="0" y="0" z="0"/>
  <node id="b" x="600" y="0" z="36"/>
  <node id="c" x="1200" y="0" z="36"/>
  <node id="d" x="1000" y="-400" z="40"/>
</nodes>
"""
EDGES = """<edges>
  <edge id="ab" from="a" to="b" numLanes="2" speed="22.22"/>
  <edge id="bc" from="b" to="c" numLanes="2" speed="22.22"/>
  <edge id="bd" from="b" to="d" numLanes="1" speed="16.67"/>
</edges>
"""
RUN_SCENARIO = """[scenario]
network = "n.net.xml"
duration_s = 150
step_s = 0.5
seed = 3
[trucks.bdouble]
preset = "b-double-9"
[cars.car]
[[flows]]
vehicle = "car"
vehs_per_hour = 900
from = "ab"
to = "bc"
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 240
from = "ab"
to = "bd"
depart_speed_kmh = 60
[emission]
model = "cnossos"
[output]
period_s = 60
figures = false
noisemodelling = true
"""


@pytest.fixture(scope="module")
def projected_run(tmp_path_factory):
    import re

    from hvsumo.run import run_scenario
    from hvsumo.scenario import load_scenario
    from hvsumo.sumo.network import run_netconvert

    folder = tmp_path_factory.mktemp("nmrun")
    (folder / "n.nod.xml").write_text(NODES)
    (folder / "n.edg.xml").write_text(EDGES)
    run_netconvert(["--node-files", "n.nod.xml", "--edge-files", "n.edg.xml", "--lefthand",
                    "--offset.disable-normalization", "true", "-o", "n.net.xml"], cwd=folder)
    net = folder / "n.net.xml"
    text, n = re.subn(r'netOffset="[^"]*"', f'netOffset="{OFFSET[0]:.2f},{OFFSET[1]:.2f}"',
                      net.read_text(), count=1)
    text, m = re.subn(r'projParameter="[^"]*"', f'projParameter="{UTM56S}"', text, count=1)
    assert n == m == 1
    net.write_text(text)
    (folder / "s.toml").write_text(RUN_SCENARIO)
    return run_scenario(load_scenario(folder / "s.toml"), folder / "out", progress=False)


def _a_weighted_per_element(levels, geom, bands, keys):
    """10·lg Σ over parts and bands of 10^((L_k + A_k)/10) per (period, element) [dB(A)]."""
    joined = levels.merge(geom.drop(columns="geometry"), left_on="IDSOURCE", right_on="PK")
    joined["LA"] = octave_a_weighted_total(joined[list(bands)].to_numpy())
    return joined.groupby(keys).LA.apply(lambda v: float(energetic_sum(v.to_numpy())))


@pytest.mark.sumo
def test_a_runs_export_keeps_the_maps_energy_per_element_and_period(projected_run, tmp_path,
                                                                    capsys):
    run_dir = projected_run.out_dir
    assert projected_run.summary["outputs"]["noisemodelling"] == "noisemodelling"
    out = run_dir / "noisemodelling"
    geom, levels = read_tables(out)
    source_map = pd.read_csv(run_dir / "point_source_map.csv", comment="#")
    source_map = source_map[source_map.LWeq_dBA != 0].copy()
    # the map's periods of [output] period_s = 60 s: PERIOD is each one's start [s]
    assert sorted(levels.PERIOD.unique(), key=float) == \
        [str(int(s)) for s in sorted(source_map.period_start_s.unique())]
    assert len(source_map.period_start_s.unique()) == 3
    levels["period_start_s"] = levels.PERIOD.astype(float)
    # GeoJSON's numbers have 15 significant digits (GDAL): lane positions matched to 1 µm
    geom["POS_M"] = geom.POS_M.round(6)
    source_map["pos_m"] = source_map.pos_m.round(6)
    keys = ["period_start_s", "EDGE", "LANE_ID", "POS_M"]
    ours = _a_weighted_per_element(levels, geom, HZ_COLUMNS, keys)
    theirs = source_map.set_index(["period_start_s", "edge", "lane_id", "pos_m"]).LWeq_dBA
    assert len(ours) == len(theirs) > 100
    ours = ours.loc[theirs.index]  # every element and period of the map, and no other
    assert np.abs(ours.to_numpy() - theirs.to_numpy()).max() < 0.01
    # one source per element, part and source height (the cars' and the B-doubles' engines
    # at their own heights), at its height above the road, in EPSG:7856 at network − netOffset
    assert set(geom.PART) == {"rolling", "engine"} and geom.crs.to_epsg() == 7856
    elements = pd.read_parquet(run_dir / "element_emission.parquet")
    elements["pos_m"] = elements.pos_m.round(6)
    key = ["lane_id", "pos_m", "part", "source_height_m"]
    assert len(geom) == len(elements.drop_duplicates(key))
    assert geom.groupby("PART").HEIGHT_M.nunique().to_dict() == \
        elements.groupby("part").source_height_m.nunique().to_dict()
    first = elements.drop_duplicates(key).set_index(key)
    placed = geom.set_index(["LANE_ID", "POS_M", "PART", "HEIGHT_M"]).loc[first.index]
    np.testing.assert_allclose(placed.geometry.x, first.x_m - OFFSET[0], atol=1e-6)
    np.testing.assert_allclose(placed.geometry.y, first.y_m - OFFSET[1], atol=1e-6)
    np.testing.assert_allclose(placed.geometry.z, first.index.get_level_values(3), atol=1e-12)
    np.testing.assert_allclose(placed.Z_ROAD_M, first.z_m, atol=1e-9)
    # the command writes the same tables from the run folder
    again = tmp_path / "again"
    assert main(["export-noisemodelling", str(run_dir), "--out", str(again)]) == 0
    assert "in EPSG:7856" in capsys.readouterr().out
    assert (again / SOURCES_EMISSION_FILE).read_text() == \
        (out / SOURCES_EMISSION_FILE).read_text()
    assert (again / SOURCES_GEOM_FILE).read_text() == (out / SOURCES_GEOM_FILE).read_text()


def test_a_run_writing_into_its_folder_again_replaces_the_tables(tmp_path):
    # [output] noisemodelling = true in a run folder used before: replaced whole, nothing left
    net = location_net(tmp_path)
    write_noisemodelling(element_emission(periods=(0.0, 900.0)), tmp_path / "nm", net)
    (tmp_path / "nm" / "stale.txt").write_text("")
    write_noisemodelling(element_emission(periods=(0.0,)), tmp_path / "nm", net, replace=True)
    _, levels = read_tables(tmp_path / "nm")
    assert list(levels.PERIOD.unique()) == ["0"]
    assert sorted(p.name for p in (tmp_path / "nm").iterdir()) == sorted(
        [SOURCES_GEOM_FILE, SOURCES_EMISSION_FILE, MANIFEST_FILE])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["n.net.xml", "nm"]
