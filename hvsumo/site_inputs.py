"""What stands between the road and the houses: a scenario's barriers, buildings and ground areas.

From the scenario's tables (``[[barriers]]``, ``[[buildings]]``, ``[[ground_areas]]``) and GIS
files (``[propagation] barriers_file``, ``buildings_file``, ``ground_areas_file``: GeoPackage,
shapefile, GeoJSON or any file geopandas reads):

* a **barrier** (a thin wall) is a plan polyline ``xy_m = [[x, y], ...]`` [m] (at least two
  points) with either ``height_m`` above the ground under it (the DEM; without one, the road
  surface at the nearest road point) or ``top_z_m``, the absolute height of its top (one value,
  or one per vertex); or, on a corridor, ``from_chainage_m``, ``to_chainage_m``, ``offset_m``
  (from the reference line, + to the left as a receiver's) and ``height_m``. In a file: lines
  (LineString, MultiLineString) with a ``height_m`` attribute;
* a **building** (a flat-roofed block) is a footprint ``footprint_m = [[x, y], ...]`` [m], a
  simple polygon (the ring closes itself: its last point joins the first), and ``height_m``
  above the ground under it. In a file: polygons (Polygon, MultiPolygon, or closed lines) with
  ``height_m``;
* a **ground area** is ``polygon_m`` with its ``ground_factor`` G in [0, 1] (0 hard, 1 porous);
  the last listed wins where areas overlap, ``[propagation] ground_factor`` elsewhere. In a file:
  polygons with ``ground_factor``.

Coordinates are the network's [m]. A file with a CRS, on a network with a projection, is
reprojected to it and shifted by the network's ``netOffset`` (network = projected + offset); a
file without a CRS, or on a network without a projection, is taken in network coordinates.

Every bad item is one line naming the file, the item and what was expected
(:class:`~hvsumo.errors.InputError`). Pure parsing: the heights above the ground are resolved by
the run (:mod:`hvsumo.run.site`), which knows the road and the DEM.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hvsumo.errors import InputError, describe, near_match
from hvsumo.toml_table import TomlTable, array_of_tables

#: The keys of a ``[[barriers]]`` table.
BARRIER_KEYS = {"name", "xy_m", "height_m", "top_z_m", "from_chainage_m", "to_chainage_m",
                "offset_m"}
#: The keys of a ``[[buildings]]`` table.
BUILDING_KEYS = {"name", "footprint_m", "height_m"}
#: The keys of a ``[[ground_areas]]`` table.
GROUND_AREA_KEYS = {"name", "polygon_m", "ground_factor"}
#: The highest barrier or building accepted above its ground [m].
MAX_HEIGHT_M = 500.0


@dataclass(frozen=True)
class BarrierSpec:
    """A thin barrier as given (module notes): *where* names it in messages (``barriers[0]``,
    or the file and its feature). Either ``xy_m`` with ``height_m`` or ``top_z_m`` (per
    vertex), or ``chainage_m`` (from, to) with ``offset_m`` and ``height_m``."""

    where: str
    name: str
    xy_m: tuple[tuple[float, float], ...] = ()
    height_m: float | None = None
    top_z_m: tuple[float, ...] | None = None
    chainage_m: tuple[float, float] | None = None
    offset_m: float | None = None


@dataclass(frozen=True)
class BuildingSpec:
    """A flat-roofed building: its footprint [m] (open ring) and height above its ground [m]."""

    where: str
    name: str
    footprint_m: tuple[tuple[float, float], ...]
    height_m: float


@dataclass(frozen=True)
class GroundAreaSpec:
    """An area of its own ground factor G [-] (its polygon [m], an open ring)."""

    where: str
    name: str
    polygon_m: tuple[tuple[float, float], ...]
    ground_factor: float


def _err(where: str, message: str, source: str) -> InputError:
    return InputError(f"{where}: {message}", source)


def _number(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
            and math.isfinite(value))


def _points(value, where: str, source: str, least: int, what: str) -> np.ndarray:
    """A list of [x, y] pairs [m] as an (n, 2) array, at least *least* points."""
    ok = isinstance(value, list) and all(
        isinstance(p, list) and len(p) == 2 and all(_number(c) for c in p) for p in value)
    if not ok or len(value) < least:
        raise _err(where, f"expected {what} of at least {least} points [[x, y], ...] [m], "
                   f"got {value!r}"[:200], source)
    return np.asarray(value, float)


def _height(value, where: str, source: str) -> float:
    if not _number(value) or not 0 < value <= MAX_HEIGHT_M:
        raise _err(where, f"expected a height in (0, {MAX_HEIGHT_M:g}] m above the ground, got "
                   f"{value!r}", source)
    return float(value)


def _ground_factor(value, where: str, source: str) -> float:
    if not _number(value) or not 0 <= value <= 1:
        raise _err(where, f"expected G in [0, 1] (0 hard, 1 porous), got {value!r}", source)
    return float(value)


def polygon_ring(xy: np.ndarray, where: str, source: str) -> tuple[tuple[float, float], ...]:
    """A footprint or area as an open ring of at least 3 points: a repeated first point is
    dropped; it must enclose an area and must not intersect itself."""
    import shapely

    if len(xy) > 1 and np.allclose(xy[0], xy[-1]):
        xy = xy[:-1]
    flat = len(xy) < 3 or np.linalg.matrix_rank(xy - xy[0]) < 2  # points on one line
    if not flat and not shapely.LinearRing(xy).is_simple:
        raise _err(where, "intersects itself; expected a simple polygon", source)
    if flat or not shapely.Polygon(xy).area > 0:
        raise _err(where, "is not closed: expected a polygon of at least 3 points that "
                   "encloses an area", source)
    return tuple(map(tuple, xy.tolist()))


def _table(value, where: str, source: str, keys: set[str]) -> dict:
    if not isinstance(value, dict):
        raise _err(where, "expected a table", source)
    return TomlTable(value, where, source, keys).data  # (its unknown keys named)


def _name(t: dict, where: str, default: str, source: str) -> str:
    name = t.get("name", default)
    if not isinstance(name, str) or not name:
        raise _err(f"{where}.name", f"expected a non-empty string, got {name!r}", source)
    return name


def barriers_from_tables(tables, source: str) -> tuple[BarrierSpec, ...]:
    """The ``[[barriers]]`` tables (module notes)."""
    out = []
    for i, value in enumerate(array_of_tables(tables, "barriers", source)):
        where = f"barriers[{i}]"
        t = _table(value, where, source, BARRIER_KEYS)
        name = _name(t, where, f"barrier_{i + 1}", source)
        corridor = {"from_chainage_m", "to_chainage_m", "offset_m"} & set(t)
        if corridor and "xy_m" in t:
            raise _err(where, "expected either xy_m or from_chainage_m, to_chainage_m and "
                       "offset_m, not both", source)
        if corridor:
            for key in ("from_chainage_m", "to_chainage_m", "offset_m", "height_m"):
                if key not in t:
                    raise _err(f"{where}.{key}", "missing; a barrier along the corridor needs "
                               "from_chainage_m, to_chainage_m, offset_m and height_m", source)
                if not _number(t[key]):
                    raise _err(f"{where}.{key}", f"expected a number, got {t[key]!r}", source)
            if "top_z_m" in t:
                raise _err(f"{where}.top_z_m", "a barrier along the corridor takes height_m",
                           source)
            a, b = float(t["from_chainage_m"]), float(t["to_chainage_m"])
            if not 0 <= a < b:
                raise _err(f"{where}.to_chainage_m", f"expected 0 ≤ from_chainage_m < "
                           f"to_chainage_m, got {a:g} and {b:g}", source)
            if t["offset_m"] == 0:
                raise _err(f"{where}.offset_m", "expected an offset from the reference line "
                           "(not 0: a wall on the road)", source)
            out.append(BarrierSpec(where, name, height_m=_height(t["height_m"],
                                                                 f"{where}.height_m", source),
                                   chainage_m=(a, b), offset_m=float(t["offset_m"])))
            continue
        if "xy_m" not in t:
            raise _err(f"{where}.xy_m", "missing; expected the barrier's plan polyline "
                       "[[x, y], ...] (or from_chainage_m, to_chainage_m, offset_m)", source)
        xy = _points(t["xy_m"], f"{where}.xy_m", source, 2, "a polyline")
        if ("height_m" in t) == ("top_z_m" in t):
            raise _err(where, "expected one of height_m (above the ground) or top_z_m (the "
                       "top's height, one value or one per point)", source)
        height = top = None
        if "height_m" in t:
            height = _height(t["height_m"], f"{where}.height_m", source)
        else:
            z = t["top_z_m"]
            values = z if isinstance(z, list) else [z]
            if not all(_number(v) for v in values) or len(values) not in (1, len(xy)):
                raise _err(f"{where}.top_z_m", f"expected one height [m] or one per point "
                           f"({len(xy)}), got {z!r}", source)
            top = tuple(float(v) for v in np.broadcast_to(values, len(xy)))
        out.append(BarrierSpec(where, name, tuple(map(tuple, xy.tolist())), height, top))
    return tuple(out)


def _polygon_tables(tables, kind: str, keys: set, polygon: str, value: str, what: str,
                    read_value, make, source: str) -> tuple:
    """The ``[[<kind>]]`` tables of polygons with one value each: ``make(where, name, ring,
    read_value(...))`` per table, its *polygon* key a closed ring of ≥ 3 points (*what* names
    it in errors), its *value* key required."""
    out = []
    for i, item in enumerate(array_of_tables(tables, kind, source)):
        where = f"{kind}[{i}]"
        t = _table(item, where, source, keys)
        for key in (polygon, value):
            if key not in t:
                raise _err(f"{where}.{key}", f"missing; {what} needs {polygon} and {value}",
                           source)
        ring = polygon_ring(_points(t[polygon], f"{where}.{polygon}", source, 3,
                                    f"a {polygon.removesuffix('_m')}"), f"{where}.{polygon}",
                            source)
        out.append(make(where, _name(t, where, f"{kind.removesuffix('s')}_{i + 1}", source),
                        ring, read_value(t[value], f"{where}.{value}", source)))
    return tuple(out)


def buildings_from_tables(tables, source: str) -> tuple[BuildingSpec, ...]:
    """The ``[[buildings]]`` tables (module notes)."""
    return _polygon_tables(tables, "buildings", BUILDING_KEYS, "footprint_m", "height_m",
                           "a building", _height, BuildingSpec, source)


def ground_areas_from_tables(tables, source: str) -> tuple[GroundAreaSpec, ...]:
    """The ``[[ground_areas]]`` tables (module notes)."""
    return _polygon_tables(tables, "ground_areas", GROUND_AREA_KEYS, "polygon_m",
                           "ground_factor", "a ground area", _ground_factor, GroundAreaSpec,
                           source)


# --- GIS files ----------------------------------------------------------------------------------

#: What each file holds: its geometries and the attribute it needs.
_FILE_KINDS = {"barriers": ("lines", "height_m"), "buildings": ("polygons", "height_m"),
               "ground_areas": ("polygons", "ground_factor")}


def _read_frame(path: Path, kind: str, crs: str | None, offset: tuple[float, float]):
    """The file as a GeoDataFrame in network coordinates (module notes), its attribute
    checked."""
    import geopandas as gpd

    try:
        frame = gpd.read_file(path, engine="pyogrio")
    except Exception as err:  # pyogrio's and GDAL's errors have no common base
        raise InputError(f"not a GIS file geopandas can read ({describe(err)})",
                         str(path)) from None
    attribute = _FILE_KINDS[kind][1]
    if attribute not in frame.columns:
        columns = [str(c) for c in frame.columns if c != "geometry"]
        raise InputError(f"expected a '{attribute}' attribute on every "
                         f"{kind[:-1].replace('_', ' ')}{near_match(attribute, columns)}; it has "
                         f"{', '.join(columns) or 'none'}", str(path))
    if crs is not None and frame.crs is not None:
        from hvsumo.proj_data import own_proj_data

        with own_proj_data():
            frame = frame.to_crs(crs)
        frame = frame.set_geometry(frame.geometry.translate(*offset))
    return frame


def _parts(geometry, want: str):
    """The lines or polygons (their exterior rings) of a geometry, as coordinate arrays; None for
    a geometry of the wrong kind. A closed line counts as a polygon."""
    kind = geometry.geom_type
    if kind.startswith("Multi") or kind == "GeometryCollection":
        parts = [_parts(g, want) for g in geometry.geoms]
        return None if any(p is None for p in parts) else [a for p in parts for a in p]
    if want == "lines" and kind == "LineString":
        return [np.asarray(geometry.coords)[:, :2]]
    if want == "polygons" and kind == "Polygon":
        return [np.asarray(geometry.exterior.coords)[:, :2]]
    if want == "polygons" and kind in ("LineString", "LinearRing"):
        xy = np.asarray(geometry.coords)[:, :2]
        return [xy] if len(xy) > 2 and np.allclose(xy[0], xy[-1]) else "open"
    return None


def read_site_file(path: str | Path, kind: str, crs: str | None = None,
                   offset: tuple[float, float] = (0.0, 0.0)) -> tuple:
    """The barriers, buildings or ground areas of a GIS file (module notes).

    Parameters
    ----------
    path : str or pathlib.Path
    kind : {"barriers", "buildings", "ground_areas"}
    crs : str, optional
        The network's projection (a PROJ string or anything pyproj reads); None: the network
        has none.
    offset : (float, float)
        The network's netOffset [m].

    Returns
    -------
    tuple of BarrierSpec, BuildingSpec or GroundAreaSpec
        One per line or polygon (a multi-part feature gives one per part), named after a
        ``name`` attribute where there is one, else ``<file stem>_<feature>``.
    """
    path = Path(path)
    source = str(path)
    want, attribute = _FILE_KINDS[kind]
    frame = _read_frame(path, kind, crs, offset)
    names = frame["name"].astype(str).tolist() if "name" in frame.columns else None
    out = []
    for k, (geometry, value) in enumerate(zip(frame.geometry, frame[attribute], strict=True)):
        where = f"feature {k}"
        if geometry is None or geometry.is_empty:
            raise _err(where, f"has no geometry; expected {want}", source)
        parts = _parts(geometry, want)
        if parts == "open":
            raise _err(where, "is not closed: expected a polygon (a closed ring)", source)
        if parts is None:
            raise _err(where, f"is a {geometry.geom_type}; expected {want}", source)
        for p, xy in enumerate(parts):
            at = where if len(parts) == 1 else f"{where} part {p}"
            name = (names[k] if names else f"{path.stem}_{k}") + ("" if len(parts) == 1
                                                                   else f"_{p}")
            if kind == "barriers":
                if len(xy) < 2:
                    raise _err(at, "expected a line of at least 2 points", source)
                out.append(BarrierSpec(f"{path.name} {at}", name, tuple(map(tuple, xy.tolist())),
                                       _height(value, f"{at} height_m", source)))
            elif kind == "buildings":
                out.append(BuildingSpec(f"{path.name} {at}", name, polygon_ring(xy, at, source),
                                        _height(value, f"{at} height_m", source)))
            else:
                out.append(GroundAreaSpec(f"{path.name} {at}", name, polygon_ring(xy, at, source),
                                          _ground_factor(value, f"{at} ground_factor", source)))
    return tuple(out)
