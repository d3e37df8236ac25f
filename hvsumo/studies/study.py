"""Batch fleet study files (TOML) → a validated, frozen :class:`Study`.

A study runs many truck configurations (its *members*) over one road: either with the
vectorised full-throttle profile solver (:func:`hvsumo.profile.solve_fleet`, no SUMO), or as one
SUMO scenario run per member and seed, the scenario's truck type replaced by the member.
:func:`hvsumo.studies.batch.run_batch` runs it. Every problem ends as one
:class:`~hvsumo.errors.InputError` line naming the file and the key.

Schema
------
Paths are relative to the study file. Keys of the mode not chosen are still checked (so one file
switches mode by its ``mode`` line) but not used.

``[study]``

=============  ========================================================================== =========
key            value                                                                      default
=============  ========================================================================== =========
``name``       a string: the study's title                                                file stem
``mode``       ``"analytic"`` (vectorised profile solver, no SUMO) or ``"sumo"`` (one     required
               scenario run per member and seed)
``profile``    grade-profile CSV (``start_m,end_m,grade_pct`` or                          required
               ``chainage_m,elevation_m``)                                                (analytic)
``scenario``   scenario TOML (see the README, "Scenario files")                           required
                                                                                          (sumo)
``truck_type`` a ``[trucks]`` key of the scenario: the truck type every member replaces  the only
               (its flows, depart speeds and lanes are kept)                              truck type
``seeds``      non-empty array of distinct integers in [0, 2^31): one SUMO run per        [scenario
               member and seed                                                            seed]
``v0_kmh``     analytic entry speed [km/h] in (0, 200] (in sumo mode the scenario's       100
               flows set the departures)
``step_m``     analytic integration step [m] in (0, 50]                                   1
``chunk_size`` analytic members solved together in one run (bounds memory: a chunk of n   1000
               members on a 5 km profile at 1 m holds a few n × 5001 float64 arrays),
               an integer in [1, 100000]
=============  ========================================================================== =========

``[emission]`` (optional): the emission model and its settings, the same table as a
scenario's (:func:`hvsumo.scenario.emission_spec`; e.g. ``model = "cnossos"``). Analytic mode
uses it (default: the paper's model, ``"nord2000"``); in sumo mode it replaces the scenario's
``[emission]`` where given.

``[[fleet]]`` (zero or more): ``preset = "<a name of hvsumo.PRESETS>"`` and any
:class:`~hvsumo.dynamics.TruckSpec` field (``mass_kg``, ``power_kw``, ``axles``, ...) overriding
the preset's, e.g. ``preset = "b-double-9"`` and ``mass_kg = 68000``.

``[sweep]`` (optional): ``preset = "..."`` and one or more TruckSpec fields, each a non-empty
array of distinct numbers (or one number: a fixed override). The members are the Cartesian
product of the arrays, in the order the keys are written, the last key varying fastest.

A study needs at least one member, and at most 1,000,000.

Members
-------
:attr:`Study.members` is a tuple of ``(member_id, TruckSpec)``. Ids depend only on the file:
``fleet-000-semi-6`` (the index of the ``[[fleet]]`` table and its preset) and ``sweep-0007``
(the index in the product above), zero-padded so that they sort in file order. A member's
``TruckSpec.name`` reads like ``b-double-9 (power_kw=300, mass_kg=50000)``.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from hvsumo.dynamics import NUMERIC_FIELDS, TruckSpec
from hvsumo.emission import EmissionSpec
from hvsumo.errors import InputError, near_match
from hvsumo.fleet import PRESETS, preset
from hvsumo.profile import GradeProfile
from hvsumo.scenario import (
    emission_spec,
    load_scenario,
    resolve_file,
    truck_from_table,
)
from hvsumo.toml_table import TomlTable

#: Study modes: the vectorised profile solver, or one SUMO run per member and seed.
MODES = ("analytic", "sumo")
#: Most members a study may have.
MAX_MEMBERS = 1_000_000
#: TruckSpec fields a [[fleet]] table or the [sweep] may set.
TRUCK_FIELDS = NUMERIC_FIELDS


@dataclass(frozen=True)
class Study:
    """A validated fleet study; paths are absolute.

    Attributes
    ----------
    path : pathlib.Path
        The study file.
    name : str
    mode : {"analytic", "sumo"}
    profile : pathlib.Path or None
        Grade-profile CSV (analytic mode; checked whenever given).
    scenario : pathlib.Path or None
        Scenario TOML (sumo mode; checked whenever given).
    truck_type : str or None
        The scenario's truck type each member replaces (None without a scenario).
    seeds : tuple of int
        Seeds of the SUMO runs of each member (sumo mode).
    v0_kmh : float
        Analytic entry speed [km/h].
    step_m : float
        Analytic integration step [m].
    chunk_size : int
        Analytic members per run.
    members : tuple of (str, TruckSpec)
        Member id and truck, in id order.
    emission : EmissionSpec or None
        The study's ``[emission]`` table (None without one: analytic mode then uses the paper's
        model, sumo mode the scenario's).
    text : str
        The file's text (hashed into the batch summary).
    """

    path: Path
    name: str
    mode: str
    profile: Path | None
    scenario: Path | None
    truck_type: str | None
    seeds: tuple[int, ...]
    v0_kmh: float
    step_m: float
    chunk_size: int
    members: tuple[tuple[str, TruckSpec], ...]
    emission: EmissionSpec | None = None
    text: str = field(repr=False, default="")

    @property
    def member_ids(self) -> list[str]:
        """The member ids, in order."""
        return [member_id for member_id, _ in self.members]


#: The keys of the [study] table (an unknown one is reported before anything else).
STUDY_KEYS = {"name", "mode", "profile", "scenario", "truck_type", "seeds", "v0_kmh", "step_m",
              "chunk_size"}


def load_study(path: str | Path) -> Study:
    """Read and validate a study file (schema: this module's docstring).

    Raises
    ------
    InputError
        One line naming the file and the key: a missing file, TOML syntax, unknown keys (with
        a near-match suggestion), wrong types, an unknown mode or preset, empty or duplicate
        sweep values, non-physical TruckSpec values (``sweep.power_kw``, ``fleet[1].mass_kg``),
        a missing or invalid profile or scenario, a truck_type the scenario lacks, bad seeds.
    """
    path = Path(path).resolve()
    source = str(path)
    if not path.is_file():
        raise InputError("study file not found", source)
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"TOML syntax error: {err}", source) from None
    TomlTable(data, "", source).finish({"study", "fleet", "sweep", "emission"})
    if "study" not in data:
        raise InputError("missing the [study] table", source)
    st = TomlTable(data["study"], "study", source, STUDY_KEYS)
    name = st.get("name", str, default=path.stem, check=bool, expect="a non-empty string")
    mode = st.get("mode", str, expect=" or ".join(f"'{m}'" for m in MODES),
                  check=lambda v: v in MODES)
    profile = _optional_file(st, "profile", path.parent, mode == "analytic",
                             "a grade-profile CSV (required in analytic mode)")
    if profile is not None:
        GradeProfile.from_csv(profile)  # its own errors name the profile file and line
    scenario_path = _optional_file(st, "scenario", path.parent, mode == "sumo",
                                   "a scenario TOML (required in sumo mode)")
    truck_type, seeds = _scenario_keys(st, scenario_path)
    v0 = st.get("v0_kmh", float, default=100.0, check=lambda v: 0 < v <= 200,
                expect="a speed in (0, 200] km/h")
    step = st.get("step_m", float, default=1.0, check=lambda v: 0 < v <= 50,
                  expect="a step in (0, 50] m")
    chunk = st.get("chunk_size", int, default=1000, check=lambda v: 1 <= v <= 100_000,
                   expect="an integer in [1, 100000]")
    st.finish()
    members = [*_fleet_members(data.get("fleet", []), source),
               *(_sweep_members(data["sweep"], source) if "sweep" in data else ())]
    if not members:
        raise InputError("no members; expected at least one [[fleet]] table or a [sweep]", source)
    emission = emission_spec(data["emission"], source) if "emission" in data else None
    return Study(path=path, name=name, mode=mode, profile=profile, scenario=scenario_path,
                 truck_type=truck_type, seeds=seeds, v0_kmh=v0, step_m=step, chunk_size=chunk,
                 members=tuple(members), emission=emission, text=text)


def _optional_file(table: TomlTable, key: str, base: Path, required: bool,
                   expect: str) -> Path | None:
    """A path key resolved against *base*; InputError if missing when *required* or not found."""
    value = table.get(key, str, default=... if required else None, expect=expect)
    if value is None:
        return None
    return resolve_file(base, value, key, table.source, f"{table.where}.{key}")


def _scenario_keys(st: TomlTable, scenario_path: Path | None) -> tuple[str | None, tuple[int, ...]]:
    """``truck_type`` and ``seeds``, checked against the scenario when there is one."""
    truck_type = st.get("truck_type", str, default=None)
    seeds = _seeds(st)
    if scenario_path is None:
        return truck_type, seeds or ()
    scenario = load_scenario(scenario_path)
    types = list(scenario.trucks)
    if truck_type is None:
        if len(types) != 1:
            raise st._err("truck_type", "missing; expected the scenario truck type each member "
                          f"replaces, one of {', '.join(types) or '(none declared)'}")
        truck_type = types[0]
    elif truck_type not in scenario.trucks:
        raise st._err("truck_type", f"'{truck_type}' is not a [trucks] table of "
                      f"{scenario_path.name}{near_match(truck_type, types)}; expected one of "
                      f"{', '.join(types) or '(none declared)'}")
    return truck_type, seeds or (scenario.seed,)


def _seeds(st: TomlTable) -> tuple[int, ...] | None:
    """``seeds``: a non-empty array of distinct integers in [0, 2^31), or None if not given."""
    expect = "a non-empty array of integers in [0, 2^31)"
    seeds = st.get("seeds", list, default=None, expect=expect)
    if seeds is None:
        return None
    if not seeds:
        raise st._err("seeds", f"expected {expect}, got []")
    for i, seed in enumerate(seeds):
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise st._err(f"seeds[{i}]", f"expected an integer in [0, 2^31), got {seed!r}")
    if len(set(seeds)) != len(seeds):
        duplicate = next(s for s in seeds if seeds.count(s) > 1)
        raise st._err("seeds", f"duplicate seed {duplicate}; expected distinct seeds")
    return tuple(seeds)


def _fleet_members(tables, source: str) -> list[tuple[str, TruckSpec]]:
    """The ``[[fleet]]`` tables as (``fleet-000-<preset>``, TruckSpec)."""
    if not isinstance(tables, list):
        raise InputError("fleet: expected [[fleet]] tables (an array of tables), got "
                         f"{type(tables).__name__}", source)
    width = max(3, len(str(len(tables) - 1)))
    members = []
    for i, table in enumerate(tables):
        spec = truck_from_table(table, f"fleet[{i}]", source)
        overrides = {k: v for k, v in table.items() if k != "preset"}
        members.append((f"fleet-{i:0{width}d}-{spec.name}",
                        replace(spec, name=_member_name(spec.name, overrides))))
    return members


def _sweep_members(data, source: str) -> list[tuple[str, TruckSpec]]:
    """The ``[sweep]`` grid as (``sweep-0000``, TruckSpec), last key varying fastest."""
    sw = TomlTable(data, "sweep", source)
    base = sw.get("preset", str, expect=f"a preset name: {', '.join(PRESETS)}")
    if base not in PRESETS:
        raise sw._err("preset", f"unknown truck preset '{base}'{near_match(base, PRESETS)}; "
                      f"expected one of {', '.join(PRESETS)}")
    grid = {key: _sweep_values(sw, key) for key in data if key != "preset"}
    if not grid:
        raise InputError("sweep: no TruckSpec field to sweep; expected e.g. "
                         "power_kw = [300, 400, 500]", source)
    n = math.prod(len(values) for values in grid.values())
    if n > MAX_MEMBERS:
        raise InputError(f"sweep: {n} combinations; expected at most {MAX_MEMBERS}", source)
    width = max(4, len(str(n - 1)))
    members = []
    for i, combination in enumerate(itertools.product(*grid.values())):
        member_id = f"sweep-{i:0{width}d}"
        overrides = dict(zip(grid, combination, strict=True))
        try:
            spec = preset(base, **overrides)
        except InputError as err:  # "<field>: expected ..." from TruckSpec
            raise InputError(f"sweep.{err.detail} (member {member_id}: "
                             f"{_overrides_text(overrides)})", source) from None
        members.append((member_id, replace(spec, name=_member_name(base, overrides))))
    return members


def _sweep_values(sw: TomlTable, key: str) -> list[float]:
    """One swept field's values: a non-empty array of distinct numbers, or one number."""
    if key not in TRUCK_FIELDS:
        raise sw._err(key, f"unknown key{near_match(key, {*TRUCK_FIELDS, 'preset'})}; "
                      "expected preset or a TruckSpec field")
    expect = "a non-empty array of numbers (or one number)"
    value = sw.get(key, (list, int, float), expect=expect)
    values = value if isinstance(value, list) else [value]
    if not values:
        raise sw._err(key, f"expected {expect}, got []")
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise sw._err(f"{key}[{i}]", f"expected a finite number, got {v!r}")
    if len(set(values)) != len(values):
        duplicate = next(v for v in values if values.count(v) > 1)
        raise sw._err(key, f"duplicate value {duplicate!r}; expected distinct values")
    return values


def _overrides_text(overrides: dict) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, int | float) else f"{k}={v!r}"
                     for k, v in overrides.items())


def _member_name(preset_name: str, overrides: dict) -> str:
    """``preset`` or ``preset (field=value, ...)``."""
    return f"{preset_name} ({_overrides_text(overrides)})" if overrides else preset_name
