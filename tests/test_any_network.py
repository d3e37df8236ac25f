"""hvsumo on a network that is not one road: a main road with an on-ramp merge and a fork at one
signalised junction, grades from the nodes' z (plain XML → netconvert).

Nodes: a (0, 0, 0) → b (1000, 0, 60) is a 6 % climb to the traffic light at b, where the on-ramp
r (400, −300, 10) → b (7.5 %) merges and the road forks to d (2000, 0, 100; 4 %) and
e (1800, −400, 70; 1.1 %).
"""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hvsumo.dynamics import AccelerationCoefficients, full_throttle_step
from hvsumo.pointsources import LANE_VALUE, LaneCrossings, LaneElements
from hvsumo.run import run_scenario
from hvsumo.scenario import load_scenario
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.network import run_netconvert
from hvsumo.trace import NETWORK_TRACE_COLUMNS

NODES = """<nodes>
  <node id="a" x="0" y="0" z="{z0}"/>
  <node id="r" x="400" y="-300" z="{z1}"/>
  <node id="b" x="1000" y="0" z="{z2}" type="traffic_light"/>
  <node id="d" x="2000" y="0" z="{z3}"/>
  <node id="e" x="1800" y="-400" z="{z4}"/>
</nodes>
"""
EDGES = """<edges>
  <edge id="ab" from="a" to="b" numLanes="2" speed="22.22"/>
  <edge id="rb" from="r" to="b" numLanes="1" speed="16.67"/>
  <edge id="bd" from="b" to="d" numLanes="2" speed="22.22"/>
  <edge id="be" from="b" to="e" numLanes="1" speed="16.67"/>
</edges>
"""
SCENARIO = """[scenario]
name = "a merge and a fork at a traffic light"
network = "{net}"
duration_s = {duration}
step_s = 0.5
seed = 1

[trucks.bdouble]
preset = "b-double-9"
[cars.car]

[[flows]]
vehicle = "car"
vehs_per_hour = 600
from = "ab"
to = "bd"
[[flows]]
vehicle = "car"
vehs_per_hour = 300
from = "rb"
to = "be"
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 120
from = "ab"
to = "be"
depart_speed_kmh = 60
[[flows]]
vehicle = "bdouble"
vehs_per_hour = 60
from = "rb"
to = "bd"
depart_speed_kmh = 40

[output]
geopackage = true
{receivers}"""
RECEIVERS = """
[[receivers]]
name = "junction"
x_m = 1000
y_m = 40
z_m = 61.5
[[receivers]]
name = "ramp"
x_m = 450
y_m = -230
z_m = 18
[[receivers]]
name = "by_chainage"
chainage_m = 100
offset_m = 20
[[receiver_lines]]
name = "line"
chainage_m = 100
offsets_m = [20, 50]
"""


def build(directory, z=(0, 10, 60, 100, 70)):
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "n.nod.xml").write_text(NODES.format(**{f"z{k}": v for k, v in enumerate(z)}))
    (directory / "n.edg.xml").write_text(EDGES)
    run_netconvert(["--node-files", "n.nod.xml", "--edge-files", "n.edg.xml", "--lefthand",
                    "--offset.disable-normalization", "true", "-o", "n.net.xml"], cwd=directory)
    return directory / "n.net.xml"


def scenario_file(directory, net, duration=300, receivers="", name="branched.toml"):
    path = directory / name
    path.write_text(SCENARIO.format(net=net.name, duration=duration, receivers=receivers))
    return load_scenario(path)


@pytest.fixture(scope="module")
def net(tmp_path_factory):
    return build(tmp_path_factory.mktemp("branched"))


@pytest.fixture(scope="module")
def run(net):
    return run_scenario(scenario_file(net.parent, net), net.parent / "out", progress=False)


def test_layout_of_a_branched_network(net):
    layout = NetworkLayout.from_net(net)
    assert not layout.corridor and layout.has_elevation
    assert layout.roads == ("ab", "bd", "be", "rb", ":b")  # normal edges, then the junction
    lanes = layout.network
    internal = [k for k, lane in enumerate(lanes.lane_ids) if lane.startswith(":b_")]
    assert internal and {layout.roads[r] for r in lanes.road[internal]} == {":b"}
    start, ratio, lane, road = layout.lane_table(["ab_1", ":b_0_0", "nowhere_0"])
    assert road.dtype == np.int32 and lane.tolist() == [1, 0, -1]
    assert start[0] == 0.0 and ratio[0] == pytest.approx(990.84 / 992.66, abs=1e-4)
    assert np.isnan(start[2])


