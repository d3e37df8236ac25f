"""Where a run's receivers are, and the road positions their lookup tabulates (numpy only).

The receivers are placed and checked before anything of a run is written (a receiver beyond the
road or the cut-off, or below the ground, ends the run with one line); this module needs no
pandas, so a run places them before it hands SUMO its job and imports pandas while SUMO steps.
:func:`hvsumo.run.receivers.place_receivers` gives the same as a DataFrame.
"""

from __future__ import annotations

import numpy as np

from hvsumo.errors import InputError
from hvsumo.scenario import Receiver
from hvsumo.sumo.layout import NetworkLayout

#: Spacing of the source positions of the lookup tables along the road [m].
TABLE_STEP_M = 1.0


class LaneBins:
    """Source positions every :data:`TABLE_STEP_M` of plan distance along every lane of a
    network that is not one road (the receivers' lookup there).

    Attributes
    ----------
    points : numpy.ndarray
        (n, 3) x, y, z [m] of every bin, lane after lane.
    lane : numpy.ndarray
        Each bin's lane (index into the layout's lanes).
    first, count : numpy.ndarray
        Per lane, its first bin and its number of bins.
    """

    def __init__(self, layout: NetworkLayout):
        lanes = layout.network
        points, lane, count = [], [], []
        for k, plan in enumerate(lanes.plan_m):
            at = np.minimum(np.arange(0.0, plan + TABLE_STEP_M / 2, TABLE_STEP_M), plan)
            points.append(lanes.points_at(k, at))
            lane.append(np.full(len(at), k))
            count.append(len(at))
        self.points = np.concatenate(points)
        self.lane = np.concatenate(lane)
        self.count = np.array(count, np.int64)
        self.first = np.concatenate([[0], np.cumsum(self.count)[:-1]]).astype(np.int64)

    def distances(self, xy: np.ndarray) -> np.ndarray:
        """Plan distance [m] of every bin to each receiver at *xy* (m, 2): shape (m, n)."""
        return np.hypot(self.points[None, :, 0] - xy[:, None, 0],
                        self.points[None, :, 1] - xy[:, None, 1])


def _place_on_network(receivers: tuple[Receiver, ...], layout: NetworkLayout, cutoff_m: float,
                      source: str | None, terrain=None) -> dict[str, np.ndarray | list]:
    """:func:`receiver_columns` on a network that is not one road: receivers by (x, y, z) only,
    each at most *cutoff_m* from a road; its height above the nearest road surface (above the
    *terrain* where there is one)."""
    bins = LaneBins(layout)
    n = len(receivers)
    xyz, height = np.zeros((n, 3)), np.zeros(n)
    for i, r in enumerate(receivers):
        if r.xyz_m is None:
            raise InputError(f"receivers[{i}] ({r.name}): a receiver along the road (chainage_m) "
                             "needs a network that is one road; expected x_m, y_m, z_m", source)
        xyz[i] = r.xyz_m
        d = bins.distances(xyz[i:i + 1, :2])[0]
        k = int(np.argmin(d))
        if d[k] > cutoff_m:
            raise InputError(f"receivers[{i}] ({r.name}): {d[k]:.0f} m from the nearest road, "
                             f"beyond propagation.cutoff_m = {cutoff_m:g} m; expected a receiver "
                             "near the network", source)
        ground, what = (bins.points[k, 2], "the nearest road surface") if terrain is None \
            else (float(terrain.height(xyz[i, 0], xyz[i, 1])), "the DEM")
        if np.isnan(xyz[i, 2]):  # height_m above the ground
            xyz[i, 2] = ground + r.height_m
        height[i] = xyz[i, 2] - ground
        if height[i] <= 0:
            raise InputError(f"receivers[{i}].z_m: {xyz[i, 2]:g} m is not above {what} "
                             f"({ground:.2f} m); expected a receiver above the ground", source)
    return _columns(receivers, xyz, np.full(n, np.nan), np.full(n, np.nan), height)


