"""The run's stages and sinks without SUMO: records decoded from small synthetic FCD tables.

Each expectation comes from the definitions: the layout's linear map from lane position to
chainage, tan(slope) as the grade, the controller's log joined on (step, vehicle), the point
sources at (i + 0.5)·Δx crossed by linear interpolation, the map's energy view
(10^(L/10)·Δt per vehicle-step in a stretch) and pass-by view (one level per vehicle), and the
receivers' pass-by events against :func:`hvsumo.metrics.passby_events` on the same step levels.
"""

import math

import numpy as np
import pyarrow as pa
import pytest

from hvsumo import preset
from hvsumo.decibel import to_energy, to_level
from hvsumo.emission import (
    EmissionSpec,
    VehicleEmission,
    emission_models,
    register_emission_model,
    registry,
)
from hvsumo.metrics import passby_events
from hvsumo.octaves import N_BANDS
from hvsumo.run.receivers import ReceiverPass
from hvsumo.run.sinks import PointSourceMapSink, ReceiverSink, ReferenceSink, VehicleStatsSink
from hvsumo.run.stages import CrossingStage, EmissionStage
from hvsumo.run.vehicle_steps import EngineBrakeNoise, FcdDecoder
from hvsumo.scenario import PropagationSpec, Receiver, emission_spec
from hvsumo.sumo.control_log import CONTROL_LOG_RECORD
from hvsumo.sumo.layout import NetworkLayout

LENGTH_M = 100.0
STEP_S = 1.0
TRUCKS = {"truck": preset("b-double-9")}
TYPES = ("truck", "car")


def two_way_layout() -> NetworkLayout:
    """A straight flat road of 100 m along x, and its opposite carriageway 7 m to the right
    (edge "-e0", lanes running from chainage 100 m back to 0)."""
    line = np.array([[0.0, 0.0, 0.0, 10.0], [LENGTH_M, LENGTH_M, 0.0, 10.0]])  # chainage x y z
    south = line.copy()
    south[:, 2] = -7.0
    return NetworkLayout(("e0",), {"e0": 0.0, "-e0": LENGTH_M}, {"e0": 1.0, "-e0": -1.0},
                         LENGTH_M, line[:, [0, 3]], "synthetic",
                         routes={"north": ("e0",), "south": ("-e0",)},
                         direction={"e0": "north", "-e0": "south"},
                         centre_lines={"north": line, "south": south},
                         half_widths_m={"north": 3.5, "south": 3.5})


def fcd(rows: list[tuple]) -> pa.Table:
    """SUMO's FCD columns from rows (time, id, type, lane, pos, speed, slope_deg)."""
    t, ids, types, lanes, pos, speed, slope = (list(c) for c in zip(*rows, strict=True))
    n = len(t)
    return pa.table({
        "timestep_time": pa.array(t, pa.float64()), "vehicle_id": pa.array(ids, pa.string()),
        "vehicle_type": pa.array(types, pa.string()), "vehicle_lane": pa.array(lanes),
        "vehicle_pos": pa.array(pos, pa.float64()), "vehicle_speed": pa.array(speed),
        "vehicle_acceleration": pa.array([0.0] * n), "vehicle_slope": pa.array(slope),
        "vehicle_x": pa.array(pos, pa.float64()), "vehicle_y": pa.array([0.0] * n),
        "vehicle_z": pa.array([10.0] * n)})


def decoder(layout, controlled=True, share=0.0):
    return FcdDecoder(layout, TRUCKS, TYPES, controlled, STEP_S, EngineBrakeNoise(share, 10.0, 1))