def test_the_corridor_network_keeps_its_road():
    path = Path(__file__).resolve().parents[1] / "networks" / "mount_ousley" / \
        "mount_ousley.net.xml"
    layout = NetworkLayout.from_net(path)
    assert layout.corridor and layout.roads == ("north", "south") and layout.network is None
    assert layout.lane_table([f"{layout.route_edges[0]}_0"])[3].dtype == np.int32


def test_lane_crossings_across_lanes_and_lane_changes():
    """A vehicle from lane 0 (25 m, 3 elements) over lane 1 (5 m, 1 element) onto lane 2 (30 m,
    3 elements), then across to lane 3 (lane 2's neighbour on the same edge): every source it
    passes is crossed once, at the time its front reaches it."""
    elements = LaneElements(10.0, [25.0, 5.0, 30.0, 30.0])
    assert elements.count.tolist() == [3, 1, 3, 3] and len(elements) == 10
    crossings = LaneCrossings(elements, [0, 1, 2, 2], ("speed_kmh",))
    v = 10.0  # m/s, 1 s steps: plan positions along the route 0, 10, 20, …
    route = [(0, 0.0), (0, 10.0), (0, 20.0), (1, 0.0), (2, 5.0), (2, 15.0),
             (3, 25.0)]
    seen = []
    for t, (lane, pos) in enumerate(route):
        virtual = elements.virtual(np.array([lane]), np.array([pos]))
        out = crossings.cross(float(t), np.array([0]), virtual,
                              {"speed_kmh": np.array([36.0]), LANE_VALUE: np.array([lane])})
        if out is not None:
            seen += list(zip(out[LANE_VALUE].tolist(), elements.element_of(out["source_m"]),
                             np.round(out["time_s"], 6), strict=True))
    elements_seen = [e for _, e, _ in seen]
    assert elements_seen == sorted(set(elements_seen))  # each once, in order
    # lane 0's three sources at 25/6, 25/2, 125/6 m; lane 1's at 2.5 m; lane 2's (via lane 3
    # after the lane change) at 5, 15, 25 m
    assert [int(e) for e in elements_seen] == [0, 1, 2, 3, 4, 5, 9]
    assert seen[0][2] == pytest.approx(25 / 6 / v)


@pytest.mark.sumo
def test_a_run_on_a_branched_network(run):
    """Collisions 0; the trace keyed by edge, lane and lane position; the map per lane element,
    internal lanes in the junction's road; every vehicle-step's energy in the map."""
    summary = run.summary
    assert summary["collisions"] == 0 and summary["teleports"] == 0
    out = run.out_dir
    trace = pd.read_parquet(out / "trace.parquet")
    assert list(trace.columns) == list(NETWORK_TRACE_COLUMNS)
    assert trace.lane_id.notna().all() and trace.lane_id.str.startswith(":b_").any()
    assert (trace.edge == trace.lane_id.str.rpartition("_")[0]).all()
    grades = trace[trace.edge == "ab"].grade_pct
    assert grades.median() == pytest.approx(6.06, abs=0.05)
    source_map = pd.read_csv(out / "point_source_map.csv", comment="#")
    assert {"edge", "lane_id", "pos_m", "road", "length_m", "x_m", "y_m", "z_m"} <= set(
        source_map.columns)
    assert set(source_map.road) == {"ab", "bd", "be", "rb", ":b"}
    assert (source_map.length_m <= 10.0 + 1e-9).all()
    # the emitted energy of every vehicle-step is in the map, on internal lanes too
    e_trace = (10 ** (trace.total_dBA / 10) * 0.5).sum()
    e_map = (10 ** (source_map.LWeq_dBA / 10) * source_map.period_covered_s).sum()
    assert e_map == pytest.approx(e_trace, rel=1e-9)
    sources = pd.read_parquet(out / "point_sources.parquet")
    assert not sources.duplicated(["vehicle_id", "lane_id", "pos_m"]).any()
    assert len(sources) == source_map.passbys.sum()
    import geopandas as gpd

    assert summary["figures"] == ["fig1_levels_vs_speed.png", "fig2_grade_speed.png",
                                  "fig3_contributions.png", "network_map.png"]
    lines = gpd.read_file(out / "run.gpkg", layer="point_source_map")
    assert len(lines) == len(source_map) and set(lines.geom_type) == {"LineString"}
    assert lines.geometry.length.to_numpy() == pytest.approx(source_map.length_m, abs=0.02)


def _coefficients(run):
    scenario = load_scenario(run.summary["scenario"]["file"])
    spec = scenario.trucks["bdouble"]
    return spec, AccelerationCoefficients.of(spec)


