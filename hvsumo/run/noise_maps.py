"""A run's noise maps: the receiver grids and façade receivers placed before SUMO starts, their
levels by the energy path after the passes (:mod:`hvsumo.noise_map`), and what a GIS user opens.

Placement (:func:`place_grids`): a grid's points are every ``spacing_m`` in x and y of network
coordinates over its ``bbox_m`` (from xmin, ymin), or over the bounding box of the roads (of its
``edges``) grown by ``buffer_m`` and snapped to multiples of ``spacing_m``, keeping the points
within ``buffer_m`` (plan distance) of a road's centre line. A point on a carriageway is
dropped: within the half width of a corridor's carriageway of its centre line, or on any other
network within :data:`LANE_HALF_WIDTH_M` of a lane's centre line; so is a point inside a
building of the run's site or on its walls. Each point is ``height_m`` above the DEM where the
site has one, else above the road surface where a receiver there would be
(:func:`road_surface`: flat ground at that height, as for the receivers). A grid of more than
:data:`MAX_GRID_POINTS` points needs ``allow_large = true``. Façade receivers
(:func:`place_facades`): a point every ``spacing_m`` along every wall of the site's buildings,
``offset_m`` out from it (:func:`facade_points`).

Levels (:func:`point_levels`): per chunk of points (so that at most
:data:`TABLE_CHUNK_VALUES` attenuation values are held: never points × elements × sources ×
bands at once), the attenuation from every element that received energy to each point at each
source height (:func:`hvsumo.road_attenuation.road_attenuation` over the run's site, as the
receivers' tables: ISO 9613-2 over flat ground at local heights, corrected for terrain,
barriers, buildings and ground areas; on a network that is not one road only elements within
``[propagation] cutoff_m``), A-weighted, times the elements' energy per slice
(:func:`hvsumo.noise_map.slice_energy_at`), then cut into the map's periods
(:func:`hvsumo.noise_map.period_levels`).

Outputs: ``grid_levels.parquet`` (:func:`level_table`: one row per point, ``grid``, ``x_m``,
``y_m``, ``z_m`` and the period levels ``LAeq_dBA``, ``LAeq_15h_day_dBA``,
``LAeq_9h_night_dBA``, ``Lden_dB``, ``Lnight_dB``, NaN where the run does not cover the
period); ``facade_levels.parquet`` (:func:`facade_table`, with the façade term);
``noise_maps/<grid>_<metric>.tif`` per metric and clock hour (:func:`write_noise_maps`;
``LAeq_1h_<hh>``, hours from midnight of the first day), float32 GeoTIFFs with NaN off the
grid's points, in the network's CRS where it has a projection (projected = network −
netOffset), else in network coordinates without CRS (the tag ``coordinates`` says which); and
the contour polygons of the 5 dB classes of :data:`hvsumo.noise_map.CONTOUR_EDGES_DB`
(:func:`contours`), the ``noise_contours`` layer of ``run.gpkg``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo.cortn import FACADE_CORRECTION_DB
from hvsumo.decibel import to_energy
from hvsumo.errors import InputError
from hvsumo.files import atomic_path
from hvsumo.noise_map import (
    CONTOUR_EDGES_DB,
    class_labels,
    level_class,
    map_periods,
    period_levels,
    slice_energy_at,
)
from hvsumo.octaves import octave_a_weighting
from hvsumo.road_attenuation import road_attenuation
from hvsumo.run.receiver_placement import TABLE_STEP_M, LaneBins
from hvsumo.run.site import Site
from hvsumo.scenario import FacadeReceivers, PropagationSpec, ReceiverGrid
from hvsumo.sumo.layout import NetworkLayout

#: Points of a grid without ``allow_large = true`` [-].
MAX_GRID_POINTS = 100_000
#: (Point, road element) pairs the grids' attenuation computes per second [1/s], for the
#: estimate of a large grid's time: over flat open ground, and over terrain or past screens
#: (``benchmarks/noise_map_cost.py`` on the 2-core machine of README, Performance: 1.0 ms and
#: 55.5 ms a point of the bundled grid from 500 elements at 3 source heights).
PATHS_PER_S = 5.0e5
SCREENED_PATHS_PER_S = 9.0e3
#: Attenuation values held at once (points × elements × bands per chunk of points) [-].
TABLE_CHUNK_VALUES = 2_000_000
#: Half width of a lane on a network that is not one road [m] (SUMO's default lane width
#: 3.2 m), the carriageway a grid point is dropped from.
LANE_HALF_WIDTH_M = 1.6
#: The metrics of grid_levels.parquet: the map's name → the column.
LEVEL_COLUMNS = {"LAeq": "LAeq_dBA", "LAeq_15h_day": "LAeq_15h_day_dBA",
                 "LAeq_9h_night": "LAeq_9h_night_dBA", "Lden": "Lden_dB", "Lnight": "Lnight_dB"}
#: The folder of the GeoTIFFs in the run's output folder.
RASTER_DIR = "noise_maps"




@dataclass(frozen=True)
class PlacedGrid:
    """A receiver grid placed on the network: its points every ``spacing_m`` at x = xs[j],
    y = ys[i] (both increasing), ``keep`` (ny, nx) the points kept, ``xyz`` (m, 3) those points
    (x, y, z) [m], row by row (y then x)."""

    spec: ReceiverGrid
    xs: np.ndarray
    ys: np.ndarray
    keep: np.ndarray
    xyz: np.ndarray

    @property
    def name(self) -> str:
        return self.spec.name


def _road_lines(layout: NetworkLayout, grid: ReceiverGrid, where: str, source: str):
    """(centre lines as (n, 2) plan arrays, each one's half width [m]) of the roads a grid is
    around, and of every road (the carriageways)."""
    if layout.network is None:
        if grid.edges:
            raise InputError(f"{where}.edges: needs a network that is not one road; expected "
                             "buffer_m around the corridor's roads", source)
        lines = [layout.centre_lines[d][:, 1:3] for d in layout.roads]
        widths = [layout.half_widths_m.get(d, LANE_HALF_WIDTH_M) for d in layout.roads]
        return lines, widths, lines, widths
    lanes = layout.network
    every = [s[:, :2] for s in lanes.shapes]
    widths = [LANE_HALF_WIDTH_M] * len(every)
    if not grid.edges:
        return every, widths, every, widths
    unknown = sorted(set(grid.edges) - set(lanes.edge_ids))
    if unknown:
        raise InputError(f"{where}.edges: '{unknown[0]}' is not an edge of the network",
                         source)
    chosen = [every[k] for k, e in enumerate(lanes.edge_ids) if e in set(grid.edges)]
    return chosen, [LANE_HALF_WIDTH_M] * len(chosen), every, widths


def road_surface(layout: NetworkLayout) -> np.ndarray:
    """(n, 3) points on the road surface every
    :data:`~hvsumo.run.receiver_placement.TABLE_STEP_M` [m], where a point's height is taken
    from as a receiver's: a corridor's reference line (the northbound centre line), or every
    lane of any other network."""
    if layout.network is not None:
        return LaneBins(layout).points
    return layout.centre_at(layout.roads[0], np.arange(0.0, layout.length_m + TABLE_STEP_M / 2,
                                                       TABLE_STEP_M))


def place_grids(grids: tuple[ReceiverGrid, ...], layout: NetworkLayout,
                n_elements: int, source: str | None = None, site_of=None,
                screened: bool = False) -> tuple[list[PlacedGrid], Site]:
    """The points of each grid (module notes), on the run's site.

    Parameters
    ----------
    grids : tuple of ReceiverGrid
    layout : NetworkLayout
    n_elements : int
        The road elements, for the time estimate of a large grid.
    source : str, optional
        The scenario file, for the errors.
    site_of : callable, optional
        ``site_of(xy, names)``: the run's :class:`~hvsumo.run.site.Site` for points that
        outline every grid (:func:`hvsumo.run.site.build_site`, which checks that a DEM
        covers them); None: open flat ground.
    screened : bool
        The site has terrain, screens or ground areas (the time estimate of a large grid).

    Returns
    -------
    list of PlacedGrid, Site
        The grids, their points ``height_m`` above the DEM where the site has one (else above
        the road surface, :func:`road_surface`), none inside a building; and the site.

    Raises
    ------
    InputError
        A grid of more than :data:`MAX_GRID_POINTS` points without ``allow_large``, ``edges``
        on a corridor or not on the network, or a grid that keeps no point.
    """
    import shapely

    rate = PATHS_PER_S if site_of is None or not screened else SCREENED_PATHS_PER_S
    axes = [_grid_axes(grid, i, layout, n_elements, rate, source)
            for i, grid in enumerate(grids)]
    surface = road_surface(layout)
    # without grids (façade receivers only): points along the road, every 50 m
    outline = np.concatenate([np.concatenate([
        np.column_stack([xs, np.full(len(xs), ys[0])]),
        np.column_stack([xs, np.full(len(xs), ys[-1])]),
        np.column_stack([np.full(len(ys), xs[0]), ys]),
        np.column_stack([np.full(len(ys), xs[-1]), ys])]) for xs, ys, _ in axes]) \
        if axes else surface[::50, :2]
    names = [f"receiver_grids point ({x:.0f}, {y:.0f})" for x, y in outline]
    site = Site() if site_of is None else site_of(outline, names)
    tree = shapely.STRtree(shapely.points(surface[:, :2]))
    placed = []
    for i, (grid, (xs, ys, keep)) in enumerate(zip(grids, axes, strict=True)):
        x, y = np.meshgrid(xs, ys)
        for footprint, _ in site.buildings:  # no point inside a building, or on its walls
            polygon = shapely.Polygon(footprint)
            shapely.prepare(polygon)
            keep &= ~shapely.intersects_xy(polygon, x, y)
        if not keep.any():
            raise InputError(f"receiver_grids[{i}]: no point left off the carriageways and "
                             "buildings; expected a grid around the roads", source)
        kept = np.column_stack([x[keep], y[keep]])
        if site.terrain is not None:
            ground = site.terrain.height(kept[:, 0], kept[:, 1])
        else:
            ground = surface[tree.query_nearest(shapely.points(kept), return_distance=False,
                                                all_matches=False)[1], 2]
        placed.append(PlacedGrid(grid, xs, ys, keep,
                                 np.column_stack([kept, ground + grid.height_m])))
    return placed, site


@dataclass(frozen=True)
class PlacedFacades:
    """The façade points of a ``[[facade_receivers]]`` table: per point its ``building`` (name)
    and ``xyz`` (m, 3) [m]."""

    spec: FacadeReceivers
    building: np.ndarray
    xyz: np.ndarray

    @property
    def name(self) -> str:
        return self.spec.name


def facade_points(footprint: np.ndarray, spacing_m: float, offset_m: float) -> np.ndarray:
    """Points (x, y) [m] in front of every façade of a footprint: each edge of length L cut
    into n = max(1, round(L / spacing_m)) equal parts, a point at the middle of each,
    *offset_m* out from the edge (the outward normal of the footprint's ring)."""
    import shapely
    from shapely.geometry.polygon import orient

    ring = np.asarray(orient(shapely.Polygon(footprint), sign=1.0).exterior.coords)  # CCW
    out = []
    for a, b in zip(ring[:-1], ring[1:], strict=True):
        edge = b - a
        length = float(np.hypot(*edge))
        if length == 0:
            continue
        n = max(1, int(round(length / spacing_m)))
        t = (np.arange(n) + 0.5) / n
        outward = np.array([edge[1], -edge[0]]) / length  # right of a CCW ring's edge
        out.append(a + t[:, None] * edge + offset_m * outward)
    return np.concatenate(out)


def place_facades(specs: tuple[FacadeReceivers, ...], site: Site, layout: NetworkLayout,
                  source: str | None = None) -> list[PlacedFacades]:
    """The points of each ``[[facade_receivers]]`` table on the site's buildings
    (:func:`facade_points`), none inside a building, ``height_m`` above the DEM where the site
    has one, else above the road surface (:func:`road_surface`).

    Raises
    ------
    InputError
        Façade receivers on a site without buildings, or a DEM that does not cover them.
    """
    import shapely

    from hvsumo.run.site import _check_cover

    if specs and not site.buildings:
        raise InputError("facade_receivers[0]: the run has no buildings ([[buildings]] or "
                         "[propagation] buildings_file); expected buildings whose façades "
                         "they line", source)
    union = shapely.union_all([shapely.Polygon(f) for f, _ in site.buildings])
    shapely.prepare(union)
    surface = road_surface(layout)
    tree = shapely.STRtree(shapely.points(surface[:, :2]))
    placed = []
    for spec in specs:
        points, names = [], []
        for (footprint, _), name in zip(site.buildings, site.building_names, strict=True):
            xy = facade_points(footprint, spec.spacing_m, spec.offset_m)
            xy = xy[~shapely.contains_xy(union, xy[:, 0], xy[:, 1])]
            points.append(xy)
            names.extend([name] * len(xy))
        xy = np.concatenate(points)
        if site.terrain is not None:
            _check_cover(site.terrain, xy, f"facade_receivers '{spec.name}'",
                         site.terrain_file)
            ground = site.terrain.height(xy[:, 0], xy[:, 1])
        else:
            ground = surface[tree.query_nearest(shapely.points(xy), return_distance=False,
                                                all_matches=False)[1], 2]
        placed.append(PlacedFacades(spec, np.array(names, dtype=object),
                                    np.column_stack([xy, ground + spec.height_m])))
    return placed


def facade_table(facades: list[PlacedFacades], levels: list[dict[str, np.ndarray]]
                 ) -> pd.DataFrame:
    """``facade_levels.parquet``: one row per façade point, ``facade`` (its table's name),
    ``building``, ``x_m``, ``y_m``, ``z_m`` and the levels of :data:`LEVEL_COLUMNS` with the
    façade term (+ :data:`~hvsumo.cortn.FACADE_CORRECTION_DB`, as a receiver with
    ``facade = true``)."""
    frames = []
    for placed, got in zip(facades, levels, strict=True):
        n = len(placed.xyz)
        frame = {"facade": np.full(n, placed.name, dtype=object), "building": placed.building,
                 "x_m": placed.xyz[:, 0], "y_m": placed.xyz[:, 1], "z_m": placed.xyz[:, 2]}
        frame.update({column: got[metric] + FACADE_CORRECTION_DB if metric in got
                      else np.full(n, np.nan) for metric, column in LEVEL_COLUMNS.items()})
        frames.append(pd.DataFrame(frame))
    return pd.concat(frames, ignore_index=True)


def _grid_axes(grid: ReceiverGrid, i: int, layout: NetworkLayout, n_elements: int,
               paths_per_s: float, source: str | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(xs, ys, the points kept off the carriageways and within the buffer) of one grid."""
    import shapely

    where = f"receiver_grids[{i}]"
    around, _, roads, road_w = _road_lines(layout, grid, where, source)
    s = grid.spacing_m
    if grid.bbox_m is not None:
        x0, y0, x1, y1 = grid.bbox_m
    else:
        points = np.concatenate(around)
        x0, y0 = np.floor((points.min(axis=0) - grid.buffer_m) / s) * s
        x1, y1 = np.ceil((points.max(axis=0) + grid.buffer_m) / s) * s
    xs = x0 + s * np.arange(int(np.floor((x1 - x0) / s + 1e-9)) + 1)
    ys = y0 + s * np.arange(int(np.floor((y1 - y0) / s + 1e-9)) + 1)
    n = len(xs) * len(ys)
    if n > MAX_GRID_POINTS and not grid.allow_large:
        minutes = n * n_elements / paths_per_s / 60.0
        raise InputError(f"{where}.spacing_m: {s:g} m gives {n:,} points, more than "
                         f"{MAX_GRID_POINTS:,} (about {minutes:.0f} min of propagation "
                         f"from {n_elements:,} road elements); expected a coarser spacing_m, a "
                         "smaller area, or allow_large = true", source)
    x, y = np.meshgrid(xs, ys)
    keep = np.ones(x.shape, bool)
    for w in sorted(set(road_w)):  # off the carriageways
        group = shapely.MultiLineString([ln for ln, wl in zip(roads, road_w, strict=True)
                                         if wl == w])
        shapely.prepare(group)
        keep &= ~shapely.dwithin(group, shapely.points(x, y), w)
    if grid.buffer_m is not None:
        group = shapely.MultiLineString(list(around))
        shapely.prepare(group)
        keep &= shapely.dwithin(group, shapely.points(x, y), grid.buffer_m)
    return xs, ys, keep


def point_levels(xyz: np.ndarray, height_m: float, energy: np.ndarray, covered_s: np.ndarray,
                 element_xyz: np.ndarray, element_run: np.ndarray, source_height_m: np.ndarray,
                 propagation: PropagationSpec, period_s: float, start_clock_s: float,
                 site: Site | None = None, cutoff: bool = False) -> dict[str, np.ndarray]:
    """The map's metrics at points (module notes): a grid's kept points, or façade points.

    Parameters
    ----------
    xyz : numpy.ndarray
        (m, 3) the points (x, y, z) [m].
    height_m : float
        Their height above their ground [m] (the ground term's h_r).
    energy : numpy.ndarray
        E [pW·s], shape (n_slices, n_elements, n_sources, 8)
        (:attr:`~hvsumo.element_emission.ElementEmission.energy`).
    covered_s : numpy.ndarray
        T_p of each slice [s].
    element_xyz : numpy.ndarray
        (n_elements, 3) each element's middle on the road surface [m].
    element_run : numpy.ndarray
        (n_elements,) each element's road or lane: the screened attenuation is interpolated
        between sampled elements of one run only (:func:`~hvsumo.road_attenuation.
        road_attenuation`).
    source_height_m : numpy.ndarray
        Each source's height above the road [m].
    propagation : PropagationSpec
    period_s, start_clock_s : float
        The slice length [s] and the clock at simulation time 0 [s after midnight].
    site : Site, optional
        Terrain, barriers, buildings and ground areas (the receivers' propagation over them);
        None: flat open ground.
    cutoff : bool
        Hear only the elements within ``propagation.cutoff_m`` of a point (a network that is
        not one road, as its receivers).

    Returns
    -------
    dict of str to numpy.ndarray
        :func:`hvsumo.noise_map.period_levels`, each of shape (m,) [dB(A)].
    """
    site = site or Site()
    heard = np.flatnonzero(energy.sum(axis=(0, 2, 3)) > 0)
    n_slices = energy.shape[0]
    received = np.zeros((n_slices, len(xyz)))
    if len(heard):
        weighting = octave_a_weighting()
        heights = np.unique(source_height_m)
        # per height, the energy of its sources together: (heights, slices, elements heard, 8)
        by_height = np.stack([energy[:, heard][:, :, source_height_m == h].sum(axis=2)
                              for h in heights])
        sources = element_xyz[heard]
        step = max(1, TABLE_CHUNK_VALUES // (len(heard) * len(heights) * 8))
        receiver_height = np.full(len(xyz), height_m)
        for start in range(0, len(xyz), step):
            points = xyz[start:start + step]
            attenuation = road_attenuation(
                sources, points, heights, receiver_height[start:start + step],
                runs=element_run[heard], ground=propagation.ground,
                ground_areas=site.ground_areas, barriers=site.barrier_tops(),
                buildings=site.buildings, terrain=site.terrain,
                ground_method=site.ground_method, temperature_c=propagation.temperature_c,
                humidity_pct=propagation.humidity_pct)
            weighted = to_energy(weighting - attenuation)  # (heights, points, elements, 8)
            if cutoff:
                far = np.hypot(points[:, None, 0] - sources[None, :, 0],
                               points[:, None, 1] - sources[None, :, 1]) > propagation.cutoff_m
                weighted[:, far] = 0.0
            received[:, start:start + step] = slice_energy_at(
                by_height.transpose(1, 2, 0, 3), weighted.transpose(1, 2, 0, 3))
    start_s = np.arange(n_slices) * period_s
    return period_levels(received, covered_s, map_periods(start_s, covered_s, period_s,
                                                          start_clock_s))


def level_table(grids: list[PlacedGrid], levels: list[dict[str, np.ndarray]]) -> pd.DataFrame:
    """``grid_levels.parquet``: one row per kept point of every grid (module notes)."""
    frames = []
    for grid, got in zip(grids, levels, strict=True):
        n = len(grid.xyz)
        frame = {"grid": np.full(n, grid.name, dtype=object), "x_m": grid.xyz[:, 0],
                 "y_m": grid.xyz[:, 1], "z_m": grid.xyz[:, 2]}
        frame.update({column: got.get(metric, np.full(n, np.nan))
                      for metric, column in LEVEL_COLUMNS.items()})
        frames.append(pd.DataFrame(frame))
    return pd.concat(frames, ignore_index=True)


def raster(grid: PlacedGrid, values: np.ndarray) -> np.ndarray:
    """*values* at the kept points as a (ny, nx) float32 image, north (the largest y) first,
    NaN off the kept points."""
    image = np.full(grid.keep.shape, np.nan, np.float32)
    image[grid.keep] = values
    return image[::-1]


def _transform(grid: PlacedGrid, offset):
    from rasterio.transform import from_origin

    s = grid.spec.spacing_m
    return from_origin(grid.xs[0] - s / 2 - offset[0], grid.ys[-1] + s / 2 - offset[1], s, s)


def write_geotiff(path: Path, grid: PlacedGrid, values: np.ndarray, crs, offset,
                  tags: dict[str, str]) -> Path:
    """One metric of *grid* as a float32 GeoTIFF at *path*, written whole (atomically)."""
    import rasterio

    image = raster(grid, values)
    with atomic_path(path) as tmp:
        with rasterio.open(tmp, "w", driver="GTiff", height=image.shape[0],
                           width=image.shape[1], count=1, dtype="float32", nodata=np.nan,
                           crs=crs, transform=_transform(grid, offset)) as dst:
            dst.write(image, 1)
            dst.update_tags(**tags)
    return path


def contours(grids: list[PlacedGrid], levels: list[dict[str, np.ndarray]], crs, offset):
    """The contour polygons of the 5 dB classes (:data:`~hvsumo.noise_map.CONTOUR_EDGES_DB`) of
    every grid and metric of :data:`LEVEL_COLUMNS` the run covers: the kept points' cells of
    each class merged (:func:`rasterio.features.shapes`), with ``grid``, ``period`` (the
    metric), ``class`` (``"<45"``, ``"45-50"``, …, ``">=75"``), ``low_dB`` and ``high_dB``
    (the class's edges; −inf / inf at the ends)."""
    import geopandas as gpd
    import shapely
    from rasterio.features import shapes

    labels = class_labels()
    edges = [-np.inf, *CONTOUR_EDGES_DB, np.inf]
    rows, geometry = [], []
    for grid, got in zip(grids, levels, strict=True):
        transform = _transform(grid, offset)
        for metric in LEVEL_COLUMNS:
            if metric not in got:
                continue
            classes = level_class(raster(grid, got[metric])).astype(np.int32)
            for shape, value in shapes(classes, mask=classes >= 0, transform=transform):
                k = int(value)
                geometry.append(shapely.MultiPolygon([shapely.geometry.shape(shape)]))
                rows.append({"grid": grid.name, "period": metric, "class": labels[k],
                             "low_dB": edges[k], "high_dB": edges[k + 1]})
    frame = pd.DataFrame(rows, columns=["grid", "period", "class", "low_dB", "high_dB"])
    return gpd.GeoDataFrame(frame, geometry=geometry, crs=crs)


def write_noise_maps(out: Path, grids: list[PlacedGrid], levels: list[dict[str, np.ndarray]],
                     net_file: Path, metadata: dict[str, str]) -> list[str]:
    """The GeoTIFFs of every grid, metric and clock hour in ``noise_maps/`` (module notes);
    returns their names (relative to *out*)."""
    from hvsumo.run.gis import network_projection

    crs, offset = network_projection(net_file)
    tags = {"coordinates": "the network's CRS (network - netOffset)" if crs is not None
            else "SUMO network coordinates, no projection",
            "units": "dB(A)", **{f"hvsumo_{k}": v for k, v in metadata.items()
                                  if k != "scenario"}}
    folder = out / RASTER_DIR
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for grid, got in zip(grids, levels, strict=True):
        for metric, values in got.items():
            name = f"{grid.name}_{_raster_name(metric)}.tif"
            write_geotiff(folder / name, grid, values, crs, offset,
                          {**tags, "metric": metric, "grid": grid.name})
            written.append(f"{RASTER_DIR}/{name}")
    for stale in folder.glob("*.tif"):  # a rerun's tifs of grids or hours no longer mapped
        if f"{RASTER_DIR}/{stale.name}" not in written:
            os.remove(stale)
    return written


def _raster_name(metric: str) -> str:
    """A metric's file name part: ``LAeq_1h_<hh>`` with two-digit hours."""
    if metric.startswith("LAeq_1h_"):
        return f"LAeq_1h_{int(metric[8:]):02d}"
    return metric