def test_decode_places_rows_by_road_index_and_joins_the_log():
    # position = start + ratio · lane position (the layout's linear map; on "-e0" chainage falls
    # along travel), grade = tan(slope), the controller's log joined on (step, vehicle)
    layout = two_way_layout()
    chunk = fcd([(1.0, "t1", "truck", "e0_0", 10.0, 20.0, math.degrees(math.atan(0.08))),
                 (1.0, "c1", "car@c1", "-e0_1", 30.0, 25.0, 0.0),
                 (2.0, "t1", "truck", "e0_0", 30.0, 20.0, math.degrees(math.atan(0.01)))])
    log = np.zeros(2, CONTROL_LOG_RECORD)
    log["step"], log["slot"], log["full_throttle"] = [1, 2], [0, 0], [True, False]
    steps = decoder(layout).decode(chunk, log, ["t1"])
    assert layout.roads == ("north", "south")
    assert steps.road.tolist() == [0, 1, 0]
    np.testing.assert_allclose(steps.position_m, [10.0, LENGTH_M - 30.0, 30.0])
    assert steps.lane.tolist() == [0, 1, 0]
    np.testing.assert_allclose(steps.grade, [0.08, 0.0, 0.01])
    assert steps.vehicle_type.tolist() == ["truck", "car", "truck"]  # SUMO's @ copy suffix off
    assert steps.heavy.tolist() == [True, False, True]
    assert steps.full_throttle.tolist() == [True, False, False]
    assert steps.engine_load[0] == 1.0 and steps.engine_load[1] == 0.0  # full throttle; a car
    assert 0 < steps.engine_load[2] < 1  # part load from speed, grade and acceleration
    assert steps.vehicle.tolist() == [0, 1, 0]  # codes in the order first seen


def test_vehicle_codes_and_loud_brakes_hold_across_chunks():
    # a vehicle keeps its code in every chunk; its loud engine brake is drawn once per vehicle
    layout = two_way_layout()
    stage = decoder(layout, share=0.5)
    first = stage.decode(fcd([(1.0, "a", "car", "e0_0", 1.0, 10.0, 0.0),
                              (1.0, "b", "car", "e0_0", 5.0, 10.0, 0.0)]))
    second = stage.decode(fcd([(2.0, "b", "car", "e0_0", 15.0, 10.0, 0.0),
                               (2.0, "c", "car", "e0_0", 1.0, 10.0, 0.0)]))
    assert first.vehicle.tolist() == [0, 1] and second.vehicle.tolist() == [1, 2]
    ids = np.array([f"v{k}" for k in range(400)], object)
    braking = np.ones(400, bool)
    loud = EngineBrakeNoise(0.25, 10.0, 7).loud(ids, braking)
    assert (loud == EngineBrakeNoise(0.25, 10.0, 7).loud(ids[::-1], braking)[::-1]).all()
    assert 0.15 < loud.mean() < 0.35  # about the share


def _toy(rows, spec, octaves=False, bands=False):
    """A toy emission model: rolling 100 dB(A) and engine 90 dB(A) for every vehicle, all of
    it in the 1 kHz octave (A-weighting 0 there)."""
    n = len(rows)
    power = np.zeros((n, N_BANDS))
    power[:, 4] = to_energy(100.0)
    engine = power * 0.1
    return VehicleEmission(np.full(n, 100.0), np.full(n, 90.0), np.full(n, to_level(1.1e10)),
                           power if octaves else None, engine if octaves else None,
                           to_level(power + engine) if bands else None)


def test_a_toy_emission_model_plugs_in_by_name(monkeypatch):
    # issue 19, point 2: a new model touches its own function and the registry only; a scenario
    # or study file names it in [emission], and the run's emission stage uses it
    monkeypatch.setattr(registry, "_MODELS", dict(registry._MODELS))  # registered for this test
    model = register_emission_model("toy", _toy)
    assert "toy" in emission_models()
    spec = emission_spec({"model": "toy"}, "test.toml")
    assert spec.emission_model is model
    layout = two_way_layout()
    steps = EmissionStage(spec, bands=True, octaves=True)(decoder(layout).decode(
        fcd([(1.0, "a", "car", "e0_0", 1.0, 10.0, 0.0)])))
    assert steps.emission.rolling_dBA.tolist() == [100.0]
    assert steps.emission.total_dBA[0] == pytest.approx(10 * math.log10(1e10 + 1e9))
    assert EmissionStage(spec, bands=True).band_hz == model.band_hz  # octaves by default


def _levels(layout, rows, spacing_m=10.0, octaves=False):
    stage = decoder(layout)
    steps = EmissionStage(EmissionSpec(), octaves=octaves)(stage.decode(fcd(rows)))
    return steps, CrossingStage(layout, spacing_m)


