"""The site of a run's receivers: terrain, barriers, buildings and ground areas in network
coordinates, resolved against the road and the DEM before SUMO starts.

:func:`build_site` reads what the scenario's ``[propagation]``, ``[[barriers]]``,
``[[buildings]]`` and ``[[ground_areas]]`` give (:mod:`hvsumo.site_inputs`) into a :class:`Site`:

* the DEM (``[propagation] terrain``) as a :class:`~hvsumo.terrain.Terrain` in network
  coordinates, its profiles sampled at the grid spacing (:data:`PROFILE_STEP_GRIDS`): on a
  network without a projection (or a DEM without a CRS) the raster's coordinates are the
  network's; on a network with one, a DEM in the same CRS is shifted by the netOffset
  (network = projected + offset), a DEM in another CRS is resampled bilinearly
  (:class:`hvsumo.sumo.dem.Dem`) onto a grid of its own pixel size (in metres where the
  receivers are) in network coordinates over the receivers and the road they hear;
* each barrier's top edge (x, y, z_top): ``height_m`` above the DEM under each vertex, without
  a DEM above the road surface at the nearest road point (the carriageways' centre lines, or
  any lane's); ``top_z_m`` as given; a barrier along the corridor follows the reference line at
  its offset, a vertex every :data:`CORRIDOR_VERTEX_STEP_M` of chainage;
* buildings and ground areas as given.

The propagation then takes the path frames of :func:`hvsumo.road_attenuation.road_attenuation`:
with a DEM absolute heights over the terrain; without one, flat ground at z = 0 under every
path, so each screen's top is its height above its own ground (:meth:`Site.barrier_tops`).

Bad input (one line naming the file and the item): a DEM that does not cover a receiver or the
road near it (within ``cutoff_m``), a barrier's top below its ground, the GIS files' own errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hvsumo.errors import InputError
from hvsumo.scenario import PropagationSpec
from hvsumo.site_inputs import BarrierSpec, read_site_file
from hvsumo.sumo.layout import NetworkLayout
from hvsumo.sumo.net_file import network_crs
from hvsumo.terrain import Terrain

#: Spacing of the vertices of a barrier given along the corridor [m of chainage].
CORRIDOR_VERTEX_STEP_M = 10.0
#: Spacing of the road points the ground under a barrier is looked up at [m].
ROAD_STEP_M = 1.0
#: A run's terrain profiles: samples at every grid-line crossing (the bilinear surface's kinks)
#: and between them at most this many grid spacings apart (path_attenuation's own default is a
#: quarter): on the bundled walls scenario's receivers the pass-by energy of every receiver and
#: source height moves by at most 0.0075 dB, the tables are built 2.7 times faster.
PROFILE_STEP_GRIDS = 1.0


@dataclass(frozen=True)
class Site:
    """What stands between road and receivers, in network coordinates [m].

    Attributes
    ----------
    terrain : Terrain or None
        The DEM placed in network coordinates.
    terrain_file : pathlib.Path or None
    barriers : tuple of numpy.ndarray
        Each barrier's top edge (k, 3): x, y and the absolute z of its top [m].
    barrier_ground : tuple of numpy.ndarray
        The ground under each barrier's vertices (k,) [m] (the DEM, else the road surface).
    barrier_names : tuple of str
    buildings : tuple of (numpy.ndarray, float)
        Footprint (k, 2) and height above its ground [m].
    building_names : tuple of str
    ground_areas : tuple of (numpy.ndarray, float)
        Polygon (k, 2) and G.
    ground_method : str
    """

    terrain: Terrain | None = None
    terrain_file: Path | None = None
    barriers: tuple[np.ndarray, ...] = ()
    barrier_ground: tuple[np.ndarray, ...] = ()
    barrier_names: tuple[str, ...] = ()
    buildings: tuple[tuple[np.ndarray, float], ...] = ()
    building_names: tuple[str, ...] = ()
    ground_areas: tuple[tuple[np.ndarray, float], ...] = ()
    ground_method: str = "general"

    @property
    def screens(self) -> bool:
        """Whether barriers or buildings stand on the site."""
        return bool(self.barriers or self.buildings)

    def barrier_tops(self) -> list[np.ndarray]:
        """The barriers' tops in the frame of the propagation: absolute over a DEM, else above
        the ground under each vertex (flat ground at z = 0)."""
        if self.terrain is not None:
            return list(self.barriers)
        return [np.column_stack([b[:, :2], b[:, 2] - g])
                for b, g in zip(self.barriers, self.barrier_ground, strict=True)]

    def describe(self) -> str:
        """What the propagation models, for the figures' footnotes: e.g. "ISO 9613-2, terrain
        from dem.tif, 2 barriers"."""
        parts = ["ISO 9613-2"]
        parts.append(f"terrain from {self.terrain_file.name}" if self.terrain_file is not None
                     else "flat ground")
        if self.ground_method == "alternative":
            parts.append("alternative ground method")
        if self.ground_areas:
            parts.append(_count(len(self.ground_areas), "ground area"))
        if self.barriers or not self.buildings:
            parts.append(_count(len(self.barriers), "barrier") if self.barriers
                         else "no barriers")
        if self.buildings:
            parts.append(_count(len(self.buildings), "building"))
        return ", ".join(parts)


