"""Every bad input ends in one line naming the file and key, exit status 2, no traceback.

Each case writes a broken scenario or profile and runs the CLI in-process (``hvsumo.cli.main``),
checking the exit status and that the one-line message names what was wrong.
"""

from pathlib import Path

import pytest

from hvsumo.cli import main

ROOT = Path(__file__).resolve().parents[1]
NET = (ROOT / "networks" / "mount_ousley" / "mount_ousley.net.xml").as_posix()

GOOD = f"""
[scenario]
name = "test"
network = "{NET}"
duration_s = 60
step_s = 0.5
seed = 1
[trucks.bdouble]
preset = "b-double-9"
[cars.car]
[[flows]]
vehicle = "bdouble"
number = 1
depart_speed_kmh = 100
"""


def _edit(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new, 1)


def _grid(keys: str, before: str = "") -> str:
    """GOOD with a [[receiver_grids]] table of *keys* (and *before* it)."""
    return f'{GOOD}{before}[[receiver_grids]]\nname = "g"\n{keys}\n'


SCENARIO_CASES = {
    "grid spacing zero": (_grid("spacing_m = 0\nbbox_m = [0, 0, 100, 100]"),
                          "receiver_grids[0].spacing_m: expected a spacing > 0 m"),
    "grid bbox inverted": (_grid("spacing_m = 10\nbbox_m = [100, 0, 0, 100]"),
                           "receiver_grids[0].bbox_m: [100.0, 0.0, 0.0, 100.0] is empty or "
                           "inverted"),
    "grid bbox empty": (_grid("spacing_m = 10\nbbox_m = [0, 50, 100, 50]"),
                        "receiver_grids[0].bbox_m: [0.0, 50.0, 100.0, 50.0] is empty"),
    "grid bbox and buffer": (_grid("spacing_m = 10\nbbox_m = [0, 0, 9, 9]\nbuffer_m = 5"),
                             "receiver_grids[0].bbox_m: expected exactly one of bbox_m"),
    # 2001 × 601 points at 1 m: over the limit of 100,000 (hvsumo.run.noise_maps.MAX_GRID_POINTS)
    "grid too large": (_grid("spacing_m = 1\nbbox_m = [0, 0, 2000, 600]"),
                       "receiver_grids[0].spacing_m: 1 m gives 1,202,601 points, more than "
                       "100,000 (about "),
    "grid slices across hours": (_grid("spacing_m = 10\nbbox_m = [0, 0, 100, 100]",
                                       "[output]\nperiod_s = 700\n"),
                                 "output.period_s: 700 s with receiver_grids; expected a "
                                 "divisor of 3600 s"),
    "toml syntax": (_edit('name = "test"', 'name = "test'), "TOML syntax error"),
    "unknown top-level table": (GOOD + "[outputs]\n", "unknown key (did you mean 'output'?)"),
    "unknown scenario key": (_edit("seed = 1", "sed = 1"),
                             "scenario.sed: unknown key (did you mean 'seed'?)"),
    "duration wrong type": (_edit("duration_s = 60", 'duration_s = "60"'),
                            "scenario.duration_s: expected a duration > 0 s"),
    "duration zero": (_edit("duration_s = 60", "duration_s = 0"),
                      "scenario.duration_s: expected a duration > 0 s"),
    "step negative": (_edit("step_s = 0.5", "step_s = -1"), "scenario.step_s: expected a step"),
    "seed float": (_edit("seed = 1", "seed = 1.5"), "scenario.seed: expected an integer"),
    "missing network file": (_edit(NET, "nowhere.net.xml"), "scenario.network: network"),
    "network and profile": (_edit("seed = 1", 'seed = 1\nprofile = "p.csv"'),
                            "exactly one of 'network'"),
    "missing profile file": (_edit(f'network = "{NET}"', 'profile = "nowhere.csv"'),
                             "scenario.profile: profile 'nowhere.csv' not found"),
    "step_method unknown": (_edit("seed = 1", 'seed = 1\nstep_method = "rk4"'),
                            "scenario.step_method: expected 'euler' or 'ballistic'"),
    "unknown preset": (_edit('preset = "b-double-9"', 'preset = "b-dubble-9"'),
                       "trucks.bdouble.preset: unknown truck preset 'b-dubble-9' "
                       "(did you mean 'b-double-9'?)"),
    "unknown truck field": (_edit('preset = "b-double-9"', 'preset = "b-double-9"\nmas_kg = 1'),
                            "trucks.bdouble.mas_kg: unknown key (did you mean 'mass_kg'?)"),
    "non-physical mass": (_edit('preset = "b-double-9"', 'preset = "b-double-9"\nmass_kg = -5'),
                          "trucks.bdouble.mass_kg: expected > 0, got -5"),
    "efficiency above one": (_edit('preset = "b-double-9"',
                                   'preset = "b-double-9"\nefficiency = 1.5'),
                             "trucks.bdouble.efficiency: expected in (0, 1]"),
    "one axle": (_edit('preset = "b-double-9"', 'preset = "b-double-9"\naxles = 1'),
                 "trucks.bdouble.axles: expected a whole number ≥ 2"),
    "negative drag": (_edit('preset = "b-double-9"', 'preset = "b-double-9"\ndrag_area_m2 = -1'),
                      "trucks.bdouble.drag_area_m2: expected ≥ 0"),
    "unknown car attribute": (_edit("[cars.car]", "[cars.car]\nspeedfactor = 1.1"),
                              "cars.car.speedfactor: unknown key (did you mean 'speedFactor'?)"),
    "flow unknown vehicle": (_edit('vehicle = "bdouble"', 'vehicle = "bdoubel"'),
                             "flows[0].vehicle: unknown vehicle type 'bdoubel' "
                             "(did you mean 'bdouble'?)"),
    "flow number and rate": (_edit("number = 1", "number = 1\nvehs_per_hour = 10"),
                             "flows[0]: expected exactly one of 'number' or 'vehs_per_hour'"),
    "flow begins after the end": (_edit("number = 1", "number = 1\nbegin_s = 100"),
                                  "flows[0].begin_s: expected a time in [0, duration_s = 60) s"),
    "no flows": (GOOD.split("[[flows]]")[0], "flows: expected at least one [[flows]] table"),
    "bad trace extension": (GOOD + '[output]\ntrace = "trace.xlsx"\n',
                            "output.trace: expected a file name ending in .parquet or .csv"),
    "point spacing zero": (GOOD + "[output]\npoint_spacing_m = 0\n",
                           "output.point_spacing_m: expected in [0.5, 1000] m"),
    "noisemodelling not a boolean": (GOOD + '[output]\nnoisemodelling = "yes"\n',
                                     "output.noisemodelling: expected"),
    # issue 10.1: a typo'd key is reported as the typo, not as the key it misses
    "typo of a required scenario key": (_edit("duration_s = 60", "durration_s = 60"),
                                        "scenario.durration_s: unknown key "
                                        "(did you mean 'duration_s'?)"),
    "typo of a flow key": (_edit("number = 1", "numbr = 1"),
                           "flows[0].numbr: unknown key (did you mean 'number'?)"),
    "typo of the preset key": (_edit('preset = "b-double-9"', 'prest = "b-double-9"'),
                               "trucks.bdouble.prest: unknown key"),
    "typo of an output key": (GOOD + "[output]\npoint_spacing = 5\ntrace = 3\n",
                              "output.point_spacing: unknown key "
                              "(did you mean 'point_spacing_m'?)"),
    "hourly rates not numbers": (_edit("number = 1", 'vehs_per_hour = [10, "x"]'),
                                 "flows[0].vehs_per_hour: expected a rate in (0, 20000] veh/h, "
                                 "or a list of hourly rates"),
    "hourly rates all zero": (_edit("number = 1", "vehs_per_hour = [0, 0]"),
                              "flows[0].vehs_per_hour: expected a rate"),
    "heavy lanes not indices": (_edit("seed = 1", "seed = 1\nheavy_vehicle_lanes = [-1]"),
                                "scenario.heavy_vehicle_lanes: expected a list of lane indices"),
    "unknown emission model": (GOOD + '[emission]\nmodel = "harmonoise"\n',
                               "emission.model: expected 'nord2000' or 'cnossos'"),
    "emission key typo": (GOOD + '[emission]\nmodle = "cnossos"\n',
                          "emission.modle: unknown key (did you mean 'model'?)"),
    "cnossos coefficient set": (GOOD + '[emission]\ncoefficients = "2020"\n',
                                "emission.coefficients: expected '2015' or '2021'"),
    # issue 21: the heights of the rolling and engine sources by vClass
    "source height of an unknown vclass": (
        GOOD + '[emission.source_heights]\ntruk = {engine_m = 3}\n',
        "emission.source_heights.truk: not a SUMO vClass hvsumo hears (did you mean 'truck'?)"),
    "source height negative": (GOOD + '[emission.source_heights]\nbus = {engine_m = -1}\n',
                               "emission.source_heights.bus.engine_m: expected a height in "
                               "[0, 6] m above the road, got -1"),
    "source height key typo": (GOOD + '[emission.source_heights]\nbus = {engin_m = 1}\n',
                               "emission.source_heights.bus.engin_m: unknown key "
                               "(did you mean 'engine_m'?)"),
    # issue 21: barriers, buildings, ground areas (the "Bad input")
    "barrier of one point": (GOOD + '[[barriers]]\nxy_m = [[0, 10]]\nheight_m = 4\n',
                             "barriers[0].xy_m: expected a polyline of at least 2 points"),
    "barrier negative height": (GOOD + '[[barriers]]\nxy_m = [[0, 10], [50, 10]]\n'
                                'height_m = -4\n', "barriers[0].height_m: expected a height in "
                                "(0, 500] m above the ground, got -4"),
    "barrier height and top": (GOOD + '[[barriers]]\nxy_m = [[0, 10], [50, 10]]\nheight_m = 4\n'
                               'top_z_m = 9\n', "barriers[0]: expected one of height_m"),
    "barrier tops per point": (GOOD + '[[barriers]]\nxy_m = [[0, 10], [50, 10]]\n'
                               'top_z_m = [9, 9, 9]\n', "barriers[0].top_z_m: expected one "
                               "height [m] or one per point (2)"),
    "corridor barrier backwards": (GOOD + '[[barriers]]\nfrom_chainage_m = 300\n'
                                   'to_chainage_m = 100\noffset_m = 10\nheight_m = 4\n',
                                   "barriers[0].to_chainage_m: expected 0 ≤ from_chainage_m < "
                                   "to_chainage_m"),
    "corridor barrier without offset": (GOOD + '[[barriers]]\nfrom_chainage_m = 100\n'
                                        'to_chainage_m = 300\nheight_m = 4\n',
                                        "barriers[0].offset_m: missing"),
    "barrier key typo": (GOOD + '[[barriers]]\nxy_m = [[0, 10], [50, 10]]\nheigth_m = 4\n',
                         "barriers[0].heigth_m: unknown key (did you mean 'height_m'?)"),
    "building not closed": (GOOD + '[[buildings]]\nfootprint_m = [[0, 30], [20, 30], [40, 30]]'
                            '\nheight_m = 6\n', "buildings[0].footprint_m: is not closed"),
    "building self-intersecting": (GOOD + '[[buildings]]\nfootprint_m = [[0, 30], [20, 50], '
                                   '[20, 30], [0, 50]]\nheight_m = 6\n',
                                   "buildings[0].footprint_m: intersects itself"),
    "building without height": (GOOD + '[[buildings]]\nfootprint_m = [[0, 30], [20, 30], '
                                '[20, 50]]\n', "buildings[0].height_m: missing"),
    "ground area G above one": (GOOD + '[[ground_areas]]\npolygon_m = [[0, 30], [20, 30], '
                                '[20, 50]]\nground_factor = 1.2\n',
                                "ground_areas[0].ground_factor: expected G in [0, 1]"),
    "ground areas with three G": (GOOD + '[propagation]\nground_factor = [0, 1, 1]\n'
                                  '[[ground_areas]]\npolygon_m = [[0, 30], [20, 30], [20, 50]]'
                                  '\nground_factor = 1\n', "propagation.ground_factor: with "
                                  "ground areas expected one G"),
    "ground method": (GOOD + '[propagation]\nground_method = "simple"\n',
                      "propagation.ground_method: expected 'general'"),
    "missing DEM": (GOOD + '[propagation]\nterrain = "nowhere.tif"\n',
                    "propagation.terrain: DEM 'nowhere.tif' not found"),
    "noise map with a barrier": (GOOD + '[[barriers]]\nxy_m = [[0, 10], [50, 10]]\n'
                                 'height_m = 4\n[[receiver_grids]]\nname = "g"\nspacing_m = 10\n'
                                 'buffer_m = 100\n',
                                 "receiver_grids: the noise maps are over flat open ground "
                                 "only"),
    "missing barriers file": (GOOD + '[propagation]\nbarriers_file = "walls.gpkg"\n',
                              "propagation.barriers_file: GIS file 'walls.gpkg' not found"),
    # issue 13: the descent's values
    "negative engine brake": (_edit('preset = "b-double-9"',
                                    'preset = "b-double-9"\nengine_brake_kw = -5'),
                              "trucks.bdouble.engine_brake_kw: expected ≥ 0, got -5"),
    "engine brake share above one": (_edit("seed = 1", "seed = 1\nengine_brake_share = 1.5"),
                                     "scenario.engine_brake_share: expected a share in [0, 1]"),
    "descent speed zero": (_edit("seed = 1", "seed = 1\nheavy_descent_speed_kmh = 0"),
                           "scenario.heavy_descent_speed_kmh: expected a speed in (0, 200]"),
    "flow direction": (_edit("number = 1", 'number = 1\ndirection = "east"'),
                       "flows[0].direction: expected 'north' or 'south'"),
    # issue 11: receivers and propagation, checked as every other table
    "receiver key typo": (GOOD + '[[receivers]]\nname = "a"\nchainage_m = 10\noffst_m = 20\n',
                          "receivers[0].offst_m: unknown key (did you mean 'offset_m'?)"),
    "receiver twice": (GOOD + ('[[receivers]]\nname = "a"\nchainage_m = 10\noffset_m = 20\n'
                               * 2), "receivers: the name 'a' is used twice"),
    "receiver on the road": (GOOD + '[[receivers]]\nname = "a"\nchainage_m = 10\n'
                             'offset_m = 0.2\n', "receivers[0].offset_m: expected a lateral"),
    "receiver both ways": (GOOD + '[[receivers]]\nname = "a"\nchainage_m = 10\nx_m = 1\n'
                           'y_m = 2\nz_m = 3\n', "receivers[0].chainage_m: is given with x_m"),
    "receiver without z": (GOOD + '[[receivers]]\nname = "a"\nx_m = 1\ny_m = 2\n',
                           "receivers[0].z_m: missing; expected a network coordinate"),
    "receiver line offsets": (GOOD + '[[receiver_lines]]\nname = "l"\nchainage_m = 10\n'
                              'offsets_m = [20, 0.5]\n',
                              "receiver_lines[0].offsets_m: expected a list of lateral"),
    "receiver line typo": (GOOD + '[[receiver_lines]]\nname = "l"\nchainage_m = 10\n'
                           'offset_m = [20]\n',
                           "receiver_lines[0].offset_m: unknown key (did you mean 'offsets_m'?)"),
    "receiver line name clash": (GOOD + '[[receivers]]\nname = "l_+20m"\nchainage_m = 10\n'
                                 'offset_m = 20\n[[receiver_lines]]\nname = "l"\n'
                                 'chainage_m = 10\noffsets_m = [20]\n',
                                 "receivers: the name 'l_+20m' is used twice"),
    "ground factor": (GOOD + "[propagation]\nground_factor = 1.5\n",
                      "propagation.ground_factor: expected G in [0, 1]"),
    "start time not a clock": (_edit("seed = 1", 'seed = 1\nstart_time = "25:00"'),
                               'scenario.start_time: expected a time of day "HH:MM"'),
}


