"""hvsumo.sumo.network: nets with slopes from a grade profile, and SUMO positions → chainage.

Expected numbers come from the profile itself (networks/mount_ousley/profile.csv: grades 0, 3.3,
8, 1.5, 8.6, 5 % at breakpoints 0, 450, 1400, 2800, 3300, 4300, 5000 m), from geometry (a lane's
3-D length is plan · √(1 + G²)), and from the SUMO facts in /work/shared/reference/sumo_notes.md
(checked again here against eclipse-sumo/libsumo 1.28.0).
"""

from __future__ import annotations

import argparse
import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest
import sumolib

from hvsumo.errors import InputError, SimulationError
from hvsumo.profile import GradeProfile
from hvsumo.sumo.install import sumo_binary
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.network import (
    _check_built,
    _specs,
    add_build_network_arguments,
    build_network,
    build_network_command,
    default_name,
    network_for_profile,
    read_plan_xy,
    run_netconvert,
)

ROOT = Path(__file__).resolve().parents[1]
OUSLEY_DIR = ROOT / "networks" / "mount_ousley"
OUSLEY_CSV = OUSLEY_DIR / "profile.csv"
SPEED = 100 / 3.6  # the net's speed limit [m/s]
TRUCK_M = 26.0  # a B-double's length [m]


@pytest.fixture(scope="module")
def profile() -> GradeProfile:
    return GradeProfile.from_csv(OUSLEY_CSV)


@pytest.fixture(scope="module")
def ousley_net(tmp_path_factory, profile) -> Path:
    """Mount Ousley rebuilt from its profile with the committed net's options."""
    return build_network(profile, tmp_path_factory.mktemp("ousley"), name="mount_ousley")


@pytest.fixture(scope="module")
def ousley_two_way(tmp_path_factory, profile) -> Path:
    """Mount Ousley in both directions, as committed (build-network --two-way)."""
    return build_network(profile, tmp_path_factory.mktemp("ousley2"), name="mount_ousley",
                         two_way=True)


@pytest.fixture(scope="module")
def layout(ousley_net) -> NetworkLayout:
    return NetworkLayout.from_net(ousley_net)


def _lane_slope(lane) -> float:
    """Grade of a straight lane from its 3-D shape: Δz / plan length [-]."""
    (x0, y0, z0), (x1, y1, z1) = lane.getShape3D()[0], lane.getShape3D()[-1]
    return (z1 - z0) / math.hypot(x1 - x0, y1 - y0)


# ---------------------------------------------------------------------------------------------
# the built net


def test_edges_follow_the_profile(ousley_net, profile):
    """Every edge: the profile's grade (to 1e-6, z written with 6 decimals), 2 lanes, 100 km/h,
    lane length = 3-D length plan·√(1 + G²) (sumo_notes.md: 'Lane length is the 3-D length'),
    left-hand traffic, and the route seg0…seg5 in order from x = 0 to 5000 m."""
    net = sumolib.net.readNet(str(ousley_net))
    edges = sorted(net.getEdges(withInternal=False), key=lambda e: e.getFromNode().getCoord()[0])
    assert [e.getID() for e in edges] == [f"seg{i}" for i in range(6)]
    plan = np.diff(profile.chainage_m)
    for i, edge in enumerate(edges):
        assert edge.getFromNode().getCoord()[0] == pytest.approx(profile.chainage_m[i], abs=1e-6)
        assert edge.getToNode().getCoord3D()[2] == pytest.approx(profile.elevation_m[i + 1],
                                                                 abs=1e-6)
        assert edge.getLaneNumber() == 2
        for lane in edge.getLanes():
            assert _lane_slope(lane) == pytest.approx(profile.grades[i], abs=1e-6)
            assert lane.getLength() == pytest.approx(plan[i] * math.hypot(1, profile.grades[i]),
                                                     abs=1e-5)
            assert lane.getSpeed() == pytest.approx(SPEED, abs=1e-6)
    assert 'lefthand="true"' in ousley_net.read_text()


