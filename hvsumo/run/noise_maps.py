"""A run's noise maps: the receiver grids placed before SUMO starts, their levels by the energy
path after the passes (:mod:`hvsumo.noise_map`), and what a GIS user opens.

Placement (:func:`place_grids`): a grid's points are every ``spacing_m`` in x and y of network
coordinates over its ``bbox_m`` (from xmin, ymin), or over the bounding box of the roads (of its
``edges``) grown by ``buffer_m`` and snapped to multiples of ``spacing_m``, keeping the points
within ``buffer_m`` (plan distance) of a road's centre line. A point on a carriageway is
dropped: within the half width of a corridor's carriageway of its centre line, or on any other
network within :data:`LANE_HALF_WIDTH_M` of a lane's centre line. Each point is ``height_m``
above the road surface where a receiver there would be (:func:`road_surface`: flat ground at
that height, as for the receivers). A grid of more than :data:`MAX_GRID_POINTS` points needs
``allow_large = true``.
Buildings are not modelled yet: no point is dropped for one.

Levels (:func:`grid_levels`): per chunk of points (so that at most
:data:`TABLE_CHUNK_VALUES` attenuation values are held: never points × elements × sources ×
bands at once), the ISO 9613-2 attenuation from every element that received energy to each
point at each source height (:func:`hvsumo.propagation.attenuation_matrix`, flat ground at local
heights, no barriers, as for the receivers; on a network that is not one road only elements
within ``[propagation] cutoff_m``), A-weighted, times the elements' energy per slice
(:func:`hvsumo.noise_map.slice_energy_at`), then cut into the map's periods
(:func:`hvsumo.noise_map.period_levels`).

Outputs (:func:`write_noise_maps`): ``grid_levels.parquet`` (one row per point: ``grid``,
``x_m``, ``y_m``, ``z_m`` and the period levels ``LAeq_dBA``, ``LAeq_15h_day_dBA``,
``LAeq_9h_night_dBA``, ``Lden_dB``, ``Lnight_dB``, NaN where the run does not cover the
period); ``noise_maps/<grid>_<metric>.tif`` per metric and clock hour (``LAeq_1h_<hh>``, hours
from midnight of the first day), float32 GeoTIFFs with NaN off the grid's points, in the
network's CRS where it has a projection (projected = network − netOffset), else in network
coordinates without CRS (the tag ``coordinates`` says which); and the contour polygons of the
5 dB classes of :data:`hvsumo.noise_map.CONTOUR_EDGES_DB` (:func:`contours`), the
``noise_contours`` layer of ``run.gpkg``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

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
from hvsumo.propagation import attenuation_matrix
from hvsumo.run.receivers import TABLE_STEP_M, LaneBins
from hvsumo.scenario import PropagationSpec, ReceiverGrid
from hvsumo.sumo.layout import NetworkLayout

#: Points of a grid without ``allow_large = true`` [-].
MAX_GRID_POINTS = 100_000
#: Source–point paths the attenuation tables compute per second [1/s], for the estimate of a
#: large grid's time (measured by ``benchmarks/noise_map_cost.py`` on the 2-core machine of
#: README, Performance: about 1.2 M).
PATHS_PER_S = 1.0e6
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
    """(n, 3) points on the road surface every :data:`~hvsumo.run.receivers.TABLE_STEP_M` [m],
    where a point's height is taken from as a receiver's: a corridor's reference line (the
    northbound centre line), or every lane of any other network."""
    if layout.network is not None:
        return LaneBins(layout).points
    return layout.centre_at(layout.roads[0], np.arange(0.0, layout.length_m + TABLE_STEP_M / 2,
                                                       TABLE_STEP_M))


def place_grids(grids: tuple[ReceiverGrid, ...], layout: NetworkLayout,
                n_elements: int, source: str | None = None) -> list[PlacedGrid]:
    """The points of each grid (module notes).

    Parameters
    ----------
    grids : tuple of ReceiverGrid
    layout : NetworkLayout
    n_elements : int
        The road elements, for the time estimate of a large grid.
    source : str, optional
        The scenario file, for the errors.

    Raises
    ------
    InputError
        A grid of more than :data:`MAX_GRID_POINTS` points without ``allow_large``, ``edges``
        on a corridor or not on the network, or a grid that keeps no point.
    """
    import shapely

    surface = road_surface(layout)
    tree = shapely.STRtree(shapely.points(surface[:, :2]))
    placed = []
    for i, grid in enumerate(grids):
        where = f"receiver_grids[{i}]"
        around, around_w, roads, road_w = _road_lines(layout, grid, where, source)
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
            minutes = n * n_elements / PATHS_PER_S / 60.0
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
        if not keep.any():
            raise InputError(f"{where}: no point left off the carriageways; expected a grid "
                             "around the roads", source)
        kept = np.column_stack([x[keep], y[keep]])
        nearest = tree.query_nearest(shapely.points(kept), return_distance=False,
                                     all_matches=False)[1]
        z = surface[nearest, 2] + grid.height_m
        placed.append(PlacedGrid(grid, xs, ys, keep, np.column_stack([kept, z])))
    return placed


def grid_levels(grid: PlacedGrid, energy: np.ndarray, covered_s: np.ndarray,
                element_xyz: np.ndarray, source_height_m: np.ndarray,
                propagation: PropagationSpec, period_s: float, start_clock_s: float,
                cutoff: bool = False) -> dict[str, np.ndarray]:
    """The map's metrics at every kept point of *grid* (module notes).

    Parameters
    ----------
    grid : PlacedGrid
    energy : numpy.ndarray
        E [pW·s], shape (n_slices, n_elements, n_sources, 8)
        (:attr:`~hvsumo.element_emission.ElementEmission.energy`).
    covered_s : numpy.ndarray
        T_p of each slice [s].
    element_xyz : numpy.ndarray
        (n_elements, 3) each element's middle on the road surface [m].
    source_height_m : numpy.ndarray
        Each source's height above the road [m].
    propagation : PropagationSpec
    period_s, start_clock_s : float
        The slice length [s] and the clock at simulation time 0 [s after midnight].
    cutoff : bool
        Hear only the elements within ``propagation.cutoff_m`` of a point (a network that is
        not one road, as its receivers).

    Returns
    -------
    dict of str to numpy.ndarray
        :func:`hvsumo.noise_map.period_levels`, each of shape (m,) [dB(A)].
    """
    heard = np.flatnonzero(energy.sum(axis=(0, 2, 3)) > 0)
    n_slices = energy.shape[0]
    received = np.zeros((n_slices, len(grid.xyz)))
    if len(heard):
        weighting = octave_a_weighting()
        heights = np.unique(source_height_m)
        # per height, the energy of its sources together: (slices, elements heard, 8)
        by_height = [energy[:, heard][:, :, source_height_m == h].sum(axis=2) for h in heights]
        sources = element_xyz[heard]
        step = max(1, TABLE_CHUNK_VALUES // (len(heard) * 8))
        receiver_height = np.full(len(grid.xyz), grid.spec.height_m)
        for start in range(0, len(grid.xyz), step):
            points = grid.xyz[start:start + step]
            for h, e in zip(heights, by_height, strict=True):
                weighted = to_energy(weighting - attenuation_matrix(
                    sources, points, h, receiver_height[start:start + step], propagation.ground,
                    propagation.temperature_c, propagation.humidity_pct))
                if cutoff:
                    far = np.hypot(points[:, None, 0] - sources[None, :, 0],
                                   points[:, None, 1] - sources[None, :, 1]) \
                        > propagation.cutoff_m
                    weighted[far] = 0.0
                received[:, start:start + step] += slice_energy_at(e[:, :, None, :],
                                                                   weighted[:, :, None, :])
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