@pytest.mark.parametrize("text, message", SCENARIO_CASES.values(), ids=SCENARIO_CASES.keys())
def test_bad_scenario(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err and message in err
    # nothing written (the folder, and SUMO's, made empty before the check)
    assert not [p for p in (tmp_path / "out").rglob("*") if p.is_file()]


PROFILE_CASES = {
    "empty": ("", "empty profile"),
    "non-numeric": ("start_m,end_m,grade_pct\n0,100,steep\n", "line 2: non-numeric"),
    "gap": ("start_m,end_m,grade_pct\n0,100,1\n150,200,1\n", "line 3: gap between segments"),
    "too steep": ("start_m,end_m,grade_pct\n0,100,45\n", "expected |grade| ≤ 30 %"),
}


@pytest.mark.parametrize("text, message", PROFILE_CASES.values(), ids=PROFILE_CASES.keys())
def test_bad_profile(tmp_path, capsys, text, message):
    path = tmp_path / "profile.csv"
    path.write_text(text)
    assert main(["profile", "--grade-profile", str(path), "--out", str(tmp_path / "p.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and message in err


def test_missing_files(tmp_path, capsys):
    assert main(["run", str(tmp_path / "none.toml")]) == 2
    assert "scenario file not found" in capsys.readouterr().err
    assert main(["profile", "--grade-profile", str(tmp_path / "none.csv")]) == 2
    assert "profile file not found" in capsys.readouterr().err


@pytest.mark.parametrize("option, message", [
    (["--v0-kmh", "250"], "--v0-kmh: expected a speed in [0, 200] km/h, got 250"),
    (["--step-m", "0"], "--step-m: expected a step in (0, 50] m, got 0"),
])
def test_bad_profile_options(tmp_path, capsys, option, message):
    assert main(["profile", *option, "--out", str(tmp_path / "p.csv")]) == 2
    assert message in capsys.readouterr().err


def test_unknown_preset_on_the_command_line(capsys):
    assert main(["profile", "--truck", "road-train"]) == 2
    assert "unknown truck preset 'road-train'" in capsys.readouterr().err


def test_output_folder_that_cannot_be_written(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["profile", "--out", str(blocker / "sub" / "p.csv")]) == 2
    assert "output folder cannot be written" in capsys.readouterr().err


@pytest.mark.parametrize("command", [[], ["run"], ["profile"], ["compare"], ["presets"],
                                     ["build-network"], ["batch"]])
def test_help_texts(capsys, command):
    with pytest.raises(SystemExit) as done:
        main([*command, "--help"])
    assert done.value.code == 0 and "usage: hvsumo" in capsys.readouterr().out


@pytest.mark.parametrize("net_text, message", [
    ("garbage", "not a SUMO .net.xml (SAXParseException"),
    ("<net><edge id='x'/></net>", "not a SUMO .net.xml (KeyError: 'version')"),
])
def test_network_that_is_not_a_sumo_net(tmp_path, capsys, net_text, message):
    (tmp_path / "bad.net.xml").write_text(net_text)
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace(NET, "bad.net.xml"))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.net.xml" in err and message in err


@pytest.mark.sumo
def test_sumo_refusing_the_demand_surfaces_its_message(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace("[cars.car]", '[cars.car]\naccel = "fast"'))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "SUMO refused the run: Error: Invalid Car-Following-Model Attribute accel" in err


def test_run_into_a_folder_that_cannot_be_written(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    path = tmp_path / "s.toml"
    path.write_text(GOOD)
    assert main(["run", str(path), "--out", str(tmp_path / "file" / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "output folder cannot be written" in err


@pytest.mark.sumo
def test_heavy_vehicle_lane_not_on_the_road(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(_edit("seed = 1", "seed = 1\nheavy_vehicle_lanes = [0, 4]"))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err
    assert "scenario.heavy_vehicle_lanes: lane 4 is not on the road; expected lane indices 0 to 1" \
        in err
    # refused in SUMO's stepping process, after Figure 1 was drawn: nothing of the run is left
    # in sumo/ but the route file and SUMO's logs
    left = {p.name for p in (tmp_path / "out" / "sumo").iterdir()}
    assert left <= {"routes.rou.xml", "sumo.log", "sumo.start.log"}, left
    assert not list((tmp_path / "out").glob("*.png"))


def test_southbound_flow_on_a_one_way_network(tmp_path, capsys):
    # a flow against the chainage needs the opposite carriageway (build-network --two-way)
    (tmp_path / "flat.csv").write_text("start_m,end_m,grade_pct\n0,500,0\n")
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace(f'network = "{NET}"', 'profile = "flat.csv"')
                    .replace("number = 1", 'number = 1\ndirection = "south"'))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "flows[0].direction: 'south', but the network has no " \
        "opposite carriageway" in err


@pytest.mark.parametrize("receiver, message", [
    ('chainage_m = 5200\noffset_m = 20', "receivers[0].chainage_m: 5200 m is beyond the road; "
     "expected at most 5000 m"),
    # the bundled net's road starts at chainage 0 on the flat, at its lowest point
    ('x_m = 100\ny_m = 30\nz_m = -50', "receivers[0].z_m: -50 m is not above the road surface"),
])
def test_receiver_off_the_road(tmp_path, capsys, receiver, message):
    # placed against the network before SUMO runs: one line, exit status 2, no outputs
    path = tmp_path / "s.toml"
    path.write_text(GOOD + f'[[receivers]]\nname = "house"\n{receiver}\n')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and message in err, err
    assert not (tmp_path / "out" / "sumo" / "fcd.parquet").exists()
