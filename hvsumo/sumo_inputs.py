"""A user's own SUMO files, read without SUMO: a ``.sumocfg``'s inputs and times, the vTypes of
route and additional files, and which vehicles hvsumo drives and how the rest are heard.

SUMO runs the user's files itself (``sumo -c cfg`` or ``-n net -r ... -a ...``); hvsumo only needs
to know, before the run, the vType ids, their vClasses, their ``<param key="axles">`` and the
members of each ``vTypeDistribution``, to pick the vehicles its ``[trucks.<name>]`` tables drive
(``vtype = "..."`` or ``vclass = "..."``) and to give every other vehicle its emission category.
Paths in a ``.sumocfg`` are relative to the ``.sumocfg``'s folder (SUMO's rule).

Vehicle classes (SUMO's vClass of a vType; SUMO's default ``passenger``):

* heavy, :data:`HEAVY_VCLASSES`: ``delivery``, ``truck``, ``trailer``, ``bus``, ``coach``. A heavy
  vehicle hvsumo does not drive is heard as a heavy vehicle with the axles of its vType's
  ``<param key="axles" value="N"/>``, else :data:`HEAVY_VCLASSES`' default for its vClass; its
  engine load is 0 (SUMO's car-following drives it, as ``--trucks sumo`` does).
* left out of the noise, :data:`SILENT_VCLASSES`: pedestrians, bicycles, rail, ships, …
  (no road-vehicle model covers them); they are counted in the summary.
* every other vClass (passenger, taxi, motorcycle, emergency, …) is a light vehicle.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

from hvsumo.errors import InputError, near_match

if TYPE_CHECKING:
    from hvsumo.emission.registry import EmissionSpec

#: Heavy vClasses → their default number of axles (without an ``axles`` param): a delivery
#: van, a city bus and a rigid truck's chassis have two axles (CNOSSOS-EU category 2, medium
#: heavy), a SUMO ``truck`` (rigid) three, a coach three (a tri-axle touring coach), a
#: ``trailer`` (articulated) six, as the semi-trailer preset ``semi-6`` (category 3).
HEAVY_VCLASSES = {"delivery": 2, "bus": 2, "truck": 3, "coach": 3, "trailer": 6}
#: vClasses no road-vehicle emission model covers: left out of the noise, counted in the summary.
SILENT_VCLASSES = frozenset({
    "pedestrian", "bicycle", "scooter", "wheelchair", "tram", "rail_urban", "rail",
    "rail_electric", "rail_fast", "subway", "cable_car", "ship", "container", "drone",
    "aircraft"})
#: Every vClass SUMO knows (SUMO 1.28).
SUMO_VCLASSES = frozenset({
    "private", "emergency", "authority", "army", "vip", "passenger", "hov", "taxi", "evehicle",
    "motorcycle", "moped", "custom1", "custom2", *HEAVY_VCLASSES, *SILENT_VCLASSES})
#: SUMO's built-in vTypes (what a vehicle without a ``type`` gets) and their vClasses.
SUMO_DEFAULT_VTYPES = {"DEFAULT_VEHTYPE": "passenger", "DEFAULT_BIKETYPE": "bicycle",
                       "DEFAULT_PEDTYPE": "pedestrian", "DEFAULT_TAXITYPE": "taxi",
                       "DEFAULT_RAILTYPE": "rail", "DEFAULT_CONTAINERTYPE": "container"}


@dataclass(frozen=True)
class SumoConfig:
    """What hvsumo reads of a ``.sumocfg`` (paths absolute; times [s]; None: not set)."""

    path: Path
    net: Path | None
    routes: tuple[Path, ...]
    additional: tuple[Path, ...]
    begin_s: float = 0.0
    end_s: float | None = None
    step_s: float | None = None
    seed: int | None = None
    fcd_output: str | None = None
    ballistic: bool | None = None


def _time_s(text: str) -> float:
    """A SUMO time value: seconds, or ``[[D:]H:]M:S``."""
    parts = text.strip().split(":")
    value = 0.0
    for part in parts:
        value = 60.0 * value + float(part)
    if len(parts) == 4:  # D:H:M:S
        head, *_ = parts
        value += float(head) * (86400.0 - 60.0 ** 3)
    return value


def _files(value: str, base: Path) -> tuple[Path, ...]:
    names = [n for n in value.replace(",", " ").split() if n]
    return tuple((base / n).resolve() for n in names)


def read_sumocfg(path: Path, source: str, key: str = "scenario.sumocfg") -> SumoConfig:
    """The inputs and times of the ``.sumocfg`` at *path* (*source*: the scenario file).

    Raises
    ------
    InputError
        One line naming the ``.sumocfg`` when it is not XML, has no net-file, or a time or seed
        that is not a number.
    """
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise InputError(f"{key}: {path}: not a SUMO configuration ({err})", source) from None
    values: dict[str, str] = {}
    for element in root.iter():
        if "value" in element.attrib and element.tag not in values:
            values[element.tag] = element.attrib["value"]
    base = path.parent

    def number(name: str, kind=float):
        if name not in values:
            return None
        try:
            value = _time_s(values[name]) if kind is float else int(values[name])
        except ValueError:
            raise InputError(f"{key}: {path}: <{name} value=\"{values[name]}\"/> is not a "
                             f"{'time' if kind is float else 'whole number'}", source) from None
        return value if kind is not float or math.isfinite(value) else None

    net = _files(values.get("net-file", ""), base)
    if len(net) != 1:
        raise InputError(f"{key}: {path}: expected one <net-file value=\"...\"/>", source)
    end = number("end")
    return SumoConfig(
        path=path, net=net[0], routes=_files(values.get("route-files", ""), base),
        additional=_files(values.get("additional-files", ""), base),
        begin_s=number("begin") or 0.0, end_s=end if end is not None and end >= 0 else None,
        step_s=number("step-length"), seed=number("seed", int),
        fcd_output=values.get("fcd-output"),
        ballistic=values["step-method.ballistic"].strip().lower() in ("true", "1", "yes", "on")
        if "step-method.ballistic" in values else None)


@dataclass(frozen=True)
class VType:
    """One vType of the user's files: its vClass, its ``axles`` param (None without) and the
    file that defines it."""

    id: str
    vclass: str
    axles: int | None
    file: Path | None


@dataclass(frozen=True)
class VTypeCatalogue:
    """The vTypes of route and additional files, and the members of each vTypeDistribution."""

    types: dict[str, VType]
    distributions: dict[str, tuple[str, ...]]


def read_vtypes(files: Iterable[Path], source: str) -> VTypeCatalogue:
    """Every ``<vType>`` (also inside a ``<vTypeDistribution>``) and every distribution's members
    (inline vTypes and its ``vTypes`` attribute) of *files*, streamed (large route files), plus
    SUMO's built-in types (:data:`SUMO_DEFAULT_VTYPES`).

    A file that is not XML is left to SUMO (which refuses it with its own message).

    Raises
    ------
    InputError
        For an ``axles`` param that is not a whole number ≥ 2, naming the file and the vType.
    """
    types = {k: VType(k, v, None, None) for k, v in SUMO_DEFAULT_VTYPES.items()}
    distributions: dict[str, tuple[str, ...]] = {}
    for path in files:
        stack: list[str] = []
        members: dict[str, list[str]] = {}
        root, depth = None, 0
        try:
            for event, element in ET.iterparse(path, events=("start", "end")):
                tag = element.tag
                if event == "start":
                    root = element if root is None else root
                    depth += 1
                    if tag == "vTypeDistribution":
                        name = element.attrib.get("id", "")
                        stack.append(name)
                        members[name] = element.attrib.get("vTypes", "").split()
                    continue
                depth -= 1
                if tag == "vType":
                    vtype = _vtype(element, path, source)
                    types[vtype.id] = vtype
                    if stack:
                        members[stack[-1]].append(vtype.id)
                elif tag == "vTypeDistribution":
                    name = stack.pop()
                    distributions[name] = tuple(members.pop(name))
                if depth == 1:  # a top-level element read: memory stays that of one
                    root.clear()
        except ET.ParseError:
            continue  # SUMO refuses it, in its own words
    return VTypeCatalogue(types, distributions)


def _vtype(element: ET.Element, path: Path, source: str) -> VType:
    vid = element.attrib.get("id", "")
    axles = None
    for param in element.iter("param"):
        if param.attrib.get("key") == "axles":
            text = param.attrib.get("value", "")
            try:
                axles = int(text)
            except ValueError:
                axles = 0
            if axles < 2:
                raise InputError(f"{path}: vType '{vid}': <param key=\"axles\" "
                                 f"value=\"{text}\"/>; expected a whole number ≥ 2", source)
    return VType(vid, element.attrib.get("vClass", "passenger"), axles, path)


@dataclass(frozen=True)
class TruckSelection:
    """Which SUMO vehicles a ``[trucks.<name>]`` table drives: those of one vType (or of the
    members of a vTypeDistribution of that id), or every vehicle of one vClass."""

    vtype: str | None = None
    vclass: str | None = None
    #: the table sets ``axles`` itself (else a vType's ``axles`` param gives it)
    explicit_axles: bool = False

    def describe(self) -> str:
        return f"vtype = '{self.vtype}'" if self.vtype is not None else \
            f"vclass = '{self.vclass}'"


@dataclass(frozen=True)
class VehicleTypes:
    """How a run treats every vType.

    Attributes
    ----------
    driven : dict
        vType id → TruckSpec of the vehicles hvsumo drives (its own truck types first, in the
        scenario's order, then the user's selected vTypes).
    tables : dict
        Truck table → the vType ids it drives (a table of hvsumo's own type: that type).
    adopted : frozenset
        The driven vTypes of the user's files: hvsumo sets, per vehicle at its departure, what
        its control needs (:mod:`hvsumo.sumo.control`).
    heavy_axles : dict
        vType id → axles of every heavy vType (driven or not).
    silent : frozenset
        vTypes left out of the noise (:data:`SILENT_VCLASSES`).
    all_types : tuple
        Every vType of the run: hvsumo's trucks and cars, then the user's.
    warnings : tuple
        One line per selection that matches no vType.
    vclasses : dict
        vType id → SUMO vClass of every vType that is not driven (hvsumo's cars: their
        ``vClass``, default ``passenger``).
    """

    driven: dict
    tables: dict[str, tuple[str, ...]]
    adopted: frozenset[str]
    heavy_axles: dict[str, float]
    silent: frozenset[str]
    all_types: tuple[str, ...]
    warnings: tuple[str, ...] = field(default=())
    vclasses: dict[str, str] = field(default_factory=dict)

    def source_heights(self, emission: EmissionSpec) -> dict[str, tuple[float, float]]:
        """vType id → (rolling_m, engine_m), the heights above the road [m] of its rolling and
        engine noise sources, for every vType of the run (:attr:`all_types`): a driven vType's
        from its TruckSpec (``rolling_source_height_m``, ``engine_source_height_m``), any other
        by its vClass (*emission*'s ``[emission.source_heights]`` over the defaults of
        :mod:`hvsumo.emission.heights`)."""
        return {t: (self.driven[t].rolling_source_height_m, self.driven[t].engine_source_height_m)
                if t in self.driven else emission.heights(self.vclasses.get(t, "passenger"))
                for t in self.all_types}


def resolve_vehicle_types(trucks: Mapping, selections: Mapping[str, TruckSelection],
                          cars: Mapping[str, Mapping], catalogue: VTypeCatalogue | None,
                          source: str = "") -> VehicleTypes:
    """Which vTypes hvsumo drives with which TruckSpec, and how every other one is heard.

    *trucks*: table → TruckSpec; the tables in *selections* pick vTypes of the *catalogue*, the
    others are hvsumo's own vTypes (written into its demand). A ``vtype`` table wins over a
    ``vclass`` table for the same vType. A driven vType's ``axles`` param gives the TruckSpec's
    axles unless the table sets ``axles`` itself (:attr:`TruckSelection.explicit_axles`).
    """
    catalogue = catalogue or VTypeCatalogue({}, {})
    own = {name: spec for name, spec in trucks.items() if name not in selections}
    driven = dict(own)
    tables = {name: (name,) for name in own}
    heavy = {name: float(spec.axles) for name, spec in own.items()}  # ([cars] are light)
    user = {k: v for k, v in catalogue.types.items() if k not in driven and k not in cars}
    warnings = []
    chosen: dict[str, str] = {}  # vType → table
    by_vtype = [(n, s) for n, s in selections.items() if s.vtype is not None]
    by_vclass = [(n, s) for n, s in selections.items() if s.vclass is not None]
    for name, sel in by_vtype + by_vclass:  # vtype tables first: they win
        if sel.vtype is not None:
            matched = list(catalogue.distributions.get(sel.vtype, ()))
            if sel.vtype in user:
                matched.append(sel.vtype)
            matched = [m for m in matched if m in user]
        else:
            matched = [k for k, v in user.items() if v.vclass == sel.vclass]
        taken = [m for m in matched if m not in chosen]
        for m in taken:
            chosen[m] = name
        tables[name] = tuple(taken)
        if not matched:
            hint = near_match(sel.vtype, [*user, *catalogue.distributions]) \
                if sel.vtype is not None else ""
            warnings.append(f"{source}: trucks.{name}: {sel.describe()} matches no vType of the "
                            f"scenario's SUMO files{hint}; it drives 0 vehicles")
    for vtype_id, name in chosen.items():
        spec = trucks[name]
        axles = user[vtype_id].axles
        if axles is not None and not selections[name].explicit_axles:
            spec = replace(spec, axles=axles)
        driven[vtype_id] = spec
    for vtype_id, vtype in user.items():
        if vtype_id in driven:
            heavy[vtype_id] = float(driven[vtype_id].axles)
        elif vtype.vclass in HEAVY_VCLASSES:
            heavy[vtype_id] = float(vtype.axles or HEAVY_VCLASSES[vtype.vclass])
    silent = frozenset(k for k, v in user.items() if v.vclass in SILENT_VCLASSES
                       and k not in driven)
    vclasses = {**{k: str(v.get("vClass", "passenger")) for k, v in cars.items()},
                **{k: v.vclass for k, v in user.items() if k not in driven}}
    return VehicleTypes(
        driven=driven, tables=tables, adopted=frozenset(chosen), heavy_axles=heavy,
        silent=silent, all_types=(*own, *cars, *user),
        warnings=tuple(warnings), vclasses=vclasses)