def test_lane_length_is_3d_length(tmp_path):
    """500 m plan at 8 % → lane length 501.60 m (sumo_notes.md, 'Elevation and slope'):
    500·√(1 + 0.08²) = 501.5974 m; z is not smoothed although 8 % is near netconvert's 10 %."""
    net = build_network(GradeProfile.from_segments([0], [500], [8.0]), tmp_path, name="g8")
    lane = sumolib.net.readNet(str(net)).getEdge("seg0").getLane(0)
    assert lane.getLength() == pytest.approx(501.5974, abs=1e-4)
    assert round(lane.getLength(), 2) == 501.60
    assert lane.getShape3D()[-1][2] == pytest.approx(40.0, abs=1e-6)


def test_steep_grade_is_kept(tmp_path):
    """25 % (beyond netconvert's default 10 % max-grade, within the profile's 30 % limit) keeps
    z exactly and builds without warnings (we pass --geometry.max-grade 30 and the fix off)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        net = build_network(GradeProfile.from_segments([0, 100], [100, 200], [25.0, -25.0]),
                            tmp_path, name="steep")
    lanes = [sumolib.net.readNet(str(net)).getEdge(f"seg{i}").getLane(0) for i in (0, 1)]
    assert [_lane_slope(lane) for lane in lanes] == pytest.approx([0.25, -0.25], abs=1e-6)


def test_committed_net_matches_a_rebuild(ousley_two_way):
    """networks/mount_ousley/ is what build_network makes today: the same plain XML, and in the
    net the same edges, lanes, lengths, speeds and 3-D shapes (the header holds a date)."""
    ousley_net = ousley_two_way
    rebuilt_dir = ousley_net.parent
    for kind in ("nod", "edg"):
        assert ((OUSLEY_DIR / f"mount_ousley.{kind}.xml").read_text()
                == (rebuilt_dir / f"mount_ousley.{kind}.xml").read_text())
    committed = sumolib.net.readNet(str(OUSLEY_DIR / "mount_ousley.net.xml"), withInternal=True)
    rebuilt = sumolib.net.readNet(str(ousley_net), withInternal=True)

    def summary(net):
        return {lane.getID(): (lane.getLength(), lane.getSpeed(), lane.getShape3D())
                for edge in net.getEdges() for lane in edge.getLanes()}

    assert summary(committed) == summary(rebuilt)
    header = (OUSLEY_DIR / "mount_ousley.net.xml").read_text()[:2000]
    assert '<output-file value="mount_ousley.net.xml"/>' in header  # not the temporary name


# ---------------------------------------------------------------------------------------------
# the layout


def test_layout_of_mount_ousley(layout, profile):
    """Edge starts are the profile's breakpoints; ratio plan/lane = 1/√(1 + G²); the internal
    edge :n{i}_0 sits at breakpoint i with ratio 0 (its two shape points coincide: 0 m of plan
    in 0.10 m of lane, as netconvert builds it on a straight road)."""
    assert layout.route_edges == tuple(f"seg{i}" for i in range(6))
    assert layout.length_m == pytest.approx(5000.0, abs=1e-6)
    for i, edge in enumerate(layout.route_edges):
        assert layout.start_m[edge] == pytest.approx(profile.chainage_m[i], abs=1e-6)
        assert layout.ratio[edge] == pytest.approx(1 / math.hypot(1, profile.grades[i]), rel=1e-8)
    for i in range(1, 6):
        assert layout.start_m[f":n{i}_0"] == pytest.approx(profile.chainage_m[i], abs=1e-6)
        assert layout.ratio[f":n{i}_0"] == 0.0
    # 100 m of lane into seg2 (8 %) is 100/√1.0064 = 99.6815 m of plan past 1400 m
    got = layout.chainage(["seg2", ":n3_0", "seg0", "", "nowhere"], [100.0, 0.05, 7.0, 1, 1])
    np.testing.assert_allclose(got[:3], [1400 + 100 / math.sqrt(1.0064), 2800.0, 7.0], atol=1e-6)
    assert np.isnan(got[3:]).all()
    assert layout.chainage("seg1", 0.0) == pytest.approx(450.0)
    with pytest.raises(ValueError, match="2 road ids but 3 lane positions"):
        layout.chainage(["seg0", "seg1"], [1.0, 2.0, 3.0])


def test_layout_grade_profile(layout, profile):
    """The net's own elevations give back the profile (breakpoints and elevations to 1e-6 m,
    the net's precision)."""
    own = layout.grade_profile()
    np.testing.assert_allclose(own.chainage_m, profile.chainage_m, atol=1e-6)
    np.testing.assert_allclose(own.elevation_m, profile.elevation_m, atol=1e-6)
    np.testing.assert_allclose(own.grades, profile.grades, atol=1e-8)