def test_crossings_interpolate_at_the_sources_on_each_road():
    # a vehicle at 0 → 25 m (steps 1, 2) crosses the sources at 5, 15 and 25 m on the first
    # road, in increasing chainage; on the opposite road, from chainage 90 m down to 65 m, it
    # crosses 85, 75 and 65 m (a sample on a source counts for the step that arrives there);
    # times linear in position between the samples
    layout = two_way_layout()
    steps, crossing = _levels(layout, [
        (1.0, "n", "truck", "e0_0", 0.0, 25.0, 0.0),
        (1.0, "s", "truck", "-e0_0", 10.0, 25.0, 0.0),
        (2.0, "n", "truck", "e0_0", 25.0, 25.0, 0.0),
        (2.0, "s", "truck", "-e0_0", 35.0, 25.0, 0.0)])
    crossed = crossing(steps).crossings
    np.testing.assert_allclose(crossed[0]["source_m"], [5.0, 15.0, 25.0])
    np.testing.assert_allclose(crossed[0]["time_s"], [1.2, 1.6, 2.0])
    np.testing.assert_allclose(crossed[1]["source_m"], [85.0, 75.0, 65.0])
    np.testing.assert_allclose(crossed[1]["time_s"], [1.2, 1.6, 2.0])
    assert crossed[0]["heavy"].all() and steps.vehicle_id[crossed[1]["row"]].tolist() == ["s"] * 3


def test_map_sink_gives_both_views():
    # one truck at a constant 10 m/s over 100 m, steps of 1 s: each 10 m stretch holds its
    # front for 1 s, so LWeq over the 10 s run is L_WA − 10 dB and per metre −10 dB more; each
    # source has one pass-by at L_WA (the pass-by view does not weigh the dwell)
    layout = two_way_layout()
    rows = [(float(t), "n", "truck", "e0_0", 10.0 * t - 5.0, 10.0, 0.0) for t in range(1, 11)]
    steps, crossing = _levels(layout, rows)
    steps = crossing(steps)
    sink = PointSourceMapSink(layout, 10.0, 3600.0, STEP_S, TYPES)
    sink.add(steps)
    north = sink.frame()
    level = float(steps.emission.total_dBA[0])
    inner = north[(north.source_m > 5) & (north.source_m < 95)]
    np.testing.assert_allclose(inner.LWeq_dBA, level - 10.0, atol=1e-9)
    np.testing.assert_allclose(inner.LWeq_per_m_dBA, level - 20.0, atol=1e-9)
    assert (inner.passbys == 1).all()
    np.testing.assert_allclose(inner.mean_passby_LWA_dBA, level, atol=1e-9)
    assert (north.direction == "north").all() and (inner.heavy_energy_share == 1.0).all()
    stats = VehicleStatsSink(layout, 10.0, STEP_S)
    stats.add(steps)
    frame = stats.frame()
    assert frame.point_sources.tolist() == [len(steps.crossings[0]["row"])]
    assert frame.direction.tolist() == ["north"]
    # the route it drove: from 5 m (its first row, where it appeared) to 95 m, 9 steps of 1 s
    # at 10 m/s (SUMO's x += v·Δt)
    assert frame.route_m.tolist() == [90.0]
    assert 0.0 <= frame.full_throttle_m.iloc[0] <= frame.route_m.iloc[0]
    references = ReferenceSink(layout, TRUCKS)
    references.add(steps)
    assert list(references.trucks()) == ["truck"] and references.descent() is None


def test_receiver_sink_events_are_metrics_passby_events():
    # a heavy vehicle passing a house 20 m from the road: the sink's pass-by (LAmax, SEL, time
    # of the maximum) is passby_events() of the step levels it brought to the house alone
    layout = two_way_layout()
    receivers = ReceiverPass((Receiver("house", chainage_m=50.0, offset_m=20.0),),
                             PropagationSpec(), layout, STEP_S, TYPES, TRUCKS,
                             source_heights={"truck": (0.01, 3.66), "car": (0.01, 0.30)})
    rows = [(float(t), "n", "truck", "e0_0", 5.0 * t, 5.0, 0.0) for t in range(1, 20)]
    steps, crossing = _levels(layout, rows, octaves=True)
    sink = ReceiverSink(receivers)
    sink.add(crossing(steps))
    times, levels = receivers._series()
    expected = passby_events(np.zeros(len(times)), times, levels[0], STEP_S)
    event = receivers.events().iloc[0]
    assert event.vehicle_id == "n" and event.direction == "north"
    assert event.LAmax_dBA == pytest.approx(expected["LAmax"][0], abs=1e-9)
    assert event.SEL_dBA == pytest.approx(expected["SEL"][0], abs=1e-6)
    assert event.time_s == expected["t_max"][0] == 10.0  # nearest at chainage 50 m


