"""Ground heights on a grid, and the ground profile under a source–receiver path.

A :class:`Terrain` holds heights z [m] at the nodes of a rectilinear grid (axes x and y [m],
each strictly increasing, uniform or not) and interpolates them bilinearly within each cell;
outside the grid the edge values are held. It is the ground model of
:func:`hvsumo.propagation.path_attenuation` (ISO 9613-2 over non-flat ground: heights above
the ground, the mean path height of §7.3.2 and screening by terrain ridges in §7.4).

Pure numpy, no I/O: :func:`hvsumo.terrain_file.terrain_from_geotiff` reads one from a DEM.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.elevation import bilinear
from hvsumo.errors import InputError


class Terrain:
    """Heights z on the grid of axes x, y, bilinear within each cell.

    Parameters
    ----------
    x : array_like
        Grid axis along x [m], shape (n_x,), n_x ≥ 2, strictly increasing.
    y : array_like
        Grid axis along y [m], shape (n_y,), n_y ≥ 2, strictly increasing.
    z : array_like
        Ground heights [m] at the nodes, shape (n_y, n_x) (row i at y[i], column j at x[j]),
        finite.

    Raises
    ------
    InputError
        If the axes are not strictly increasing or the heights do not match them.
    """

    def __init__(self, x: ArrayLike, y: ArrayLike, z: ArrayLike):
        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        self.z = np.asarray(z, dtype=float)
        for name, axis in (("x", self.x), ("y", self.y)):
            if axis.ndim != 1 or axis.size < 2 or np.any(np.diff(axis) <= 0):
                raise InputError(f"Terrain {name}: expected a strictly increasing axis of at "
                                 f"least 2 values [m], got shape {axis.shape}")
        if self.z.shape != (self.y.size, self.x.size):
            raise InputError(f"Terrain z: expected shape (len(y), len(x)) = "
                             f"{(self.y.size, self.x.size)}, got {self.z.shape}")
        if not np.all(np.isfinite(self.z)):
            raise InputError("Terrain z: expected finite heights [m] (fill gaps first)")
        for a in (self.x, self.y, self.z):
            a.flags.writeable = False

    def height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Ground height [m] at points (x, y) [m], bilinear; the edge values beyond the grid.

        Returns
        -------
        numpy.ndarray
            z [m], shape ``broadcast(x, y)``.
        """
        px, py = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        px = np.clip(px, self.x[0], self.x[-1])
        py = np.clip(py, self.y[0], self.y[-1])
        j = np.clip(np.searchsorted(self.x, px, side="right") - 1, 0, self.x.size - 2)
        i = np.clip(np.searchsorted(self.y, py, side="right") - 1, 0, self.y.size - 2)
        fx = (px - self.x[j]) / (self.x[j + 1] - self.x[j])
        fy = (py - self.y[i]) / (self.y[i + 1] - self.y[i])
        return bilinear(self.z, i + fy, j + fx)  # the axes' fractional node indices

    @property
    def step_m(self) -> float:
        """The spacing of the profiles' regular samples [m]: a quarter of the finest grid
        spacing."""
        return 0.25 * float(min(np.diff(self.x).min(), np.diff(self.y).min()))

    def profile(self, a_xy: ArrayLike, b_xy: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The ground profile under the plan segment from *a_xy* to *b_xy*.

        Sampled where the segment crosses a grid line (where the bilinear surface has its
        kinks) and between those every :attr:`step_m` at most (inside a cell the surface along a
        line is a parabola), always including both ends (:meth:`profiles` of one segment).

        Parameters
        ----------
        a_xy, b_xy : array_like
            Plan end points (x, y) [m].

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            Plan distance from *a_xy* s [m] (increasing, from 0 to |b − a|) and the ground
            height there z [m].
        """
        s, z = self.profiles(np.asarray(a_xy, float)[None, :2], np.asarray(b_xy, float)[None, :2])
        keep = np.r_[True, np.diff(s[0]) > 0]
        return s[0][keep], z[0][keep]

    def profiles(self, a_xy: ArrayLike, b_xy: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The ground profiles under many plan segments *a_xy* → *b_xy* (each (n, 2)) at once.

        The samples of :meth:`profile` (grid-line crossings, every :attr:`step_m` at most, both
        ends), padded to one length: row i holds its own samples in increasing s, then copies of
        its end point (zero-length steps).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            s [m] along each segment and z [m], shape (n, k).
        """
        a = np.asarray(a_xy, float)[..., :2].reshape(-1, 2)
        b = np.asarray(b_xy, float)[..., :2].reshape(-1, 2)
        delta = b - a
        length = np.hypot(delta[:, 0], delta[:, 1])
        parts = [np.zeros((len(a), 1)), np.ones((len(a), 1))]
        for k, axis in enumerate((self.x, self.y)):
            lo = np.searchsorted(axis, np.minimum(a[:, k], b[:, k]), side="right")
            hi = np.searchsorted(axis, np.maximum(a[:, k], b[:, k]), side="left")
            count = np.where(delta[:, k] != 0, hi - lo, 0)
            width = int(count.max(initial=0))
            j = np.minimum(lo[:, None] + np.arange(width), axis.size - 1)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (axis[j] - a[:, k:k + 1]) / delta[:, k:k + 1]
            parts.append(np.where(np.arange(width) < count[:, None], t, np.nan))
        n = np.ceil(length / self.step_m).astype(np.int64) + 1  # regular samples per row
        width = int(n.max(initial=1))
        k = np.arange(width)
        parts.append(np.where(k < n[:, None], k / np.maximum(n[:, None] - 1, 1), np.nan))
        t = np.sort(np.concatenate(parts, axis=1), axis=1)  # NaN (padding) last
        t = np.where(np.isnan(t), 1.0, np.clip(t, 0.0, 1.0))
        pts = a[:, None, :] + t[..., None] * delta[:, None, :]
        return t * length[:, None], self.height(pts[..., 0], pts[..., 1])

    def __repr__(self) -> str:
        return (f"Terrain(x {self.x[0]:g}…{self.x[-1]:g} m ({self.x.size}), "
                f"y {self.y[0]:g}…{self.y[-1]:g} m ({self.y.size}), "
                f"z {self.z.min():g}…{self.z.max():g} m)")