@pytest.mark.sumo
@pytest.mark.sumo
def test_engine_dominated_metres_are_the_lane_elements_lengths(run):
    """On a network that is not one road a crossed element stands for its own length (short
    internal lanes are one element each), so a vehicle's engine-dominated metres never exceed
    the road it drove by more than an element at either end (2 × the 10 m spacing)."""
    vehicles = pd.read_csv(run.out_dir / "vehicles.csv", comment="#")
    assert (vehicles.engine_dominated_m > 0).any()
    assert (vehicles.engine_dominated_m <= vehicles.route_m + 20.0).all()
    assert (vehicles.full_throttle_m <= vehicles.route_m + 1e-9).all()


def test_no_driven_truck_faster_than_full_throttle(run):
    """Every step of every plugin truck: its speed at most the full-throttle speed from its
    previous speed on its grade (SUMO's safe driving may only take speed away)."""
    spec, coefficients = _coefficients(run)
    trace = pd.read_parquet(run.out_dir / "trace.parquet")
    trucks = trace[trace.controlled].sort_values(["vehicle_id", "time_s"])
    previous = trucks.groupby("vehicle_id").shift(1)
    pairs = previous.time_s.notna().to_numpy()
    v0 = previous.speed_kmh.to_numpy()[pairs] / 3.6
    grade = previous.grade_pct.to_numpy()[pairs] / 100.0
    limit, _ = full_throttle_step(coefficients, v0, grade, 0.5, spec.max_speed)
    v1 = trucks.speed_kmh.to_numpy()[pairs] / 3.6
    assert len(v1) > 1000
    assert (v1 <= limit + 1e-6).all(), np.max(v1 - limit)


@pytest.mark.sumo
def test_a_truck_stopped_at_the_red_light_on_the_climb_pulls_away_at_full_throttle(run):
    """A plugin truck that stops at the traffic light's stop line on the 6 % climb (first in its
    lane: the light, not a queue, stopped it) pulls away at full throttle when it turns
    green: its speed after each of its first 10 steps is the full-throttle speed."""
    spec, coefficients = _coefficients(run)
    trace = pd.read_parquet(run.out_dir / "trace.parquet")
    lane_end = 992.66  # ab's lane length [m] (3-D)
    stopped = trace[trace.controlled & (trace.edge == "ab") & (trace.speed_kmh < 0.1)
                    & (trace.pos_m > lane_end - 2.0)]
    assert stopped.vehicle_id.nunique() >= 1
    pulled = 0
    for vid, rows in stopped.groupby("vehicle_id"):
        truck = trace[trace.vehicle_id == vid].sort_values("time_s").reset_index(drop=True)
        last_stop = truck.index[truck.time_s == rows.time_s.max()][0]
        away = truck.iloc[last_stop:last_stop + 11]
        assert away.grade_pct.iloc[0] > 5.0  # on the climb
        v0 = away.speed_kmh.to_numpy()[:-1] / 3.6
        expected, _ = full_throttle_step(coefficients, v0, away.grade_pct.to_numpy()[:-1] / 100,
                                         0.5, spec.max_speed)
        got = away.speed_kmh.to_numpy()[1:] / 3.6
        if away.full_throttle.iloc[1:].all():
            assert got == pytest.approx(expected, abs=1e-6)
            assert got[-1] > 1.0  # moving off
            pulled += 1
    assert pulled >= 1


@pytest.mark.sumo
def test_a_network_without_z_runs_flat_with_one_warning(tmp_path, capsys):
    net = build(tmp_path, z=(0, 0, 0, 0, 0))
    result = run_scenario(scenario_file(tmp_path, net, duration=60), tmp_path / "out",
                          progress=False)
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if "no elevation" in line]
    assert len(warnings) == 1
    skipped = [line for line in err.splitlines() if "is not one road" in line]
    assert len(skipped) == 1  # the figures along the chainage: one line
    trace = pd.read_parquet(result.out_dir / "trace.parquet")
    assert len(trace) and (trace.grade_pct.abs() < 1e-9).all()
    assert math.isfinite(trace.total_dBA.max())


@pytest.mark.sumo
def test_receivers_by_coordinates_on_a_branched_network(net, capsys):
    """Receivers by x, y, z work on any network (the lanes within the cut-off); those by
    chainage and the receiver lines are skipped in the one line that names what is
    corridor-only."""
    scenario = scenario_file(net.parent, net, duration=120, receivers=RECEIVERS,
                             name="receivers.toml")
    result = run_scenario(scenario, net.parent / "out_receivers", progress=False)
    err = capsys.readouterr().err
    skipped = [line for line in err.splitlines() if "is not one road" in line]
    assert len(skipped) == 1 and "receivers by chainage and receiver lines" in skipped[0]
    receivers = pd.read_csv(result.out_dir / "receivers.csv", comment="#")
    assert receivers.name.tolist() == ["junction", "ramp"]
    assert receivers.height_m.iloc[0] == pytest.approx(1.5, abs=0.01)  # above the junction
    assert (receivers.LAeq_dBA > 50).all() and (receivers.LAeq_dBA < 90).all()
    assert (receivers.heavy_passbys > 0).all()
    assert "cortn_LA10_1h_dBA" not in receivers  # CoRTN's estimate is along a road