def receiver_columns(receivers: tuple[Receiver, ...], layout: NetworkLayout,
                     source: str | None = None, cutoff_m: float = 1000.0,
                     terrain=None) -> dict[str, np.ndarray | list]:
    """Where the receivers are: both along the road and in network coordinates.

    A receiver along the road lies *offset_m* to the left of the northbound centre line at its
    chainage, *height_m* above the road there. A receiver given by (x, y, z) gets the chainage
    of its nearest point on that line (to :data:`TABLE_STEP_M`), its signed plan offset, and
    its height above the road there (flat ground at the road's elevation between them, as the
    propagation assumes).

    Returns
    -------
    dict
        Columns of one entry per receiver: ``name``, ``x_m``, ``y_m``, ``z_m``,
        ``chainage_m``, ``offset_m``, ``height_m`` [m], ``facade`` and ``line`` ("" off the
        receiver lines) (:func:`hvsumo.run.receivers.place_receivers`: as a DataFrame).

    On a network that is not one road, only receivers by (x, y, z) are placed: chainage_m and
    offset_m are NaN and height_m is above the nearest road surface (any lane's, plan distance);
    a receiver farther than *cutoff_m* [m] from every road is an error. A receiver by (x, y) and
    ``height_m`` (z NaN) is *height_m* above that nearest road surface (on a corridor: above its
    nearest point on the reference line). With a *terrain* (the run's DEM,
    :class:`~hvsumo.terrain.Terrain`) every receiver's height is above the DEM instead.

    Raises
    ------
    InputError
        A chainage beyond the road, or a receiver by coordinates below the road surface (or, on
        a network that is not one road, along the road or beyond the cut-off).
    """
    if layout.network is not None:
        return _place_on_network(receivers, layout, cutoff_m, source, terrain)
    n = len(receivers)
    chainage, offset = np.zeros(n), np.zeros(n)
    height = np.array([r.height_m for r in receivers], float)
    by_xyz = np.array([r.xyz_m is not None for r in receivers], bool)
    for i, r in enumerate(receivers):
        if r.xyz_m is None:
            if r.chainage_m > layout.length_m:
                raise InputError(f"receivers[{i}].chainage_m: {r.chainage_m:g} m is beyond the "
                                 f"road; expected at most {layout.length_m:g} m", source)
            chainage[i], offset[i] = r.chainage_m, r.offset_m
    xyz = np.zeros((n, 3))
    if by_xyz.any():
        samples = np.arange(0.0, layout.length_m + TABLE_STEP_M / 2, TABLE_STEP_M)
        line = layout.centre_at(layout.roads[0], samples)
        for i in np.flatnonzero(by_xyz):
            x, y, z = receivers[i].xyz_m
            k = int(np.argmin(np.hypot(line[:, 0] - x, line[:, 1] - y)))
            left = layout.left_normals(samples[k])
            chainage[i] = samples[k]
            offset[i] = float(np.dot([x - line[k, 0], y - line[k, 1]], left))
            ground, what = (line[k, 2], f"the road surface there (at chainage {samples[k]:g} m)") \
                if terrain is None else (float(terrain.height(x, y)), "the DEM")
            if np.isnan(z):  # height_m above the ground
                z = ground + height[i]
            height[i] = z - ground
            if height[i] <= 0:
                raise InputError(f"receivers[{i}].z_m: {z:g} m is not above {what} "
                                 f"({ground:.2f} m); expected a receiver above the ground",
                                 source)
            xyz[i] = (x, y, z)
    along = ~by_xyz
    if along.any():
        point = layout.centre_at(layout.roads[0], chainage[along])
        xy = point[:, :2] + offset[along][:, None] * layout.left_normals(chainage[along])
        ground = point[:, 2] if terrain is None else terrain.height(xy[:, 0], xy[:, 1])
        xyz[along] = np.column_stack([xy, ground + height[along]])
    return _columns(receivers, xyz, chainage, offset, height)


def _columns(receivers: tuple[Receiver, ...], xyz: np.ndarray, chainage: np.ndarray,
             offset: np.ndarray, height: np.ndarray) -> dict[str, np.ndarray | list]:
    return {"name": [r.name for r in receivers], "x_m": xyz[:, 0], "y_m": xyz[:, 1],
            "z_m": xyz[:, 2], "chainage_m": chainage, "offset_m": offset, "height_m": height,
            "facade": [r.facade for r in receivers], "line": [r.line or "" for r in receivers]}