def test_layout_rejects_missing_file(tmp_path):
    with pytest.raises(InputError, match="network file not found"):
        NetworkLayout.from_net(tmp_path / "none.net.xml")


# ---------------------------------------------------------------------------------------------
# driving in SUMO


def _start(net: Path, routes: Path, step_s: float) -> None:
    import libsumo

    libsumo.start([sumo_binary("sumo"), "-n", str(net), "-r", str(routes), "--no-step-log",
                   "--no-warnings", "--step-length", str(step_s)])


@pytest.fixture(scope="module")
def drive(layout, ousley_net, tmp_path_factory):
    """One libsumo run on Mount Ousley, step 0.05 s: a 26 m truck at 20 m/s over the whole road
    (lane 0), plus five 5 m cars at 1 m/s crossing each junction (lane 1, removed after 4 s, so
    there are samples on every 0.10 m internal lane). Returns one row per vehicle and step."""
    import libsumo

    folder = tmp_path_factory.mktemp("drive")
    net = sumolib.net.readNet(str(ousley_net))
    cars = "\n".join(
        f'<vehicle id="car{k}" type="car" depart="0" departLane="1" departSpeed="1" '
        f'departPos="{net.getEdge(e).getLength() - 1:.3f}">'
        f'<route edges="{e} {layout.route_edges[k + 1]}"/></vehicle>'
        for k, e in enumerate(layout.route_edges[:-1]))
    routes = folder / "drive.rou.xml"
    routes.write_text(f"""<routes>
    <vType id="truck" length="{TRUCK_M}" accel="10" decel="10" speedDev="0" maxSpeed="40"/>
    <vType id="car" length="5" accel="10" decel="10" speedDev="0"/>
    <route id="road" edges="{' '.join(layout.route_edges)}"/>
    <vehicle id="truck" type="truck" route="road" depart="0" departLane="0" departSpeed="20"/>
    {cars}
</routes>
""")
    _start(ousley_net, routes, 0.05)
    rows = []
    try:
        for step in range(100_000):
            libsumo.simulationStep()
            ids = libsumo.vehicle.getIDList()
            if not ids:
                break
            for v in ids:
                if step == 0:
                    libsumo.vehicle.setLaneChangeMode(v, 0)
                    libsumo.vehicle.setSpeed(v, 20.0 if v == "truck" else 1.0)
                if v != "truck" and step == 80:
                    libsumo.vehicle.remove(v)
                    continue
                rows.append((v, libsumo.vehicle.getRoadID(v), libsumo.vehicle.getLanePosition(v),
                             *libsumo.vehicle.getPosition3D(v), libsumo.vehicle.getSlope(v),
                             libsumo.vehicle.getSpeed(v)))
    finally:
        libsumo.close()
    return rows


@pytest.mark.sumo
def test_chainage_matches_x_along_a_drive(drive, layout):
    """Straight plan along +x with normalisation off: x (getPosition) is the front's chainage.
    layout.chainage(getRoadID, getLanePosition) must match it to < 0.1 m (the brief); it does to
    1e-9 m (measured), so we ask for 1e-4 m (lane lengths are written to 1e-6 m), on normal and
    internal lanes alike."""
    roads = [r[1] for r in drive]
    chainage = layout.chainage(roads, np.array([r[2] for r in drive]))
    x = np.array([r[3] for r in drive])
    internal = {r for r in roads if r.startswith(":")}
    assert internal == {f":n{i}_0" for i in range(1, 6)}
    assert np.abs(chainage - x).max() < 1e-4
    truck = np.array([r[0] == "truck" for r in drive])
    assert chainage[truck].max() > 4990  # the truck drove the whole 5 km
    assert np.array([r[7] for r in drive])[truck] == pytest.approx(20.0)  # at a fixed speed