def test_a_receiver_beyond_the_cut_off_is_an_error(net):
    from hvsumo.errors import InputError
    from hvsumo.run.receivers import place_receivers
    from hvsumo.scenario import Receiver

    layout = NetworkLayout.from_net(net)
    far = (Receiver(name="far", xyz_m=(5000.0, 5000.0, 10.0)),)
    with pytest.raises(InputError, match=r"far.*cutoff_m = 1000 m"):
        place_receivers(far, layout, "s.toml", cutoff_m=1000.0)
    near = place_receivers((Receiver(name="near", xyz_m=(500.0, 30.0, 40.0)),), layout)
    assert near.height_m.iloc[0] == pytest.approx(40.0 - 500 * 60 / 990.84, abs=0.05)  # ab: 6 %


def test_only_lanes_within_the_cut_off_are_tabulated(net):
    from hvsumo.run.receivers import ReceiverPass
    from hvsumo.scenario import PropagationSpec, Receiver

    layout = NetworkLayout.from_net(net)
    at = (Receiver(name="a", xyz_m=(100.0, 40.0, 20.0)),)
    heard = ReceiverPass(at, PropagationSpec(cutoff_m=100.0), layout, 0.5, ("car",),
                         source_heights={"car": (0.01, 0.30)})
    heard.build_tables()
    first, count = heard._bins
    tabulated = {layout.network.lane_ids[k] for k in np.flatnonzero(first >= 0)}
    assert tabulated == {"ab_0", "ab_1"}  # the ramp starts 500 m away
    table = heard._tables[0]
    bins = count[first >= 0].sum()
    assert table.shape == (2 * bins, 1, 8)  # the rolling and the engine height, bin by bin
    # the bins of ab beyond 100 m of the receiver are silent, at either height
    far = np.flatnonzero(first >= 0)[0]
    for h in (0, bins):
        assert table[h + first[far] + 300].max() == 0.0
        assert table[h + first[far] + 100].max() > 0.0


GRID = """[scenario]
name = "a 3 × 3 grid with traffic lights"
network = "grid.net.xml"
duration_s = 200
step_s = 0.5
seed = 3

[trucks.semi]
preset = "semi-6"
[cars.car]

[[flows]]
vehicle = "car"
vehs_per_hour = 600
from = "A0A1"
to = "C2C1"
[[flows]]
vehicle = "car"
vehs_per_hour = 400
from = "C0B0"
to = "A2B2"
[[flows]]
vehicle = "semi"
vehs_per_hour = 120
from = "A0B0"
to = "C1C2"

[[receivers]]
name = "middle"
x_m = 210
y_m = 210
z_m = 4
"""


@pytest.mark.sumo
def test_a_second_network_a_grid_of_traffic_lights(tmp_path, capsys):
    """A second, different network (netgenerate's 3 × 3 grid, 2 lanes, traffic lights, no z):
    turns at nine junctions, the same invariants as on the branched net."""
    import subprocess

    from hvsumo.sumo.install import sumo_binary, sumo_env

    subprocess.run([sumo_binary("netgenerate"), "--grid", "--grid.number", "3",
                    "--grid.length", "200", "--default.lanenumber", "2", "--tls.guess", "true",
                    "--no-turnarounds", "true", "-o", "grid.net.xml"], cwd=tmp_path,
                   env=sumo_env(), check=True, capture_output=True)
    (tmp_path / "grid.toml").write_text(GRID)
    result = run_scenario(load_scenario(tmp_path / "grid.toml"), tmp_path / "out",
                          progress=False)
    assert result.summary["collisions"] == 0
    err = capsys.readouterr().err
    assert sum("no elevation" in line for line in err.splitlines()) == 1
    out = result.out_dir
    trace = pd.read_parquet(out / "trace.parquet")
    source_map = pd.read_csv(out / "point_source_map.csv", comment="#")
    e_trace = (10 ** (trace.total_dBA / 10) * 0.5).sum()
    e_map = (10 ** (source_map.LWeq_dBA / 10) * source_map.period_covered_s).sum()
    assert e_map == pytest.approx(e_trace, rel=1e-9)
    assert source_map.road.str.startswith(":").sum() > 0  # junctions' rows
    sources = pd.read_parquet(out / "point_sources.parquet")
    assert not sources.duplicated(["vehicle_id", "lane_id", "pos_m"]).any()
    receivers = pd.read_csv(out / "receivers.csv", comment="#")
    assert receivers.height_m.iloc[0] == pytest.approx(4.0)
    assert 40 < receivers.LAeq_dBA.iloc[0] < 90