def barriers_on_lines(site: Site, layout: NetworkLayout, sites) -> list[tuple]:
    """Where each barrier crosses each receiver line (a corridor's lines, across the road at
    their chainage): (line, offset_m, name, height_m) per crossing, the signed offset from the
    reference line as the receivers' [m] and the barrier's height above its ground there [m]."""
    import shapely

    out = []
    if layout.network is not None or not site.barriers:
        return out
    on_line = sites[sites.line.astype(str) != ""]
    for line, group in on_line.groupby("line", sort=False):
        chainage = float(group.chainage_m.iloc[0])
        lo, hi = float(group.offset_m.min()) - 10.0, float(group.offset_m.max()) + 10.0
        centre = layout.centre_at(layout.roads[0], chainage)[:2]
        normal = layout.left_normals(chainage)
        cut = shapely.LineString([centre + lo * normal, centre + hi * normal])
        for name, top, ground in zip(site.barrier_names, site.barriers, site.barrier_ground,
                                     strict=True):
            crossing = cut.intersection(shapely.LineString(top[:, :2]))
            for point in getattr(crossing, "geoms", [crossing]):
                if point.is_empty or point.geom_type != "Point":
                    continue
                xy = np.array(point.coords[0][:2])
                along = np.hypot(*np.diff(top[:, :2], axis=0).T)
                s = shapely.LineString(top[:, :2]).project(shapely.Point(xy))
                at = np.r_[0.0, np.cumsum(along)]
                height = float(np.interp(s, at, top[:, 2]) - np.interp(s, at, ground))
                out.append((str(line), float(np.dot(xy - centre, normal)), name, height))
    return out


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'s' if n != 1 else ''}"


def road_points(layout: NetworkLayout) -> np.ndarray:
    """Points (x, y, z) [m] every :data:`ROAD_STEP_M` along every carriageway's centre line (a
    corridor) or every lane (any other network)."""
    if layout.network is not None:
        lanes = layout.network
        return np.concatenate([lanes.points_at(k, np.arange(0.0, plan + ROAD_STEP_M / 2,
                                                            ROAD_STEP_M).clip(max=plan))
                               for k, plan in enumerate(lanes.plan_m)])
    chainage = np.arange(0.0, layout.length_m + ROAD_STEP_M / 2, ROAD_STEP_M)
    return np.concatenate([layout.centre_at(name, chainage) for name in layout.roads])