@pytest.mark.sumo
def test_get_slope_is_the_chord_under_the_truck(drive, layout, profile, ousley_net):
    """vehicle.getSlope [°] = atan((z_front − z_back) / plan distance front–back), with the back
    26 m behind the front along the lanes (3-D, 0.10 m per internal lane): matched to 1e-12.
    Against GradeProfile.chord_grade(front, 26 m) (a 26 m *plan* chord): equal on a single grade
    (1e-12); across a grade change SUMO's chord spans less plan (25.81 m instead of 26 m when the
    truck straddles 1.5 % → 8.6 %), so tan(getSlope) runs up to 5.3e-4 above it (the model's
    supremum over a 1 mm sweep; 5.26e-4 sampled here at 20 m/s, 0.05 s steps): tolerance 1e-3,
    and more than 1e-4 to show the difference is real."""
    rows = [r for r in drive if r[0] == "truck"]
    roads = [r[1] for r in rows]
    pos = np.array([r[2] for r in rows])
    front = layout.chainage(roads, pos)
    tan_slope = np.tan(np.radians([r[6] for r in rows]))
    assert np.array([r[5] for r in rows]) == pytest.approx(profile.elevation_at(front), abs=1e-6)

    # SUMO's model: the back is TRUCK_M of lane length behind the front
    net = sumolib.net.readNet(str(ousley_net), withInternal=True)
    order = [road for k, e in enumerate(layout.route_edges)
             for road in ([e] if k == 0 else [f":n{k}_0", e])]
    lane_len = np.array([net.getEdge(road).getLength() for road in order])
    lane_start = np.concatenate([[0.0], np.cumsum(lane_len)[:-1]])
    index = {e: k for k, e in enumerate(order)}
    front_lane = lane_start[[index[r] for r in roads]] + pos
    back_lane = front_lane - TRUCK_M
    k = np.clip(np.searchsorted(lane_start, back_lane, side="right") - 1, 0, len(order) - 1)
    starts = np.array([layout.start_m[e] for e in order])
    ratios = np.array([layout.ratio[e] for e in order])
    back = np.maximum(starts[k] + ratios[k] * (back_lane - lane_start[k]), 0.0)
    model = (profile.elevation_at(front) - profile.elevation_at(back)) / (front - back)
    assert np.abs(tan_slope - model).max() < 1e-12

    difference = tan_slope - profile.chord_grade(front, TRUCK_M)
    one_grade = (np.searchsorted(profile.chainage_m, front, side="right")
                 == np.searchsorted(profile.chainage_m, front - TRUCK_M - 0.5, side="right"))
    assert np.abs(difference[one_grade]).max() < 1e-12
    assert 1e-4 < np.abs(difference[~one_grade]).max() < 1e-3


@pytest.mark.sumo
def test_get_slope_with_the_back_before_the_net(tmp_path):
    """With the back before the first edge SUMO takes the lane's start as the back. A 10 m
    first segment at 6 % then flat: a 26 m vehicle whose front is 20 m in sees
    (z(20) − z(0)) / 20 = 0.6 / 20 = 0.03, where chord_grade (extending the first grade
    backwards) gives (0.6 + 0.06·6) / 26 = 0.0369. On the first segment both are its 6 %.
    departPos="base" (the default) puts the front at length + 0.1 m of lane (the back 0.1 m
    into the lane), clamped to the lane's end on a shorter first edge."""
    import libsumo

    profile = GradeProfile.from_segments([0, 10], [10, 600], [6.0, 0.0])
    net = build_network(profile, tmp_path, name="short")
    layout = NetworkLayout.from_net(net)
    routes = tmp_path / "r.rou.xml"
    routes.write_text(f"""<routes>
    <vType id="t" length="{TRUCK_M}" accel="10" decel="10" speedDev="0"/>
    <route id="r" edges="{' '.join(layout.route_edges)}"/>
    <vehicle id="a" type="t" route="r" depart="0" departPos="2" departSpeed="1"/>
</routes>
""")
    _start(net, routes, 0.5)
    rows = []
    try:
        for step in range(45):  # 1 m/s · 0.5 s: the front goes from 2 to 24 m
            libsumo.simulationStep()
            if step == 0:
                libsumo.vehicle.setSpeed("a", 1.0)
            rows.append((libsumo.vehicle.getRoadID("a"), libsumo.vehicle.getLanePosition("a"),
                         libsumo.vehicle.getSlope("a")))
    finally:
        libsumo.close()
    front = layout.chainage([r[0] for r in rows], [r[1] for r in rows])
    tan_slope = np.tan(np.radians([r[2] for r in rows]))
    assert front.max() < TRUCK_M  # the back was before the net all along
    on_road = (profile.elevation_at(front) - profile.elevation_at(0.0)) / front
    np.testing.assert_allclose(tan_slope, on_road, atol=1e-12)
    first = front <= 10.0
    np.testing.assert_allclose(tan_slope[first], 0.06, atol=1e-12)
    np.testing.assert_allclose(profile.chord_grade(front[first], TRUCK_M), 0.06, atol=1e-12)
    at20 = np.argmin(np.abs(front - 20.0))
    assert profile.chord_grade(front[at20], TRUCK_M) > tan_slope[at20] + 0.005