def test_flows_need_from_and_to_on_a_network_that_is_not_one_road(net, tmp_path):
    from hvsumo.errors import InputError
    from hvsumo.sumo.simulation import write_demand

    scenario = scenario_file(net.parent, net, name="demand.toml")
    routes = write_demand(scenario, {}, tmp_path / "r.rou.xml")
    text = routes.read_text()
    assert 'from="ab" to="be"' in text and "<route " not in text
    path = tmp_path / "corridor_flows.toml"
    path.write_text(SCENARIO.format(net=net, duration=60, receivers="")
                    .replace('from = "ab"\nto = "bd"\n', ""))
    with pytest.raises(InputError, match=r"flows\[0\]: the network is not one road; expected "
                                         r"'from' and 'to'"):
        write_demand(load_scenario(path), {}, tmp_path / "r2.rou.xml")
    path.write_text(SCENARIO.format(net=net, duration=60, receivers="")
                    .replace('to = "bd"\n', "", 1))
    with pytest.raises(InputError, match=r"flows\[0\]\.to: missing; 'from' and 'to' go together"):
        load_scenario(path)


@pytest.mark.sumo
def test_no_more_teleports_than_with_sumo_driving_the_trucks(net, run):
    """The same scenario with the trucks left to SUMO: hvsumo's trucks do not teleport more."""
    sumo = run_scenario(scenario_file(net.parent, net), net.parent / "out_sumo", trucks="sumo",
                        progress=False)
    assert run.summary["teleports"] <= sumo.summary["teleports"]
    assert sumo.summary["collisions"] == 0


def test_the_network_map_over_its_periods():
    from hvsumo.plots.maps import network_map_elements

    df = pd.DataFrame({"lane_id": ["a_0", "a_0", "b_0"], "pos_m": [0.0, 0.0, 0.0],
                       "period": [0, 1, 0], "period_covered_s": [100.0, 100.0, 100.0],
                       "LWeq_per_m_dBA": [80.0, 0.0, 70.0],
                       "heavy_energy_share": [0.5, 0.0, 1.0]})
    elements = network_map_elements(df)
    # a_0: 80 dB for half the run, silent for the other half
    assert elements.LWeq_per_m_dBA.tolist() == pytest.approx([80 - 10 * math.log10(2),
                                                              70 - 10 * math.log10(2)])
    assert elements.heavy_energy_share.tolist() == [0.5, 1.0]


def test_a_receiver_by_x_y_and_height_above_the_nearest_road(net, tmp_path):
    from hvsumo.errors import InputError
    from hvsumo.run.receivers import place_receivers

    path = tmp_path / "s.toml"
    body = SCENARIO.format(net=net, duration=60, receivers="")
    path.write_text(body + '[[receivers]]\nname = "h"\nx_m = 500\ny_m = 30\nheight_m = 4\n')
    receiver = load_scenario(path).receivers
    placed = place_receivers(receiver, NetworkLayout.from_net(net))
    assert placed.height_m.iloc[0] == 4.0
    assert placed.z_m.iloc[0] == pytest.approx(500 * 60 / 990.84 + 4.0, abs=0.05)
    path.write_text(body + '[[receivers]]\nname = "h"\nx_m = 500\ny_m = 30\nz_m = 40\n'
                    'height_m = 4\n')
    with pytest.raises(InputError, match=r"receivers\[0\]\.height_m: is given with z_m"):
        load_scenario(path)


def test_distance_along_route():
    """Along one edge the lane position's change (a lane change on the edge keeps it), onto
    the next edge and through the junction speed × step; never falling (a stop adds 0)."""
    from hvsumo.run.routes import distance_along_route, route_profile

    t = np.arange(7.0)
    edge = np.array(["ab", "ab", "ab", ":b_0", ":b_0", "bd", "bd"], dtype=object)
    pos = np.array([10.0, 20.0, 29.5, 3.0, 3.0, 4.0, 4.0])  # a stop on :b, then on bd
    speed = np.array([10.0, 10.0, 10.0, 4.0, 0.0, 1.0, 0.0])
    route = distance_along_route(t, edge, pos, speed)
    assert route.tolist() == [0.0, 10.0, 19.5, 23.5, 23.5, 24.5, 24.5]
    profile = route_profile(route, 0.06 * route, "r")
    assert profile.chainage_m.tolist() == [0.0, 10.0, 19.5, 23.5, 24.5]  # (no stop's repeats)
    assert np.allclose(profile.grades, 0.06)
    assert route_profile(np.zeros(3), np.zeros(3), "r") is None