def test_vehicle_stats_count_the_metres_driven_and_at_full_throttle():
    """route_m = Σ v·Δt per vehicle over its rows after its first (where it was inserted, not
    yet moved); full_throttle_m the same over its full-throttle rows."""
    from hvsumo.vehicle_stats import VehicleStats

    stats = VehicleStats(10.0)
    vehicle = np.array([0, 1, 0, 1, 0])
    speed = np.array([10.0, 20.0, 12.0, 20.0, 14.0])
    full = np.array([True, False, False, True, True])
    stats.add_step(vehicle, np.array([1, 1, 2, 2, 3.0]), np.array(["a", "b", "a", "b", "a"]),
                   np.array(["truck"] * 5), np.ones(5, bool), speed, np.zeros(5, bool),
                   np.array(["north"] * 5), step_s=0.5, full_throttle=full)
    frame = stats.frame()
    np.testing.assert_allclose(frame.route_m, [0.5 * (12 + 14), 0.5 * 20])
    np.testing.assert_allclose(frame.full_throttle_m, [0.5 * 14, 0.5 * 20])


def test_receivers_hear_each_part_from_its_own_height():
    # one B-double at chainage 50 m, a house 20 m to its left (at chainage 50 m, 1.5 m up) over
    # porous ground (G = 1): its rolling power from 0.01 m, its engine power from 3.66 m (the
    # preset's TruckSpec heights), each through ISO 9613-2 (point_source_attenuation, Eqs. 7-9)
    # and A-weighted; a car's parts from 0.01 m and 0.30 m
    from hvsumo.octaves import octave_a_weighting
    from hvsumo.propagation import point_source_attenuation

    layout = two_way_layout()
    heights = {"truck": (0.01, 3.66), "car": (0.01, 0.30)}
    receivers = ReceiverPass((Receiver("house", chainage_m=50.0, offset_m=20.0),),
                             PropagationSpec(ground=1.0), layout, STEP_S, TYPES, TRUCKS,
                             source_heights=heights)
    steps, crossing = _levels(layout, [(1.0, "n", "truck", "e0_0", 50.0, 15.0, 0.0),
                                       (2.0, "c", "car@c", "e0_0", 50.0, 25.0, 0.0)],
                              octaves=True)
    ReceiverSink(receivers).add(crossing(steps))
    _, levels = receivers._series()

    def part(power, h):
        a = point_source_attenuation(math.hypot(20.0, 1.5 - h), 20.0, h, 1.5, 1.0)
        return float(np.sum(power * to_energy(octave_a_weighting() - a)))

    for row, kind in ((0, "truck"), (1, "car")):
        rolling_m, engine_m = heights[kind]
        expected = (part(steps.emission.rolling_w[row], rolling_m)
                    + part(steps.emission.engine_w[row], engine_m))
        assert levels[0, row] == pytest.approx(to_level(expected), abs=1e-4)  # float32 tables
    # the stack is heard over the ground's dip: the engine at 0.01 m would be quieter here
    low = part(steps.emission.engine_w[0], 0.01)
    assert to_level(part(steps.emission.engine_w[0], 3.66)) > to_level(low) + 1.0


def test_ballistic_vehicle_stats_take_the_speed_before_each_step_too():
    """With SUMO's ballistic update a step moves a vehicle (v₀ + v)/2·Δt: route_m sums that,
    v₀ its speed at its row before, also when that row came in an earlier chunk."""
    from hvsumo.vehicle_stats import VehicleStats

    stats = VehicleStats(10.0, ballistic=True)
    common = dict(vehicle_type=np.array(["truck"] * 3), controlled=np.ones(3, bool),
                  stalled=np.zeros(3, bool), direction=np.array(["north"] * 3), step_s=0.5)
    # vehicle 0 at 10, 12 m/s and vehicle 1 at 20 m/s; then a chunk with 14, 20 and 22 m/s
    stats.add_step(np.array([0, 1, 0]), np.array([1, 1, 2.0]), np.array(["a", "b", "a"]),
                   speed=np.array([10.0, 20.0, 12.0]), full_throttle=True, **common)
    stats.add_step(np.array([1, 0, 1]), np.array([2, 3, 3.0]), np.array(["b", "a", "b"]),
                   speed=np.array([20.0, 14.0, 22.0]), full_throttle=True, **common)
    frame = stats.frame()
    np.testing.assert_allclose(frame.route_m, [0.5 * (11 + 13), 0.5 * (20 + 21)])
    np.testing.assert_allclose(frame.full_throttle_m, frame.route_m)