# ---------------------------------------------------------------------------------------------
# plan polyline


def test_polyline_plan(tmp_path):
    """A road that turns through a 300 m-radius arc, with a plan vertex exactly at the 300 m
    grade change: it builds without netconvert warnings or junction shapes (internal lanes of
    0.10 m and no plan length), each edge's centre line has its segment's grade, and the road is
    the profile's length in plan (the bend at the node is replaced by an 8 m chord first)."""
    import warnings

    profile = GradeProfile.from_segments([0, 300, 700], [300, 700, 1000], [2.0, 7.0, 3.0])
    angle = np.linspace(0.0, np.pi / 2, 40)
    arc = np.column_stack([300 + 300 * np.sin(angle), 300 - 300 * np.cos(angle)])
    plan = np.vstack([[0.0, 0.0], arc, [600.0, 1000.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        net_path = build_network(profile, tmp_path, name="curve", plan_xy=plan)
    layout = NetworkLayout.from_net(net_path)
    assert layout.length_m == pytest.approx(1000.0, abs=1e-4)  # 40 vertices to 1e-6 m
    net = sumolib.net.readNet(str(net_path), withInternal=True)
    for i in range(3):
        shape = np.array(net.getEdge(f"seg{i}").getShape3D())
        plan_length = np.hypot(*np.diff(shape[:, :2], axis=0).T).sum()
        assert (shape[-1, 2] - shape[0, 2]) / plan_length == pytest.approx(profile.grades[i],
                                                                           abs=1e-5)
        assert layout.start_m[f"seg{i}"] == pytest.approx(profile.chainage_m[i], abs=1e-4)
    for i in (1, 2):
        assert net.getEdge(f":n{i}_0").getLength() == pytest.approx(0.1)


def test_plan_xy_validation(profile):
    with pytest.raises(InputError, match="at least the profile's 5000.000 m"):
        _specs(profile, [[0, 0], [4000, 0]], 2)
    with pytest.raises(InputError, match=r"shape \(k ≥ 2, 2\)"):
        _specs(profile, [1.0, 2.0, 3.0], 2)
    with pytest.raises(InputError, match="non-finite"):
        _specs(profile, [[0, 0], [np.nan, 0]], 2)
    nodes, inner = _specs(profile, [[0, 0], [3000, 4000], [6000, 8000]], 2)  # cut at 5000 m
    assert nodes[-1][1:3] == pytest.approx((3000.0, 4000.0))


def test_read_plan_xy(tmp_path):
    good = tmp_path / "plan.csv"
    good.write_text("# plan\nx_m,y_m\n0,0\n10,5\n")
    np.testing.assert_array_equal(read_plan_xy(good), [[0, 0], [10, 5]])
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,y_m\n0,0\n1,a\n")
    with pytest.raises(InputError, match="line 3"):
        read_plan_xy(bad)
    bad.write_text("x,y\n0,0\n")
    with pytest.raises(InputError, match="expected 'x_m,y_m'"):
        read_plan_xy(bad)


# ---------------------------------------------------------------------------------------------
# failures


def test_netconvert_failure_is_a_simulation_error(tmp_path):
    """netconvert's own error message, on one line."""
    (tmp_path / "a.nod.xml").write_text('<nodes><node id="n0" x="0" y="0"/></nodes>\n')
    (tmp_path / "a.edg.xml").write_text('<edges><edge id="e" from="n0" to="nope"/></edges>\n')
    with pytest.raises(SimulationError) as error:
        run_netconvert(["-n", "a.nod.xml", "-e", "a.edg.xml", "-o", "a.net.xml"], cwd=tmp_path)
    message = str(error.value)
    assert "Error: Edge's 'e' to-node 'nope' is not known." in message
    assert "\n" not in message
    assert not (tmp_path / "a.net.xml").exists()


def test_failed_build_leaves_no_net(tmp_path, monkeypatch, profile):
    """A failing netconvert (a stand-in printing SUMO-style errors) → SimulationError with its
    message, and no .net.xml, not even a temporary one."""
    fake = tmp_path / "netconvert"
    fake.write_text("#!/bin/sh\necho 'Error: disk on fire.' >&2\necho 'Quitting (on error).' >&2"
                    "\nexit 1\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr("hvsumo.sumo.network.sumo_binary", lambda name: str(fake))
    out = tmp_path / "out"
    with pytest.raises(SimulationError, match=r"exit status 1\): Error: disk on fire\.$"):
        build_network(profile, out, name="x")
    assert sorted(p.name for p in out.iterdir()) == ["x.edg.xml", "x.nod.xml"]


def test_changed_geometry_is_caught(ousley_net, profile):
    """The post-build check compares the net with what was asked for (here: a profile 1 m
    higher at the top than the one built)."""
    _, edges = _specs(GradeProfile(profile.chainage_m, profile.elevation_m + np.r_[0, 0, 0, 0, 0,
                                                                                    0, 1.0]),
                      None, 2)
    with pytest.raises(SimulationError, match="changed the elevation of seg5_0"):
        _check_built(ousley_net, edges, 2, SPEED)
    _, edges = _specs(profile, None, 2)
    _check_built(ousley_net, edges, 2, SPEED)  # the right spec passes
    with pytest.raises(SimulationError, match="built 2 lanes on seg0; expected 3"):
        _check_built(ousley_net, edges, 3, SPEED)


@pytest.mark.parametrize("kwargs, match", [
    ({"lanes": 0}, "lanes: expected a whole number ≥ 1"),
    ({"lanes": 1.5}, "lanes"),
    ({"speed_limit": 0.0}, "speed limit: expected a finite speed > 0 m/s"),
    ({"speed_limit": math.inf}, "speed limit"),
    ({"name": "a/b"}, "plain file name"),
    ({"name": ""}, "plain file name"),
])
def test_bad_options(tmp_path, profile, kwargs, match):
    with pytest.raises(InputError, match=match):
        build_network(profile, tmp_path, **kwargs)
    assert not list(tmp_path.iterdir())  # nothing written


# ---------------------------------------------------------------------------------------------
# cache and CLI


def test_network_for_profile_caches(tmp_path, monkeypatch):
    """Same profile bytes and options → the same finished net without running netconvert again;
    other options or contents → another folder."""
    csv = tmp_path / "climb.csv"
    csv.write_text("start_m,end_m,grade_pct\n0,100,0\n100,300,6\n")
    first = network_for_profile(csv, tmp_path / "cache", name="climb")
    assert first.name == "climb.net.xml" and first.is_file()
    calls = []
    monkeypatch.setattr("hvsumo.sumo.network.run_netconvert", lambda *a, **k: calls.append(a))
    assert network_for_profile(csv, tmp_path / "cache", name="climb", lanes=2) == first
    assert calls == []
    monkeypatch.undo()
    three = network_for_profile(csv, tmp_path / "cache", name="climb", lanes=3)
    assert three.parent != first.parent
    csv.write_text("start_m,end_m,grade_pct\n0,100,0\n100,300,7\n")
    assert network_for_profile(csv, tmp_path / "cache", name="climb").parent != first.parent
    with pytest.raises(InputError, match="network option 'lane'"):
        network_for_profile(csv, tmp_path / "cache", lane=2)


def test_cli_builds_and_prints(tmp_path, capsys):
    """--lanes 3 --speed-limit-kmh 80 --righthand: 3 lanes at 80/3.6 = 22.222222 m/s, no
    lefthand attribute; the path is printed."""
    parser = add_build_network_arguments(argparse.ArgumentParser())
    args = parser.parse_args([str(OUSLEY_CSV), "--out", str(tmp_path), "--lanes", "3",
                              "--speed-limit-kmh", "80", "--righthand"])
    assert build_network_command(args) == 0
    net_path = tmp_path / "mount_ousley.net.xml"  # name from the folder of profile.csv
    assert capsys.readouterr().out.strip() == str(net_path)
    lane = sumolib.net.readNet(str(net_path)).getEdge("seg4").getLane(2)
    assert lane.getSpeed() == pytest.approx(80 / 3.6, abs=1e-6)
    assert "lefthand" not in net_path.read_text().split("<net ", 1)[1].split(">", 1)[0]


def test_cli_defaults_and_bad_profile(tmp_path):
    parser = add_build_network_arguments(argparse.ArgumentParser())
    args = parser.parse_args(["p.csv"])
    assert (args.out, args.name, args.lanes, args.speed_limit_kmh, args.plan_xy,
            args.righthand) == (".", None, 2, 100.0, None, False)
    assert default_name(OUSLEY_CSV) == "mount_ousley"
    assert default_name("some/where/pass_climb.csv") == "pass_climb"
    missing = parser.parse_args([str(tmp_path / "nope.csv"), "--out", str(tmp_path)])
    with pytest.raises(InputError, match="profile file not found"):
        build_network_command(missing)


def test_sumo_binaries_exist():
    for name in ("sumo", "netconvert"):
        assert os.access(sumo_binary(name), os.X_OK)


def test_two_way_network_and_its_layout(ousley_two_way, ousley_net, profile):
    # issue 13: the opposite carriageway -seg5 … -seg0 carries the negated slopes in its
    # direction of travel; the northbound road is the one-way net's; chainage is the profile's
    # in both directions (decreasing along the southbound road)
    net = sumolib.net.readNet(str(ousley_two_way))
    for i in range(6):
        lane = net.getEdge(f"-seg{i}").getLane(0)
        assert _lane_slope(lane) == pytest.approx(-profile.grades[i], abs=1e-6)
    one_way = sumolib.net.readNet(str(ousley_net))
    for i in range(6):
        assert (net.getEdge(f"seg{i}").getLane(0).getShape3D()
                == one_way.getEdge(f"seg{i}").getLane(0).getShape3D())
    layout = NetworkLayout.from_net(ousley_two_way)
    assert layout.routes["north"] == tuple(f"seg{i}" for i in range(6))
    assert layout.routes["south"] == tuple(f"-seg{i}" for i in range(5, -1, -1))
    assert layout.length_m == pytest.approx(5000.0)
    lane = net.getEdge("-seg2").getLane(0)
    start, ratio, _, road = layout.lane_table(["-seg2_0", "seg2_0"])
    assert layout.roads == ("north", "south")
    assert [layout.roads[k] for k in road] == ["south", "north"]
    assert layout.reversed_road(1) and not layout.reversed_road(0)
    # the front 100 m (of lane length) into -seg2, which runs from 2800 m back to 1400 m
    assert start[0] + ratio[0] * 100.0 == pytest.approx(2800 - 100 / math.hypot(1, 0.08),
                                                        abs=1e-3)
    assert lane.getLength() == pytest.approx(1400 * math.hypot(1, 0.08), abs=1e-3)


def test_sumolib_s_network_reader_comes_without_pyproj_and_pyproj_stays_importable(
        ousley_net):
    """The run's process reads its network before SUMO gets its job: sumolib's reader is
    imported without pyproj (0.06-0.1 s, for geo methods hvsumo never calls), which the GIS
    outputs import afterwards (a fresh interpreter: nothing imported before)."""
    import subprocess
    import sys

    code = ("import sys; from hvsumo.sumo.net_file import read_net; "
            "net = read_net(sys.argv[1]); assert net.getEdges(); "
            "assert 'pyproj' not in sys.modules, 'pyproj imported'; "
            "import sumolib.net; assert not sumolib.net.HAVE_PYPROJ; "
            "import pyproj; pyproj.CRS('EPSG:28356')")
    subprocess.run([sys.executable, "-c", code, str(ousley_net)], check=True, timeout=60)