@pytest.mark.sumo
def test_figures_2_3_along_each_trucks_own_route(run):
    """On a branched network Figures 2-3 follow the first truck of its type along its own route:
    the distance along it never falls, the analytic full-throttle speed on its route's grades
    is solved beside it, and both PNGs are written whole."""
    import matplotlib.image as mpimg

    from hvsumo.run.figures import FIGURE_2, FIGURE_3
    from hvsumo.run.routes import route_profile

    crossed = run.reference_trucks["bdouble"]
    assert crossed.vehicle_id.nunique() == 1 and {"route_m", "edge", "lane_id"} <= set(crossed)
    assert (np.diff(crossed.route_m) >= 0).all() and crossed.time_s.is_monotonic_increasing
    trace = pd.read_parquet(run.out_dir / "trace.parquet")
    mine = trace[trace.vehicle_id == crossed.vehicle_id.iloc[0]].sort_values("time_s")
    # the distance it drove: about its route's length (a), and its crossings' span
    from hvsumo.run.routes import distance_along_route

    route = distance_along_route(mine.time_s.to_numpy(), mine.edge.to_numpy(),
                                 mine.pos_m.to_numpy(), mine.speed_kmh.to_numpy() / 3.6)
    assert (np.diff(route) >= 0).all()
    assert crossed.route_m.iloc[-1] == pytest.approx(route[-1], abs=15.0)
    assert route[-1] > 1000  # up the 6 % climb and beyond the junction
    profile = route_profile(route, mine.z_m.to_numpy(), "route")
    assert profile.grade_at([500.0])[0] == pytest.approx(0.0606, abs=0.001)  # ab's 6 %
    for name in (FIGURE_2, FIGURE_3):
        image = mpimg.imread(run.out_dir / name)
        assert image.shape[0] > 400 and image.shape[1] > 800


def test_the_reference_trucks_recorded_while_sumo_steps_are_what_the_passes_find(
        net, tmp_path, monkeypatch):
    """Figures 2-3 drawn while SUMO steps (hvsumo.run.early_references) show what the passes
    would show: the first truck of each type that SUMO's stepping process recorded, decoded by
    the passes' own stages, has the same trace and crossings, to the last bit, as the passes'
    reference (RunResult.reference_trucks, from SUMO's FCD); and its figures are the run's."""
    from hvsumo.run.figure_jobs import ReferenceFigureFeed, RunFigures

    early, early_jobs = [], []
    feed_early, draw_early = ReferenceFigureFeed.early, RunFigures.draw_early

    def spy(self, routes):
        early.append((routes.traces(), routes.trucks()))
        feed_early(self, routes)

    def spy_job(self, job, *args):
        early_jobs.append(args[2])  # the truck type
        return draw_early(self, job, *args)

    monkeypatch.setattr(ReferenceFigureFeed, "early", spy)
    monkeypatch.setattr(RunFigures, "draw_early", spy_job)
    result = run_scenario(scenario_file(net.parent, net), tmp_path / "out", progress=False)
    assert early and early_jobs == ["bdouble"]  # recorded, and drawn while SUMO stepped
    trace = pd.read_parquet(result.out_dir / "trace.parquet")
    for traces, trucks in early:
        for type_id, crossed in trucks.items():
            pd.testing.assert_frame_equal(crossed, result.reference_trucks[type_id],
                                          check_exact=True)
            mine = traces[type_id]
            passes = trace[trace.vehicle_id == mine.vehicle_id.iloc[0]].sort_values("time_s")
            assert mine.time_s.tolist() == passes.time_s.tolist()
            for column in ("x_m", "y_m", "z_m", "speed_kmh", "grade_pct", "total_dBA"):
                assert mine[column].tolist() == passes[column].tolist(), column
    assert result.summary["figures"][:3] == ["fig1_levels_vs_speed.png",
                                             "fig2_grade_speed.png", "fig3_contributions.png"]
    assert not (result.out_dir / "sumo" / "early").exists()
    assert not list((result.out_dir / "sumo").glob("reference_*"))