def _nearest_road_z(xy: np.ndarray, road: np.ndarray) -> np.ndarray:
    """The road surface's z at the road point nearest (in plan) each of *xy* (n, 2)."""
    out = np.empty(len(xy))
    size = max(1, 2_000_000 // max(len(road), 1))  # bounds the (block × road) distances
    for k in range(0, len(xy), size):
        block = xy[k:k + size]
        d = np.hypot(road[None, :, 0] - block[:, None, 0], road[None, :, 1] - block[:, None, 1])
        out[k:k + size] = road[np.argmin(d, axis=1), 2]
    return out


def _barrier(spec: BarrierSpec, layout: NetworkLayout, terrain: Terrain | None,
             road: np.ndarray, source: str) -> tuple[np.ndarray, np.ndarray]:
    """(top edge (k, 3), ground under it (k,)) of one barrier."""
    if spec.chainage_m is not None:
        if layout.network is not None:
            raise InputError(f"{spec.where}: a barrier by chainage needs a network that is one "
                             "road; expected xy_m", source)
        a, b = spec.chainage_m
        if b > layout.length_m:
            raise InputError(f"{spec.where}.to_chainage_m: {b:g} m is beyond the road; "
                             f"expected at most {layout.length_m:g} m", source)
        c = np.unique(np.r_[np.arange(a, b, CORRIDOR_VERTEX_STEP_M), b])
        line = layout.centre_at(layout.roads[0], c)
        xy = line[:, :2] + spec.offset_m * layout.left_normals(c)
        ground = terrain.height(xy[:, 0], xy[:, 1]) if terrain is not None else line[:, 2]
        return np.column_stack([xy, ground + spec.height_m]), ground
    xy = np.asarray(spec.xy_m, float)
    ground = terrain.height(xy[:, 0], xy[:, 1]) if terrain is not None else \
        _nearest_road_z(xy, road)
    if spec.height_m is not None:
        return np.column_stack([xy, ground + spec.height_m]), ground
    top = np.asarray(spec.top_z_m, float)
    low = np.flatnonzero(top <= ground)
    if len(low):
        k = int(low[0])
        raise InputError(f"{spec.where}.top_z_m: {top[k]:g} m at point {k} is not above the "
                         f"ground under it ({ground[k]:.2f} m, "
                         f"{'the DEM' if terrain is not None else 'the nearest road surface'});"
                         " expected a top above the ground", source)
    return np.column_stack([xy, top]), ground


def place_terrain(path: Path, net: Path, where: tuple[np.ndarray, np.ndarray],
                  source: str) -> Terrain:
    """The DEM *path* as a Terrain in the coordinates of the network *net* (module notes);
    *where*: the receivers' and the heard road's plan points (the area a resampled DEM covers).
    """
    from hvsumo.terrain_file import terrain_from_geotiff

    proj, offset = network_crs(net)
    read = terrain_from_geotiff(path)
    terrain = _coarse(read.x, read.y, read.z)
    if proj is None:
        return terrain
    from hvsumo.sumo.dem import Dem, net_to_dem

    dem = Dem(path)
    if dem.crs is None:
        return terrain
    transform = net_to_dem(proj, dem, str(net))
    if transform is None:
        return _coarse(terrain.x + offset[0], terrain.y + offset[1], terrain.z)
    pts = np.concatenate(where)
    middle = pts.mean(axis=0) - np.asarray(offset)
    at = np.asarray(transform(middle[0] + np.array([0.0, 1.0]), middle[1] + np.zeros(2)))
    step = abs(float(dem.transform.a)) / float(np.hypot(*(at[:, 1] - at[:, 0])))  # [m]
    lo, hi = pts.min(axis=0) - 2 * step, pts.max(axis=0) + 2 * step
    x = np.arange(lo[0], hi[0] + step, step)
    y = np.arange(lo[1], hi[1] + step, step)
    gx, gy = np.meshgrid(x, y)
    dx, dy = transform(gx - offset[0], gy - offset[1])
    z = dem.heights(np.asarray(dx), np.asarray(dy))
    if np.isnan(z).any():
        raise InputError("the DEM does not cover the receivers and the road they hear (in the "
                         "network's CRS); expected a DEM over them", str(path))
    return _coarse(x, y, z)


def _coarse(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Terrain:
    """The run's Terrain: its profiles sampled at the grid-line crossings and at most one grid
    spacing apart between them (:data:`PROFILE_STEP_GRIDS`)."""
    finest = float(min(np.diff(x).min(), np.diff(y).min()))
    return Terrain(x, y, z, step_m=PROFILE_STEP_GRIDS * finest)


def _check_cover(terrain: Terrain, points: np.ndarray, what: str, path: Path) -> None:
    """A DEM must cover *points* (n, 2): one line naming the first that it does not."""
    out = ((points[:, 0] < terrain.x[0]) | (points[:, 0] > terrain.x[-1])
           | (points[:, 1] < terrain.y[0]) | (points[:, 1] > terrain.y[-1]))
    if out.any():
        x, y = points[np.argmax(out)]
        raise InputError(f"the DEM does not cover {what} at ({x:.1f}, {y:.1f}) (network "
                         f"coordinates; the DEM spans x {terrain.x[0]:.1f}…{terrain.x[-1]:.1f}, "
                         f"y {terrain.y[0]:.1f}…{terrain.y[-1]:.1f}); expected a DEM over the "
                         "receivers and the road near them", str(path))


def build_site(propagation: PropagationSpec, layout: NetworkLayout, net: Path,
               receivers_xy: np.ndarray, receiver_names, source: str) -> Site:
    """The :class:`Site` of a run (module notes).

    Parameters
    ----------
    propagation : PropagationSpec
    layout : NetworkLayout
    net : pathlib.Path
        The run's network (its projection and offset place the DEM and the GIS files).
    receivers_xy : numpy.ndarray
        The receivers' plan positions (n, 2) [m], network coordinates.
    receiver_names : sequence of str
    source : str
        The scenario file (for the errors).
    """
    road = road_points(layout)
    heard = np.zeros(len(road), bool)
    for k in range(len(receivers_xy)):
        heard |= np.hypot(road[:, 0] - receivers_xy[k, 0],
                          road[:, 1] - receivers_xy[k, 1]) <= propagation.cutoff_m
    terrain = None
    if propagation.terrain is not None:
        terrain = place_terrain(propagation.terrain, net, (receivers_xy, road[heard, :2]),
                                source)
        for name, xy in zip(receiver_names, receivers_xy, strict=True):
            _check_cover(terrain, xy[None], f"receiver '{name}'", propagation.terrain)
        _check_cover(terrain, road[heard, :2], "the road", propagation.terrain)
    proj, offset = network_crs(net)
    files = {kind: read_site_file(path, kind, proj, offset) for kind, path in (
        ("barriers", propagation.barriers_file), ("buildings", propagation.buildings_file),
        ("ground_areas", propagation.ground_areas_file)) if path is not None}
    barriers = (*propagation.barriers, *files.get("barriers", ()))
    tops = [_barrier(b, layout, terrain, road, source) for b in barriers]
    buildings = (*propagation.buildings, *files.get("buildings", ()))
    areas = (*propagation.ground_areas, *files.get("ground_areas", ()))
    return Site(
        terrain=terrain, terrain_file=propagation.terrain,
        barriers=tuple(t for t, _ in tops), barrier_ground=tuple(g for _, g in tops),
        barrier_names=tuple(b.name for b in barriers),
        buildings=tuple((np.asarray(b.footprint_m, float), b.height_m) for b in buildings),
        building_names=tuple(b.name for b in buildings),
        ground_areas=tuple((np.asarray(a.polygon_m, float), a.ground_factor) for a in areas),
        ground_method=propagation.ground_method)
