"""A run as GIS layers: a GeoPackage of the receivers and of the point-source map.

:func:`write_geopackage` writes two point layers that QGIS (or any OGR reader) opens directly:

* ``receivers`` — one 3-D point per receiver at (``x_m``, ``y_m``, ``z_m``), with every column of
  ``receivers.csv`` (its metrics);
* ``point_sources`` — one 3-D point per row of the point-source map (direction, period,
  source_m), on its carriageway's centre line at ``source_m``
  (:meth:`hvsumo.sumo.layout.NetworkLayout.centre_at`), with every column of the map (its levels per
  period);
* on a network that is not one road, instead, ``point_source_map`` — one 3-D line per row of the
  map (period, edge, lane_id, pos_m): the lane element's centre line, with every column of the
  map (QGIS draws the emission map of the whole network from it);
* where the receivers' site has them, ``barriers`` (each barrier's top edge as a 3-D line, its
  name and mean height above its ground) and ``buildings`` (footprints, name and height).

Coordinates
-----------
A SUMO network records its projection in its ``<location>`` element
(:func:`~hvsumo.sumo.net_file.network_crs`): ``projParameter`` is a PROJ string (``!`` when the
network has none) and ``netOffset`` the shift SUMO added to the projected coordinates, so network =
projected + netOffset. Where the network has a projection the layers are written in it (projected =
network − netOffset); where it has none the layers have no CRS and are in network coordinates. The
tables' own ``x_m``, ``y_m``, ``z_m`` columns are kept as they are: network coordinates [m].

The CRS is written as an EPSG code where pyproj identifies one (``CRS.to_epsg()``, which is also
what pyogrio does when writing), otherwise as WKT. A datum-less PROJ string such as
``+proj=utm +zone=56 +south +ellps=GRS80 +units=m +no_defs`` identifies as EPSG:7856
(GDA2020 / MGA zone 56), the GRS80 UTM zone 56 S in the EPSG database that pyproj ranks first.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from hvsumo.errors import InputError, describe, require_columns
from hvsumo.files import atomic_path
from hvsumo.sumo.net_file import network_crs

#: Layer names in the GeoPackage.
RECEIVERS_LAYER = "receivers"
POINT_SOURCES_LAYER = "point_sources"
#: The point-source map of a network that is not one road: a line per lane element and period.
POINT_SOURCE_LINES_LAYER = "point_source_map"
#: The noise maps' contour polygons (:func:`hvsumo.run.noise_maps.contours`).
NOISE_CONTOURS_LAYER = "noise_contours"
#: The site's barriers (their top edges) and buildings (:class:`hvsumo.run.site.Site`).
BARRIERS_LAYER = "barriers"
BUILDINGS_LAYER = "buildings"

#: Columns a receivers table needs: its position in network coordinates [m].
RECEIVER_XYZ = ("x_m", "y_m", "z_m")


def _pyproj_crs(proj: str, source: str):
    """*proj* as a :class:`pyproj.CRS`: its EPSG code where pyproj identifies one, else as
    given."""
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    try:
        crs = CRS.from_user_input(proj)
    except CRSError as err:
        raise InputError(f"location projParameter {proj!r} is not a projection pyproj "
                         f"understands ({describe(err)})", source) from None
    epsg = crs.to_epsg()
    return CRS.from_epsg(epsg) if epsg else crs


def network_projection(net_file: str | Path):
    """The CRS layers of a network's points are written in, and what to subtract from network
    coordinates to get there.

    Returns
    -------
    crs : pyproj.CRS or None
        The network's projection (:func:`network_crs`), by its EPSG code where pyproj identifies
        one; None when the network has none.
    offset : tuple of float
        netOffset (x, y) [m] (projected = network − offset); (0, 0) without a projection (the
        layers are then in network coordinates).

    Raises
    ------
    InputError
        As :func:`network_crs`, or for a projection pyproj does not understand.
    """
    proj, offset = network_crs(net_file)
    if proj is None:
        return None, (0.0, 0.0)
    return _pyproj_crs(proj, str(net_file)), offset


def _point_source_xyz(point_source_map: pd.DataFrame, layout) -> np.ndarray:
    """(n, 3) network coordinates [m] of the map's rows: the centre line of each row's direction
    at its source_m (rows without a ``direction`` column are on "north")."""
    require_columns(point_source_map, ["source_m"], "point-source map")
    n = len(point_source_map)
    xyz = np.full((n, 3), np.nan)
    if "direction" in point_source_map:
        direction = point_source_map["direction"].astype(str).to_numpy()
    else:
        direction = np.full(n, "north")
    chainage = point_source_map["source_m"].to_numpy(float)
    for name in dict.fromkeys(direction):
        if name not in layout.centre_lines:
            raise InputError(f"point-source map: direction {name!r} is not on the network; "
                             f"expected one of {', '.join(layout.centre_lines)}", layout.source)
        rows = direction == name
        xyz[rows] = layout.centre_at(name, chainage[rows])
    return xyz


def _layer(frame: pd.DataFrame, xyz: np.ndarray, offset: tuple[float, float], crs):
    """*frame* (a copy, index reset) as a GeoDataFrame of 3-D points at *xyz* − *offset*."""
    import geopandas as gpd

    frame = frame.reset_index(drop=True)
    x = xyz[:, 0] - offset[0]
    y = xyz[:, 1] - offset[1]
    return gpd.GeoDataFrame(frame, geometry=gpd.points_from_xy(x, y, xyz[:, 2]), crs=crs)


def _line_layer(frame: pd.DataFrame, lines: list[np.ndarray], offset: tuple[float, float],
                crs):
    """*frame* as a GeoDataFrame of 3-D lines (*lines*: rows x, y, z per row) − *offset*."""
    import geopandas as gpd
    import shapely

    frame = frame.reset_index(drop=True)
    shift = np.array([offset[0], offset[1], 0.0])
    geometry = [shapely.LineString(line - shift) if len(line) > 1 else
                shapely.LineString(np.vstack([line, line]) - shift) for line in lines]
    return gpd.GeoDataFrame(frame, geometry=geometry, crs=crs)


def _polygon_layer(frame: pd.DataFrame, rings: list[np.ndarray], offset: tuple[float, float],
                   crs):
    """*frame* as a GeoDataFrame of polygons (*rings*: (k, 2) each, network coordinates) −
    *offset*."""
    import geopandas as gpd
    import shapely

    geometry = [shapely.Polygon(ring - np.asarray(offset)) for ring in rings]
    return gpd.GeoDataFrame(frame.reset_index(drop=True), geometry=geometry, crs=crs)


def write_geopackage(path: str | Path, receivers: pd.DataFrame | None,
                     point_source_map: pd.DataFrame, layout, net_file: str | Path,
                     lines: list[np.ndarray] | None = None, noise_contours=None,
                     site=None) -> Path:
    """Write a run's receivers and point-source map as layers of a GeoPackage.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.gpkg`` to write (replaced whole, atomically; its folder is created if missing).
    receivers : pandas.DataFrame or None
        ``receivers.csv``'s table (:meth:`hvsumo.run.receivers.ReceiverPass.metrics`): needs
        ``x_m``, ``y_m``, ``z_m`` [m] in network coordinates; every column is kept. None (a run
        without receivers): no ``receivers`` layer.
    point_source_map : pandas.DataFrame
        The point-source map (``point_source_map.csv``, one row per (direction, period,
        source_m)): needs ``source_m`` [m] and, on a two-way run, ``direction`` ("north" when
        missing); every column is kept.
    layout : hvsumo.sumo.layout.NetworkLayout
        The network's layout, which places each source at
        ``layout.centre_at(direction, source_m)``.
    net_file : str or pathlib.Path
        The run's ``.net.xml`` (or ``.net.xml.gz``), whose ``<location>`` gives the CRS and the
        offset (:func:`network_crs`).
    lines : list of numpy.ndarray, optional
        On a network that is not one road: each map row's element as a centre line (rows x, y,
        z [m], network coordinates; :meth:`PointSourceMapSink.element_lines
        <hvsumo.run.sinks.PointSourceMapSink.element_lines>`). The map is then written as the
        line layer ``point_source_map`` (LineString Z) instead of the ``point_sources`` points.
    noise_contours : geopandas.GeoDataFrame, optional
        The noise maps' contour polygons (:func:`hvsumo.run.noise_maps.contours`, already in
        the layers' CRS), written as the layer ``noise_contours``.
    site : hvsumo.run.site.Site, optional
        The receivers' site: its barriers as the layer ``barriers`` (each its top edge, a
        LineString Z at the top's absolute z, with ``name`` and ``height_m``, the mean height
        above its ground) and its buildings as ``buildings`` (footprint polygons with ``name``
        and ``height_m``); a layer only where the site has any.

    Returns
    -------
    pathlib.Path
        *path*, holding the layers ``receivers`` (if *receivers* is given) and
        ``point_sources``: 3-D points (PointZ), in the network's CRS at projected = network −
        netOffset, or, when the network has no projection, without CRS in network coordinates.

    Raises
    ------
    InputError
        For a missing column, a direction not on *layout*, or a net file whose location cannot
        be read or whose projection pyproj does not understand.
    """
    path = Path(path)
    crs, offset = network_projection(net_file)
    layers = []
    if receivers is not None:
        require_columns(receivers, RECEIVER_XYZ, "receivers")
        xyz = receivers[list(RECEIVER_XYZ)].to_numpy(float)
        layers.append((RECEIVERS_LAYER, _layer(receivers, xyz, offset, crs)))
    if lines is not None:
        layers.append((POINT_SOURCE_LINES_LAYER,
                       _line_layer(point_source_map, lines, offset, crs)))
    else:
        xyz = _point_source_xyz(point_source_map, layout)
        layers.append((POINT_SOURCES_LAYER, _layer(point_source_map, xyz, offset, crs)))
    if noise_contours is not None:
        layers.append((NOISE_CONTOURS_LAYER, noise_contours))
    if site is not None and site.barriers:
        frame = pd.DataFrame({"name": list(site.barrier_names), "height_m": [
            float(np.mean(b[:, 2] - g)) for b, g in zip(site.barriers, site.barrier_ground,
                                                        strict=True)]})
        layers.append((BARRIERS_LAYER, _line_layer(frame, list(site.barriers), offset, crs)))
    if site is not None and site.buildings:
        layers.append((BUILDINGS_LAYER, _polygon_layer(
            pd.DataFrame({"name": list(site.building_names),
                          "height_m": [h for _, h in site.buildings]}),
            [xy for xy, _ in site.buildings], offset, crs)))
    geometry_types = {POINT_SOURCE_LINES_LAYER: "LineString Z", BARRIERS_LAYER: "LineString Z",
                      NOISE_CONTOURS_LAYER: "MultiPolygon", BUILDINGS_LAYER: "Polygon"}
    with atomic_path(path) as tmp:
        tmp.unlink()  # GDAL creates the GeoPackage itself
        with warnings.catch_warnings():
            # no CRS is deliberate on a net without projection; pyogrio warns about it
            warnings.filterwarnings("ignore", message="'crs' was not provided")
            for k, (name, gdf) in enumerate(layers):
                gdf.to_file(tmp, layer=name, driver="GPKG", engine="pyogrio",
                            mode="w" if k == 0 else "a",
                            geometry_type=geometry_types.get(name, "Point Z"))
    return path