@pytest.mark.sumo
def test_compare_on_a_branched_network(net):
    """`hvsumo compare` on a network that is not one road: per lane element (edge, lane_id,
    pos_m) both runs in both views, each element's grade, the summaries by grade class, the
    models per element, the receivers by coordinates (no CoRTN), and whole figures."""
    import json

    import matplotlib.image as mpimg

    from hvsumo.studies.compare import GRADE_CLASS_PCT, NETWORK_KEY, compare_scenario

    scenario = scenario_file(net.parent, net, duration=200, receivers=RECEIVERS,
                             name="compare.toml")
    out = net.parent / "compare"
    result = compare_scenario(scenario, out, progress=False)
    table = pd.read_csv(out / "comparison.csv", comment="#")
    assert list(table.columns[:3]) == list(NETWORK_KEY) and len(table) > 100
    assert not table.duplicated(list(NETWORK_KEY)).any()
    assert set(table.road) <= {"ab", "bd", "be", "rb", ":b"} and {"ab", "rb"} <= set(table.road)
    assert table.grade_pct.notna().all()
    on_ab = table[table.edge == "ab"]
    assert on_ab.grade_pct.median() == pytest.approx(6.06, abs=0.05)
    # the plugin's trucks are slower on the 6 % climb than the speed-limit model's
    assert (on_ab.heavy_mean_speed_kmh_plugin < on_ab.heavy_mean_speed_kmh_sumo).mean() > 0.9
    headline = json.loads((out / "comparison.json").read_text())
    assert headline["point_sources"] == len(table)
    assert headline["engine_dominated_m_plugin"] > headline["engine_dominated_m_sumo"]
    assert set(headline["rolling_overestimate_max_at"]) == set(NETWORK_KEY)
    classes = headline["by_grade"]
    assert sum(c["elements"] for c in classes) == len(table)
    assert all(c["grade_to_pct"] - c["grade_from_pct"] == GRADE_CLASS_PCT for c in classes)
    assert headline["models_by_grade"] and result.headline["by_grade"] == classes
    models = pd.read_csv(out / "models.csv", comment="#")
    assert list(models.columns[:3]) == list(NETWORK_KEY) and models.grade_pct.notna().all()
    receivers = pd.read_csv(out / "receivers_comparison.csv", comment="#")
    assert receivers.name.tolist() == ["junction", "ramp"]
    assert receivers.cortn_LAeq_1h_dBA.isna().all() and receivers.LAeq_dBA_plugin.gt(40).all()
    for name in ("comparison.png", "models.png", "receivers_comparison.png"):
        assert mpimg.imread(out / name).shape[0] > 400


@pytest.mark.sumo
def test_a_sumo_mode_fleet_study_on_a_branched_network(net):
    """`hvsumo batch` in sumo mode on a network that is not one road: each member's truck is
    measured along its own route (its distance driven, the route's steepest grade held over
    50 m, the crawl speed there), its cars' delay along theirs."""
    from hvsumo.studies.batch import run_batch
    from hvsumo.studies.study import load_study

    scenario_file(net.parent, net, duration=240, name="study_scenario.toml")
    study = net.parent / "study.toml"
    study.write_text('[study]\nname = "two trucks"\nmode = "sumo"\n'
                     'scenario = "study_scenario.toml"\ntruck_type = "bdouble"\nseeds = [1]\n'
                     '[[fleet]]\npreset = "b-double-9"\n[[fleet]]\npreset = "semi-6"\n')
    result = run_batch(load_study(study), net.parent / "study_out", workers=1, progress=False)
    df = result.results
    assert result.summary["runs"]["failed"] == 0 and len(df) == 2
    assert (df.route_max_grade_pct.round(1) == 6.0).all()  # ab's 6 % (its first truck's route)
    assert set(df.columns) >= {"route_m", "crawl_kmh_max_grade", "min_speed_kmh_max_grade"}
    assert not any(c.endswith("pct") and c.startswith("crawl_kmh_") for c in df.columns)
    assert (df.route_m > 1000).all() and df.reached_end.all()
    # the route's 6 % is where the B-double crawls: its speed there about its crawl speed
    b = df.set_index("member_id").loc["fleet-000-b-double-9"]
    assert b.min_speed_kmh_max_grade == pytest.approx(b.crawl_kmh_max_grade, abs=2.0)
    assert df.mean_speed_kmh.to_numpy() == pytest.approx(3.6 * df.route_m / df.time_s)
    assert (df.car_delay_s >= 0).all()
    assert (result.out_dir / "fleet.png").stat().st_size > 10_000


