"""Scenario files (TOML) → a validated, frozen :class:`Scenario`.

Every problem ends as one :class:`~hvsumo.errors.InputError` line naming the file and the key.
The schema is documented in the README ("Scenario files").
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from hvsumo import bundled
from hvsumo.dynamics import TruckSpec
from hvsumo.emission import EmissionSpec, emission_models
from hvsumo.emission.cnossos import COEFFICIENT_SETS
from hvsumo.emission.heights import MAX_SOURCE_HEIGHT_M, source_heights
from hvsumo.errors import InputError, near_match
from hvsumo.fleet import PRESETS, preset
from hvsumo.site_inputs import (
    BarrierSpec,
    BuildingSpec,
    GroundAreaSpec,
    barriers_from_tables,
    buildings_from_tables,
    ground_areas_from_tables,
)
from hvsumo.sumo_inputs import (
    SILENT_VCLASSES,
    SUMO_VCLASSES,
    SumoConfig,
    TruckSelection,
    read_sumocfg,
)
from hvsumo.toml_table import TomlTable, array_of_tables

#: Bundled scenarios, and the paper's case run by default (in a source checkout or a wheel:
#: :mod:`hvsumo.bundled`).
SCENARIO_DIR = bundled.SCENARIO_DIR
DEFAULT_SCENARIO = bundled.DEFAULT_SCENARIO
#: The bundled Mount Ousley grade profile.
DEFAULT_PROFILE = bundled.DEFAULT_PROFILE

#: SUMO vType attributes a [cars.*] table may set (SUMO's own names and units).
CAR_VTYPE_ATTRIBUTES = frozenset({
    "accel", "decel", "emergencyDecel", "sigma", "tau", "length", "minGap", "maxSpeed",
    "speedFactor", "speedDev", "vClass", "color", "lcStrategic", "lcCooperative",
    "lcSpeedGain", "lcKeepRight", "lcAssertive", "carFollowModel", "emissionClass", "width",
    "mass", "desiredMaxSpeed",
})

_TRUCK_FIELDS = set(TruckSpec.__dataclass_fields__) - {"name"}

#: Directions of travel of a two-way road: along the profile's chainage, and against it.
DIRECTIONS = ("north", "south")
#: Share of trucks whose engine (compression) brakes are loud [0..1]: about 1 %, the NZ Transport
#: Agency's estimate ("only a small percentage of the fleet (around 1%) have noisy engine brakes",
#: mostly older American-designed trucks; Engine-braking noise trial, nzta.govt.nz, c. 2014). No
#: Australian share was found: Mount Ousley's engine-brake camera (2007-09) led to "more than 400
#: letters" to owners of trucks above the national standard, with no count of the trucks passing
#: (NSW Parliament Q&A 3120, 2012).
DEFAULT_ENGINE_BRAKE_SHARE = 0.01
#: Loud engine brake above propulsion [dB]: "in the order of 10 dB louder" (NZ Transport Agency
#: engine-brake camera trial).
DEFAULT_ENGINE_BRAKE_DELTA_DB = 10.0
#: The keys of each scenario table (an unknown one is reported before anything else).
SCENARIO_KEYS = {"name", "network", "profile", "lanes", "speed_limit_kmh", "duration_s",
                 "step_s", "seed", "step_method", "start_time", "heavy_vehicle_lanes",
                 "heavy_descent_speed_kmh", "engine_brake_share", "engine_brake_delta_db",
                 "two_way", "sumocfg", "routes", "additional"}
FLOW_KEYS = {"vehicle", "number", "vehs_per_hour", "poisson", "begin_s", "end_s",
             "depart_speed_kmh", "depart_lane", "direction", "from", "to", "edges"}
#: SUMO's step length where a .sumocfg sets none [s].
SUMO_DEFAULT_STEP_S = 1.0
EMISSION_KEYS = {"model", "coefficients", "temperature_c", "gradient_correction",
                 "source_heights"}
#: The keys of a vClass's table in ``[emission.source_heights]``.
SOURCE_HEIGHT_KEYS = {"rolling_m", "engine_m"}
RECEIVER_KEYS = {"name", "chainage_m", "offset_m", "height_m", "facade", "x_m", "y_m", "z_m"}
RECEIVER_LINE_KEYS = {"name", "chainage_m", "offsets_m", "height_m", "facade"}
PROPAGATION_KEYS = {"ground_factor", "temperature_c", "humidity_pct", "cutoff_m", "terrain",
                    "ground_method", "barriers_file", "buildings_file", "ground_areas_file"}
RECEIVER_GRID_KEYS = {"name", "spacing_m", "height_m", "bbox_m", "buffer_m", "edges",
                      "allow_large"}
FACADE_KEYS = {"name", "spacing_m", "offset_m", "height_m"}
OUTPUT_KEYS = {"trace", "point_sources", "point_spacing_m", "period_s", "bands", "geopackage",
               "figures", "noisemodelling"}


@dataclass(frozen=True)
class Flow:
    """Departures of one vehicle type.

    Exactly one of *number* (vehicles evenly spread over [begin_s, end_s)) and *vehs_per_hour*
    (rate [1/h]; random exponential headways when *poisson*, else regular) is set. A tuple of
    rates gives one rate per hour from *begin_s* (a day's profile), see :meth:`hourly`.
    """

    vehicle: str
    begin_s: float
    end_s: float
    depart_speed_kmh: float | str
    depart_lane: str
    number: int | None = None
    vehs_per_hour: float | tuple[float, ...] | None = None
    poisson: bool = False
    direction: str = "north"
    #: a route of the network's edges instead of the corridor's *direction*: SUMO's fastest
    #: route from *from_edge* to *to_edge*, or the edge list *edges*
    from_edge: str | None = None
    to_edge: str | None = None
    edges: tuple[str, ...] | None = None

    def hourly(self) -> list[tuple[float, float, float]]:
        """(begin_s, end_s, veh/h) of each part of a rate flow: the one rate over the flow, or
        one part per hour of a list of hourly rates (hours without traffic left out)."""
        if not isinstance(self.vehs_per_hour, tuple):
            return [(self.begin_s, self.end_s, self.vehs_per_hour)]
        parts = []
        for hour, rate in enumerate(self.vehs_per_hour):
            begin = self.begin_s + 3600.0 * hour
            end = min(begin + 3600.0, self.end_s)
            if begin < end and rate > 0:
                parts.append((begin, end, rate))
        return parts


@dataclass(frozen=True)
class OutputSpec:
    """What a run writes into its output folder."""

    trace: str = "trace.parquet"
    point_sources: str = "point_sources.parquet"
    point_spacing_m: float = 10.0
    period_s: float = 3600.0
    bands: bool = False
    figures: bool = True
    #: write ``run.gpkg`` (receivers and point sources as GIS layers); None: with receivers
    geopackage: bool | None = None
    #: write the emission as NoiseModelling's point-source tables (``noisemodelling/``)
    noisemodelling: bool = False


@dataclass(frozen=True)
class Receiver:
    """A receiver (a house), placed along the road or by network coordinates.

    Along the road: ``chainage_m`` and ``offset_m`` from the reference line (the centre line of
    the northbound carriageway; positive to the left in the direction of travel, i.e. away from
    the opposite carriageway in left-hand traffic) [m], ``height_m`` above the road's surface at
    that chainage [m]. By coordinates: ``xyz_m`` = (x, y, z) in the network's coordinates [m]
    (z the receiver's own elevation; its chainage, offset and height are then those of its
    nearest point on the reference line; z NaN: ``height_m`` above the nearest road surface,
    from ``x_m``, ``y_m`` and ``height_m``). ``facade``: 1 m in front of a façade (+2.5 dB on its
    levels); ``line``: the ``[[receiver_lines]]`` it belongs to, if any.
    """

    name: str
    chainage_m: float | None = None
    offset_m: float | None = None
    height_m: float = 1.5
    facade: bool = False
    xyz_m: tuple[float, float, float] | None = None
    line: str | None = None


@dataclass(frozen=True)
class ReceiverGrid:
    """A ``[[receiver_grids]]`` table: points every ``spacing_m`` [m] in x and y, ``height_m``
    [m] above the nearest road surface, over ``bbox_m`` = (xmin, ymin, xmax, ymax) in network
    coordinates [m], or within ``buffer_m`` [m] (plan distance) of the roads (of ``edges`` only,
    where given); ``allow_large``: more points than the limit
    (:data:`hvsumo.run.noise_maps.MAX_GRID_POINTS`)."""

    name: str
    spacing_m: float
    height_m: float = 4.0
    bbox_m: tuple[float, float, float, float] | None = None
    buffer_m: float | None = None
    edges: tuple[str, ...] = ()
    allow_large: bool = False


@dataclass(frozen=True)
class FacadeReceivers:
    """A ``[[facade_receivers]]`` table: a point every ``spacing_m`` [m] along every façade of
    the run's buildings, ``offset_m`` [m] in front of it, ``height_m`` [m] above the ground,
    its levels with the façade term of a receiver with ``facade = true``."""

    name: str
    spacing_m: float
    offset_m: float = 1.0
    height_m: float = 4.0


@dataclass(frozen=True)
class PropagationSpec:
    """ISO 9613-2 settings: ground factor G (one value, or source, middle and receiver regions)
    [0..1], air temperature [°C] and relative humidity [%]; on a network that is not one road,
    only lanes within *cutoff_m* [m] (plan distance) of a receiver are heard there.

    What stands between road and receivers (:mod:`hvsumo.site_inputs`): *barriers*,
    *buildings* and *ground_areas* of the scenario's tables, the GIS files that add more
    (*barriers_file*, *buildings_file*, *ground_areas_file*, read by the run in the network's
    coordinates), the DEM *terrain* (a GeoTIFF) and the *ground_method*, ``"general"``
    (§7.3.1) or ``"alternative"`` (§7.3.2)."""

    ground: float | tuple[float, float, float] = 0.0
    temperature_c: float = 10.0
    humidity_pct: float = 70.0
    cutoff_m: float = 1000.0
    barriers: tuple[BarrierSpec, ...] = ()
    buildings: tuple[BuildingSpec, ...] = ()
    ground_areas: tuple[GroundAreaSpec, ...] = ()
    barriers_file: Path | None = None
    buildings_file: Path | None = None
    ground_areas_file: Path | None = None
    terrain: Path | None = None
    ground_method: str = "general"

    @property
    def screened(self) -> bool:
        """Whether barriers or buildings (tables or files) are given."""
        return bool(self.barriers or self.buildings or self.barriers_file
                    or self.buildings_file)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; paths are absolute.

    ``start_clock_s`` is the time of day at simulation time 0 [s after midnight] (the scenario's
    ``start_time`` less ``begin_s``), so that day and night periods can be cut from a run.
    ``heavy_vehicle_lanes`` are the lane indices (0 the kerb lane) heavy vehicles may use (None:
    all). On a downgrade heavy vehicles hold at most ``heavy_descent_speed_kmh`` (a road
    property; None: their limiter), braking as needed; the engine brakes of a share
    ``engine_brake_share`` of the trucks are loud (``engine_brake_delta_db`` above propulsion
    while they work), the rest use quiet retarders or compliant mufflers.
    """

    path: Path
    name: str
    duration_s: float
    step_s: float
    seed: int
    step_method: str
    network: Path | None
    profile: Path | None
    lanes: int
    speed_limit_kmh: float
    two_way: bool
    start_clock_s: float
    heavy_vehicle_lanes: tuple[int, ...] | None
    heavy_descent_speed_kmh: float | None
    engine_brake_share: float
    engine_brake_delta_db: float
    trucks: dict[str, TruckSpec]
    cars: dict[str, dict[str, Any]]
    flows: tuple[Flow, ...]
    output: OutputSpec
    emission: EmissionSpec = EmissionSpec()
    receivers: tuple[Receiver, ...] = ()
    propagation: PropagationSpec = PropagationSpec()
    receiver_grids: tuple[ReceiverGrid, ...] = ()
    facade_receivers: tuple[FacadeReceivers, ...] = ()
    text: str = field(repr=False, default="")
    #: the user's SUMO scenario: its .sumocfg (None: ``network`` or ``profile``), its route and
    #: additional files (from the .sumocfg, or ``routes`` and ``additional``), and the SUMO time
    #: the run begins at [s] (the .sumocfg's begin; ``start_clock_s`` is the clock time there)
    sumocfg: SumoConfig | None = None
    routes: tuple[Path, ...] = ()
    additional: tuple[Path, ...] = ()
    begin_s: float = 0.0
    #: truck tables that drive the user's vehicles (by vtype or vclass): table → selection
    selections: dict[str, TruckSelection] = field(default_factory=dict)

    @property
    def end_s(self) -> float:
        """The SUMO time the run ends at, at the latest [s]."""
        return self.begin_s + self.duration_s

    @property
    def user_files(self) -> tuple[Path, ...]:
        """The user's own demand files: additional files, then route files."""
        return (*self.additional, *self.routes)

    def with_truck(self, type_id: str, spec: TruckSpec) -> Scenario:
        """A copy whose truck type *type_id* is *spec* (for fleet studies)."""
        if type_id not in self.trucks:
            raise InputError(f"truck_type '{type_id}' is not a [trucks] table of the scenario"
                             f"{near_match(type_id, self.trucks)}", str(self.path))
        return replace(self, trucks={**self.trucks, type_id: spec})


def resolve_file(base: Path, value: str, what: str, source: str, key: str) -> Path:
    path = (base / value).resolve()
    if not path.is_file():
        raise InputError(f"{key}: {what} '{value}' not found (looked for {path})", source)
    return path


def truck_from_table(table: dict, where: str, source: str) -> TruckSpec:
    """A TruckSpec from ``preset = "..."`` plus any TruckSpec fields (a scenario or study table)."""
    t = TomlTable(table, where, source)
    overrides = {k: v for k, v in table.items() if k != "preset"}
    for key in overrides:
        if key not in _TRUCK_FIELDS:
            raise t._err(key, f"unknown key{near_match(key, _TRUCK_FIELDS | {'preset'})}; "
                         "expected preset or a TruckSpec field")
    name = t.get("preset", str, expect=f"a preset name: {', '.join(PRESETS)}")
    try:
        return preset(name, **overrides)
    except InputError as err:  # "unknown truck preset ..." or "<field>: expected ..."
        prefix = f"{where}.preset: " if name not in PRESETS else f"{where}."
        raise InputError(prefix + err.detail, source) from None


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Read and validate a scenario file (default: the bundled single-truck Mount Ousley case)."""
    path = Path(path or DEFAULT_SCENARIO).resolve()
    source = str(path)
    if not path.is_file():
        raise InputError("scenario file not found", source)
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"TOML syntax error: {err}", source) from None
    root = TomlTable(data, "", source)
    root.finish({"scenario", "trucks", "cars", "flows", "output", "emission", "receivers",
                 "receiver_lines", "propagation", "receiver_grids", "facade_receivers", "barriers",
                 "buildings",
                 "ground_areas"})
    base = path.parent

    sc = TomlTable(data.get("scenario", {}), "scenario", source, SCENARIO_KEYS)
    name = sc.get("name", str, default=path.stem)
    given_duration = sc.get("duration_s", float, default=None, check=lambda v: v > 0,
                            expect="a duration > 0 s")  # (a wrong value is named first)
    network = sc.get("network", str, default=None)
    profile = sc.get("profile", str, default=None)
    sumocfg_name = sc.get("sumocfg", str, default=None)
    if [network, profile, sumocfg_name].count(None) != 2:
        raise InputError("scenario: expected exactly one of 'network' (a .net.xml), 'profile' "
                         "(a grade-profile CSV) or 'sumocfg' (a SUMO .sumocfg)", source)
    cfg = read_sumocfg(resolve_file(base, sumocfg_name, "sumocfg", source, "scenario.sumocfg"),
                       source) if sumocfg_name else None
    routes, additional = _user_files(sc, base, source, network is not None)
    if cfg is not None:
        for file in (cfg.net, *cfg.routes, *cfg.additional):
            if not file.is_file():
                raise InputError(f"scenario.sumocfg: {cfg.path.name} names '{file}', which is "
                                 "not a file", source)
        routes, additional = cfg.routes, cfg.additional
    begin = cfg.begin_s if cfg is not None else 0.0
    cfg_span = cfg.end_s - begin if cfg is not None and cfg.end_s is not None else None
    if cfg_span is not None and cfg_span <= 0:
        raise InputError(f"scenario.sumocfg: {cfg.path.name} ends at {cfg.end_s:g} s, not after "
                         f"its begin {begin:g} s", source)
    if cfg_span is None:
        duration = given_duration if given_duration is not None else sc.get(
            "duration_s", float, expect="a duration > 0 s" + (
                f" (the .sumocfg {cfg.path.name} sets no end)" if cfg else ""))
    else:  # the .sumocfg's end is the cap
        duration = min(cfg_span, given_duration or cfg_span)
    step = sc.get("step_s", float, default=0.5 if cfg is None else (
        cfg.step_s or SUMO_DEFAULT_STEP_S), check=lambda v: 0 < v <= 10,
        expect="a step in (0, 10] s")
    seed = sc.get("seed", int, default=cfg.seed if cfg is not None and cfg.seed is not None
                  else 42, check=lambda v: 0 <= v < 2**31, expect="an integer in [0, 2^31)")
    step_method = sc.get("step_method", str, default="ballistic" if cfg is not None
                         and cfg.ballistic else "euler",
                         check=lambda v: v in ("euler", "ballistic"),
                         expect="'euler' or 'ballistic'")
    network_path = resolve_file(base, network, "network", source, "scenario.network") if network \
        else cfg.net if cfg is not None else None
    profile_path = resolve_file(base, profile, "profile", source, "scenario.profile") if profile \
        else None
    lanes = sc.get("lanes", int, default=2, check=lambda v: 1 <= v <= 6, expect="1 to 6 lanes")
    limit = sc.get("speed_limit_kmh", float, default=100.0, check=lambda v: 0 < v <= 200,
                   expect="a speed in (0, 200] km/h")
    two_way = sc.get("two_way", bool, default=False)
    heavy_lanes = sc.get("heavy_vehicle_lanes", list, default=None,
                         check=lambda v: bool(v) and all(
                             isinstance(k, int) and not isinstance(k, bool) and 0 <= k < 6
                             for k in v),
                         expect="a list of lane indices 0 to 5 (0 the kerb lane)")
    descent = sc.get("heavy_descent_speed_kmh", float, default=None,
                     check=lambda v: 0 < v <= 200, expect="a speed in (0, 200] km/h")
    brake_share = sc.get("engine_brake_share", float, default=DEFAULT_ENGINE_BRAKE_SHARE,
                         check=lambda v: 0 <= v <= 1, expect="a share in [0, 1]")
    brake_db = sc.get("engine_brake_delta_db", float, default=DEFAULT_ENGINE_BRAKE_DELTA_DB,
                      check=lambda v: 0 <= v <= 30, expect="a level difference in [0, 30] dB")
    # start_time is the clock time of the run's begin (a .sumocfg's begin; without start_time
    # SUMO's time is the time of day); start_clock_s is the clock at SUMO time 0
    start_time = sc.get("start_time", str, default=None, check=_is_clock,
                        expect='a time of day "HH:MM" (00:00 to 23:59)')
    start_clock = 0.0 if start_time is None else _clock_s(start_time) - begin
    sc.finish()

    trucks_table = TomlTable(data.get("trucks", {}), "trucks", source)
    trucks, selections = {}, {}
    for key, value in trucks_table.data.items():
        where = f"trucks.{key}"
        table = dict(value) if isinstance(value, dict) else value
        selection = _selection(table, where, source, bool(routes or additional))
        if selection is not None:
            selections[key] = selection
        trucks[key] = truck_from_table(table, where, source)
    for kind in ("vtype", "vclass"):
        chosen = [(getattr(sel, kind), k) for k, sel in selections.items()
                  if getattr(sel, kind) is not None]
        values = [v for v, _ in chosen]
        twice = next((v for v in values if values.count(v) > 1), None)
        if twice is not None:
            raise InputError(f"trucks: {kind} '{twice}' is selected by two tables "
                             f"({', '.join(k for v, k in chosen if v == twice)}); expected one",
                             source)
    cars_table = TomlTable(data.get("cars", {}), "cars", source)
    cars = {}
    for key, value in cars_table.data.items():
        car = TomlTable(value, f"cars.{key}", source)
        car.finish(set(CAR_VTYPE_ATTRIBUTES))
        for attr in car.data:
            car.get(attr, (str, float, int))
        cars[key] = dict(car.data)
    both = set(trucks) & set(cars)
    if both:
        raise InputError(f"vehicle type '{sorted(both)[0]}' is both a truck and a car", source)

    flows_data = data.get("flows", [])
    if not isinstance(flows_data, list) or (not flows_data and not (routes or additional)):
        raise InputError("flows: expected at least one [[flows]] table (or the scenario's own "
                         "route files: sumocfg, or network with routes)", source)
    own_types = [*(t for t in trucks if t not in selections), *cars]
    flows = tuple(_flow(f, i, source, begin, duration, own_types, selections)
                  for i, f in enumerate(flows_data))

    out = TomlTable(data.get("output", {}), "output", source, OUTPUT_KEYS)
    trace = out.get("trace", str, default="trace.parquet",
                    check=lambda v: Path(v).suffix in (".parquet", ".csv"),
                    expect="a file name ending in .parquet or .csv")
    output = OutputSpec(
        trace=trace,
        point_sources=out.get("point_sources", str, default=f"point_sources{Path(trace).suffix}",
                              check=lambda v: Path(v).suffix in (".parquet", ".csv"),
                              expect="a file name ending in .parquet or .csv"),
        point_spacing_m=out.get("point_spacing_m", float, default=10.0,
                                check=lambda v: 0.5 <= v <= 1000, expect="in [0.5, 1000] m"),
        period_s=out.get("period_s", float, default=3600.0, check=lambda v: v > 0,
                         expect="a period > 0 s"),
        bands=out.get("bands", bool, default=False),
        figures=out.get("figures", bool, default=True),
        geopackage=out.get("geopackage", bool, default=None),
        noisemodelling=out.get("noisemodelling", bool, default=False),
    )
    out.finish()
    emission = emission_spec(data.get("emission", {}), source)
    receivers = _receivers(data.get("receivers", []), data.get("receiver_lines", []),
                           source)
    pr = TomlTable(data.get("propagation", {}), "propagation", source, PROPAGATION_KEYS)
    ground = pr.get("ground_factor", (float, list), default=0.0, check=_is_ground,
                    expect="G in [0, 1], or [G_source, G_middle, G_receiver]")
    areas = ground_areas_from_tables(data.get("ground_areas", []), source)
    areas_file = _site_file(pr, "ground_areas_file", base, source)
    if (areas or areas_file) and isinstance(ground, list):
        raise InputError("propagation.ground_factor: with ground areas expected one G (the "
                         "ground outside them), not [G_source, G_middle, G_receiver]", source)
    propagation = PropagationSpec(
        ground=tuple(float(g) for g in ground) if isinstance(ground, list) else ground,
        temperature_c=pr.get("temperature_c", float, default=10.0,
                             check=lambda v: -20 <= v <= 50, expect="in [-20, 50] °C"),
        humidity_pct=pr.get("humidity_pct", float, default=70.0,
                            check=lambda v: 10 <= v <= 100, expect="in [10, 100] %"),
        cutoff_m=pr.get("cutoff_m", float, default=1000.0, check=lambda v: 0 < v <= 100_000,
                        expect="a distance in (0, 100000] m"),
        barriers=barriers_from_tables(data.get("barriers", []), source),
        buildings=buildings_from_tables(data.get("buildings", []), source),
        ground_areas=areas,
        barriers_file=_site_file(pr, "barriers_file", base, source),
        buildings_file=_site_file(pr, "buildings_file", base, source),
        ground_areas_file=areas_file,
        terrain=_site_file(pr, "terrain", base, source, "DEM"),
        ground_method=pr.get("ground_method", str, default="general",
                             check=lambda v: v in ("general", "alternative"),
                             expect="'general' (ISO 9613-2 §7.3.1) or 'alternative' (§7.3.2)"))
    grids = _receiver_grids(data.get("receiver_grids", []), source)
    facades = _facade_receivers(data.get("facade_receivers", []), source)
    if grids or facades:
        _check_slices(output.period_s, start_clock, source)
    return Scenario(sumocfg=cfg, routes=routes, additional=additional, begin_s=begin,
                    receiver_grids=grids, facade_receivers=facades,
                    selections=selections,
                    path=path, name=name, duration_s=duration, step_s=step, seed=seed,
                    step_method=step_method,
                    network=network_path, profile=profile_path, lanes=lanes,
                    speed_limit_kmh=limit, two_way=two_way, start_clock_s=start_clock,
                    heavy_vehicle_lanes=tuple(sorted(set(heavy_lanes))) if heavy_lanes else None,
                    heavy_descent_speed_kmh=descent, engine_brake_share=brake_share,
                    engine_brake_delta_db=brake_db,
                    trucks=trucks, cars=cars,
                    flows=flows,
                    output=output, emission=emission, receivers=receivers,
                    propagation=propagation, text=text)


def _site_file(table: TomlTable, key: str, base: Path, source: str,
               what: str = "GIS file") -> Path | None:
    """A ``[propagation]`` file (relative to the scenario), None when not given."""
    name = table.get(key, str, default=None)
    return resolve_file(base, name, what, source, f"propagation.{key}") if name else None


def emission_spec(table: dict, source: str) -> EmissionSpec:
    """The ``[emission]`` table of a scenario or a study file, validated (keys
    :data:`EMISSION_KEYS`; :class:`~hvsumo.emission.EmissionSpec` documents them)."""
    em = TomlTable(table, "emission", source, EMISSION_KEYS)
    return EmissionSpec(
        model=em.get("model", str, default="nord2000", check=lambda v: v in emission_models(),
                     expect=" or ".join(f"'{m}'" for m in emission_models())),
        coefficients=em.get("coefficients", str, default="2021",
                            check=lambda v: v in COEFFICIENT_SETS,
                            expect=" or ".join(f"'{c}'" for c in COEFFICIENT_SETS)),
        temperature_c=em.get("temperature_c", float, default=20.0,
                             check=lambda v: -30 <= v <= 50, expect="an air temperature in "
                             "[-30, 50] °C"),
        gradient_correction=em.get("gradient_correction", bool, default=True),
        source_heights=_source_heights(em.get("source_heights", dict, default={}), source),
    )


def _source_heights(table: dict, source: str) -> tuple[tuple[str, float, float], ...]:
    """``[emission.source_heights]``: per SUMO vClass, ``rolling_m`` and ``engine_m`` [m] above
    the road (either left out keeps the vClass's default, :mod:`hvsumo.emission.heights`)."""
    out = []
    audible = SUMO_VCLASSES - SILENT_VCLASSES
    for vclass, value in table.items():
        where = f"emission.source_heights.{vclass}"
        if vclass not in audible:
            raise InputError(f"{where}: not a SUMO vClass hvsumo hears"
                             f"{near_match(vclass, audible)}; expected a vClass such as "
                             "'passenger', 'truck' or 'trailer'", source)
        t = TomlTable(value, where, source, SOURCE_HEIGHT_KEYS)
        rolling, engine = source_heights(vclass)
        check = {"check": lambda v: 0 <= v <= MAX_SOURCE_HEIGHT_M,
                 "expect": f"a height in [0, {MAX_SOURCE_HEIGHT_M:g}] m above the road"}
        out.append((vclass, t.get("rolling_m", float, default=rolling, **check),
                    t.get("engine_m", float, default=engine, **check)))
    return tuple(out)


def _flow(data: dict, index: int, source: str, start: float, duration: float,
          types: list[str], selections: dict | None = None) -> Flow:
    f = TomlTable(data, f"flows[{index}]", source, FLOW_KEYS)
    vehicle = f.get("vehicle", str, expect="a key of [trucks] or [cars]")
    if vehicle in (selections or {}):
        raise f._err("vehicle", f"'{vehicle}' drives the vehicles of the scenario's SUMO files "
                     f"({selections[vehicle].describe()}); expected a [trucks] table without "
                     "vtype/vclass, or a [cars] table")
    if vehicle not in types:
        raise f._err("vehicle", f"unknown vehicle type '{vehicle}'{near_match(vehicle, types)}; "
                     f"expected one of {', '.join(types) or '(none declared)'}")
    stop = start + duration
    span = f"[0, duration_s = {duration:g})" if start == 0 else \
        f"[{start:g}, {stop:g}) (the .sumocfg's begin to the run's end)"
    begin = f.get("begin_s", float, default=start, check=lambda v: start <= v < stop,
                  expect=f"a time in {span} s")
    end = f.get("end_s", float, default=stop, check=lambda v: begin < v,
                expect=f"a time after begin_s = {begin:g} s")
    number = f.get("number", int, default=None, check=lambda v: v > 0, expect="an integer > 0")
    rate = f.get("vehs_per_hour", (float, list), default=None, check=_is_rates,
                 expect="a rate in (0, 20000] veh/h, or a list of hourly rates in [0, 20000]")
    if isinstance(rate, list):
        rate = tuple(float(r) for r in rate)
        if "end_s" not in f.data:
            end = min(stop, begin + 3600.0 * len(rate))
    if (number is None) == (rate is None):
        raise InputError(f"flows[{index}]: expected exactly one of 'number' or 'vehs_per_hour'",
                         source)
    speed = f.get("depart_speed_kmh", (float, str), default="max",
                  check=lambda v: v in ("max", "desired", "avg", "speedLimit", "random")
                  if isinstance(v, str) else 0 <= v <= 200,
                  expect="a speed in [0, 200] km/h or a SUMO departSpeed word like 'max'")
    lane = f.get("depart_lane", (str, int), default="best")
    poisson = f.get("poisson", bool, default=False)
    direction = f.get("direction", str, default="north", check=lambda v: v in DIRECTIONS,
                      expect=" or ".join(f"'{d}'" for d in DIRECTIONS))
    edge = dict(check=bool, expect="a SUMO edge id")
    from_edge = f.get("from", str, default=None, **edge)
    to_edge = f.get("to", str, default=None, **edge)
    edges = f.get("edges", list, default=None, check=lambda v: bool(v) and all(
        isinstance(e, str) and e for e in v), expect="a list of SUMO edge ids")
    if (from_edge is None) != (to_edge is None):
        raise f._err("from" if from_edge is None else "to", "missing; 'from' and 'to' go "
                     "together (the edge ids where the flow enters and leaves)")
    routed = [k for k in ("from", "edges", "direction") if k in f.data]
    if len(routed) > 1:
        raise InputError(f"flows[{index}]: expected one of 'from'/'to', 'edges' or "
                         f"'direction', got {' and '.join(routed)}", source)
    f.finish()
    return Flow(vehicle=vehicle, begin_s=begin, end_s=end, depart_speed_kmh=speed,
                depart_lane=str(lane), number=number, vehs_per_hour=rate, poisson=poisson,
                direction=direction, from_edge=from_edge, to_edge=to_edge,
                edges=tuple(edges) if edges else None)


def _is_rates(value) -> bool:
    """One rate in (0, 20000] veh/h, or a non-empty list of hourly rates in [0, 20000]."""
    if isinstance(value, list):
        return bool(value) and any(r > 0 for r in value if _is_number(r)) and all(
            _is_number(r) and 0 <= r <= 20000 for r in value)
    return 0 < value <= 20000


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _user_files(sc: TomlTable, base: Path, source: str,
                with_network: bool) -> tuple[tuple[Path, ...], tuple[Path, ...]]:
    """``[scenario] routes`` and ``additional`` (only beside ``network``), resolved."""
    found = []
    for key in ("routes", "additional"):
        names = sc.get(key, list, default=[], check=lambda v: all(
            isinstance(n, str) and n for n in v), expect="a list of SUMO file names")
        if names and not with_network:
            raise sc._err(key, "goes with 'network' (a .sumocfg lists its own files; a profile's "
                          "network is hvsumo's)")
        found.append(tuple(resolve_file(base, n, key.rstrip("s") + " file", source,
                                        f"scenario.{key}") for n in names))
    return found[0], found[1]


def _selection(table, where: str, source: str, has_files: bool) -> TruckSelection | None:
    """The ``vtype`` or ``vclass`` of a truck table (removed from *table*), or None."""
    if not isinstance(table, dict) or not ({"vtype", "vclass"} & set(table)):
        return None
    t = TomlTable(table, where, source)
    vtype = t.get("vtype", str, default=None, check=bool, expect="a vType id")
    vclass = t.get("vclass", str, default=None, check=lambda v: v in SUMO_VCLASSES,
                   expect="a SUMO vClass such as 'trailer', 'truck' or 'bus'")
    if vtype is not None and vclass is not None:
        raise t._err("vclass", "is given with vtype; expected one of them")
    if not has_files:
        raise t._err("vtype" if vtype is not None else "vclass", "selects vehicles of the "
                     "scenario's own SUMO files, but it has none; expected [scenario] sumocfg, "
                     "or network with routes")
    table.pop("vtype", None)
    table.pop("vclass", None)
    return TruckSelection(vtype=vtype, vclass=vclass, explicit_axles="axles" in table)


def _is_clock(text: str) -> bool:
    hours, sep, minutes = text.partition(":")
    return (sep == ":" and len(minutes) == 2 and hours.isdigit() and minutes.isdigit()
            and int(hours) < 24 and int(minutes) < 60)


def _clock_s(text: str) -> float:
    """Seconds after midnight of a time of day ``"HH:MM"``."""
    hours, _, minutes = text.partition(":")
    return 3600.0 * int(hours) + 60.0 * int(minutes)


def _is_ground(value) -> bool:
    values = value if isinstance(value, list) else [value]
    return len(values) in (1, 3) and all(_is_number(g) and 0 <= g <= 1 for g in values) and (
        not isinstance(value, list) or len(values) == 3)


def _receiver_grids(tables, source: str) -> tuple[ReceiverGrid, ...]:
    """The ``[[receiver_grids]]`` tables (:class:`ReceiverGrid`), validated; unique names."""
    out = []
    for i, table in enumerate(array_of_tables(tables, "receiver_grids", source)):
        g = TomlTable(table, f"receiver_grids[{i}]", source, RECEIVER_GRID_KEYS)
        name = g.get("name", str, check=lambda v: bool(v) and v.isidentifier(),
                     expect="a name of letters, digits and _")
        spacing = g.get("spacing_m", float, check=lambda v: v > 0, expect="a spacing > 0 m")
        height = g.get("height_m", float, default=4.0, check=lambda v: 0 < v <= 100,
                       expect="a height in (0, 100] m")
        if ("bbox_m" in table) == ("buffer_m" in table):
            raise g._err("bbox_m", "expected exactly one of bbox_m = [xmin, ymin, xmax, ymax] "
                         "or buffer_m (around the roads)")
        bbox = buffer = None
        if "bbox_m" in table:
            bbox = g.get("bbox_m", list, check=lambda v: len(v) == 4 and all(
                _is_number(x) and math.isfinite(x) for x in v),
                expect="[xmin, ymin, xmax, ymax] in network coordinates [m]")
            bbox = tuple(float(x) for x in bbox)
            if not (bbox[0] < bbox[2] and bbox[1] < bbox[3]):
                raise g._err("bbox_m", f"{list(bbox)} is empty or inverted; expected xmin < "
                             "xmax and ymin < ymax")
            if "edges" in table:
                raise g._err("edges", "is given with bbox_m; expected edges with buffer_m")
        else:
            buffer = g.get("buffer_m", float, check=lambda v: v > 0,
                           expect="a distance > 0 m around the roads")
        edges = g.get("edges", list, default=[], check=lambda v: all(
            isinstance(e, str) and e for e in v), expect="a list of edge ids")
        out.append(ReceiverGrid(name, spacing, height, bbox, buffer, tuple(edges),
                                g.get("allow_large", bool, default=False)))
        g.finish()
    names = [g.name for g in out]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate:
        raise InputError(f"receiver_grids: the name '{duplicate}' is used twice; expected "
                         "unique names", source)
    return tuple(out)


def _facade_receivers(tables, source: str) -> tuple[FacadeReceivers, ...]:
    """The ``[[facade_receivers]]`` tables (:class:`FacadeReceivers`), validated."""
    out = []
    for i, table in enumerate(array_of_tables(tables, "facade_receivers", source)):
        f = TomlTable(table, f"facade_receivers[{i}]", source, FACADE_KEYS)
        out.append(FacadeReceivers(
            f.get("name", str, check=bool, expect="a non-empty string"),
            f.get("spacing_m", float, check=lambda v: v > 0, expect="a spacing > 0 m"),
            f.get("offset_m", float, default=1.0, check=lambda v: 0 < v <= 10,
                  expect="a distance in (0, 10] m in front of the façade"),
            f.get("height_m", float, default=4.0, check=lambda v: 0 < v <= 100,
                  expect="a height in (0, 100] m")))
        f.finish()
    return tuple(out)


def _check_slices(period_s: float, start_clock_s: float, source: str) -> None:
    """With receiver grids the map's periods are cut from the slices of ``[output] period_s``
    (:func:`hvsumo.noise_map.map_periods`): each must lie within one clock hour."""
    if abs(3600.0 / period_s - round(3600.0 / period_s)) > 1e-9 or \
            abs(start_clock_s / period_s - round(start_clock_s / period_s)) > 1e-9:
        raise InputError(f"output.period_s: {period_s:g} s with receiver_grids or "
                         "facade_receivers; expected a "
                         "divisor of 3600 s (e.g. 900, 3600) on whose multiples the start "
                         "time falls, so that each slice lies within one clock hour", source)


def _receivers(tables, lines, source: str) -> tuple[Receiver, ...]:
    """The ``[[receivers]]`` tables (along the road, or by x_m, y_m, z_m) and the receivers of
    the ``[[receiver_lines]]`` (one per offset, named ``<line>_<offset>m``); unique names."""
    array_of_tables(tables, "receivers", source)
    array_of_tables(lines, "receiver_lines", source)
    out = []
    for i, table in enumerate(tables):
        r = TomlTable(table, f"receivers[{i}]", source, RECEIVER_KEYS)
        name = r.get("name", str, check=bool, expect="a non-empty string")
        facade = r.get("facade", bool, default=False)
        if {"x_m", "y_m", "z_m"} & set(table):
            for along in ("chainage_m", "offset_m"):
                if along in table:
                    raise r._err(along, "is given with x_m, y_m, z_m; expected a receiver "
                                 "either along the road (chainage_m, offset_m, height_m) or "
                                 "by coordinates (x_m, y_m, z_m)")
            if "height_m" in table and "z_m" in table:
                raise r._err("height_m", "is given with z_m; expected either z_m (the "
                             "receiver's elevation) or height_m (above the nearest road)")
            # x_m, y_m and height_m: z is the nearest road surface's + height_m (placement)
            above = "height_m" in table
            xyz = tuple(r.get(k, float, expect="a network coordinate [m] (x_m, y_m and z_m "
                              "or height_m go together)")
                        for k in ("x_m", "y_m", *(() if above else ("z_m",))))
            if above:
                height = r.get("height_m", float, check=lambda v: 0 < v <= 100,
                               expect="a height in (0, 100] m")
                out.append(Receiver(name=name, facade=facade, xyz_m=(*xyz, math.nan),
                                    height_m=height))
            else:
                out.append(Receiver(name=name, facade=facade, xyz_m=xyz))
        else:
            out.append(Receiver(
                name=name,
                chainage_m=r.get("chainage_m", float, check=lambda v: v >= 0,
                                 expect="a chainage ≥ 0 m (or x_m, y_m, z_m)"),
                offset_m=r.get("offset_m", float, check=lambda v: abs(v) >= 1,
                               expect="a lateral distance of at least 1 m from the reference "
                                      "line"),
                height_m=r.get("height_m", float, default=1.5, check=lambda v: 0 < v <= 100,
                               expect="a height in (0, 100] m"),
                facade=facade))
        r.finish()
    for i, table in enumerate(lines):
        r = TomlTable(table, f"receiver_lines[{i}]", source, RECEIVER_LINE_KEYS)
        name = r.get("name", str, check=bool, expect="a non-empty string")
        chainage = r.get("chainage_m", float, check=lambda v: v >= 0, expect="a chainage ≥ 0 m")
        offsets = r.get("offsets_m", list, check=lambda v: bool(v) and all(
            _is_number(o) and abs(o) >= 1 for o in v), expect="a list of lateral distances, "
            "each at least 1 m from the reference line")
        height = r.get("height_m", float, default=1.5, check=lambda v: 0 < v <= 100,
                       expect="a height in (0, 100] m")
        facade = r.get("facade", bool, default=False)
        r.finish()
        out.extend(Receiver(name=f"{name}_{o:+g}m", chainage_m=chainage, offset_m=float(o),
                            height_m=height, facade=facade, line=name) for o in offsets)
    names = [r.name for r in out]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate:
        raise InputError(f"receivers: the name '{duplicate}' is used twice (receiver lines "
                         "name theirs <line>_<offset>m); expected unique names", source)
    return tuple(out)