def test_a_routes_steepest_grade_and_the_cars_distances_along_their_routes():
    """The steepest grade held over 50 m (not a step through a junction), and the vectorised
    distances of many vehicles equal to each vehicle's own distance along its route."""
    from hvsumo.profile import GradeProfile
    from hvsumo.run.routes import distance_along_route
    from hvsumo.studies.results import _route_distances, route_max_grade_pct

    profile = GradeProfile(np.array([0.0, 300.0, 310.0, 700.0]),
                           np.array([0.0, 15.0, 16.5, 16.5]))  # 5 %, a 15 % step, flat
    assert route_max_grade_pct(profile) == 5.0
    rows = pd.DataFrame({
        "vehicle_id": ["a"] * 4 + ["b"] * 3, "time_s": [0, 1, 2, 3, 5, 6, 7.0],
        "edge": ["x", "x", ":j", "y", "y", "y", "z"], "pos_m": [5, 15, 2, 3, 40, 38, 1.0],
        "speed_kmh": [36, 36, 18, 18, 36, 0, 36.0]})
    expected = np.concatenate([distance_along_route(g.time_s, g.edge, g.pos_m,
                                                    g.speed_kmh / 3.6)
                               for _, g in rows.groupby("vehicle_id")])
    assert _route_distances(rows) == pytest.approx(expected)
    assert expected.tolist() == [0, 10, 15, 20, 0, 0, 10]


@pytest.mark.sumo
def test_the_element_emission_of_a_network_is_keyed_as_its_map(run):
    # the element emission's elements are the map's lane elements: the same keys and middles;
    # its A-weighted octave sum is the map's LWeq (the paper's third octaves go to octaves
    # that keep the A-weighted energy: hvsumo.octaves.third_octaves_to_octaves)
    from hvsumo.decibel import energetic_sum
    from hvsumo.octaves import octave_a_weighting
    from hvsumo.run.sinks import ELEMENT_BAND_COLUMNS

    elements = pd.read_parquet(run.out_dir / "element_emission.parquet")
    keys = ["period_start_s", "edge", "lane_id", "pos_m", "length_m"]
    level = energetic_sum(elements[list(ELEMENT_BAND_COLUMNS)].to_numpy()
                          + octave_a_weighting(), axis=1)
    ours = elements.assign(LA=level).groupby(keys).agg(
        LA=("LA", lambda x: float(energetic_sum(x.to_numpy()))), x_m=("x_m", "first"),
        y_m=("y_m", "first"), z_m=("z_m", "first"))
    source_map = run.point_source_map
    theirs = source_map[source_map.LWeq_dBA != 0].set_index(keys)
    assert len(ours) == len(theirs) and set(elements.part) == {"rolling", "engine"}
    ours = ours.loc[theirs.index]
    assert np.abs(ours.LA.to_numpy() - theirs.LWeq_dBA.to_numpy()).max() < 0.01
    for c in ("x_m", "y_m", "z_m"):
        np.testing.assert_allclose(ours[c].to_numpy(), theirs[c].to_numpy(), atol=1e-6)


@pytest.mark.sumo
def test_a_noise_map_around_edges_of_a_network(net):
    # a grid within 60 m of the edges "ab" and "bd" (every 20 m), on a network that is not one
    # road: its points lie within the buffer of those edges' lanes, off every lane (1.6 m), and
    # at a point that is also a receiver the energy path gives the receiver's LAeq (both hear
    # the lanes within [propagation] cutoff_m; 2 m elements, as tests/test_noise_maps.py)
    import shapely

    receivers = """
[[receivers]]
name = "at_node"
x_m = 600
y_m = 40
height_m = 4
[propagation]
cutoff_m = 400
[[receiver_grids]]
name = "edges"
spacing_m = 20
height_m = 4
buffer_m = 60
edges = ["ab", "bd"]
"""
    text = SCENARIO.format(net=net.name, duration=300, receivers=receivers).replace(
        "geopackage = true", "geopackage = true\npoint_spacing_m = 2\nperiod_s = 300")
    (net.parent / "grid.toml").write_text(text)
    out = run_scenario(load_scenario(net.parent / "grid.toml"), net.parent / "grid",
                       progress=False).out_dir
    grid = pd.read_parquet(out / "grid_levels.parquet")
    layout = NetworkLayout.from_net(net)
    lanes = layout.network
    chosen = shapely.MultiLineString([s[:, :2] for s, e in zip(lanes.shapes, lanes.edge_ids,
                                                               strict=True) if e in ("ab", "bd")])
    every = shapely.MultiLineString([s[:, :2] for s in lanes.shapes])
    points = shapely.points(grid[["x_m", "y_m"]].to_numpy())
    assert (shapely.distance(chosen, points) <= 60 + 1e-6).all()
    assert (shapely.distance(every, points) > 1.6).all() and len(grid) > 100
    row = grid[(grid.x_m == 600) & (grid.y_m == 40)]
    receiver = pd.read_csv(out / "receivers.csv", comment="#").set_index("name")
    assert row.LAeq_dBA.iloc[0] == pytest.approx(receiver.loc["at_node", "LAeq_dBA"], abs=0.05)
    # the points 4 m above the nearest road surface (any lane's), as the receiver
    assert row.z_m.iloc[0] == pytest.approx(receiver.loc["at_node", "z_m"], abs=1e-6)
