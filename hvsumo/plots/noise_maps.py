"""A noise map on the road plan: a grid's levels as filled contours in the 5 dB classes of the
French noise-map standard NF S31-130 and its colours (:data:`hvsumo.noise_map.NF_S31_130_COLOURS`),
with the roads and the receivers."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from hvsumo.noise_map import CONTOUR_EDGES_DB, NF_S31_130_COLOURS, class_labels
from hvsumo.plots.layout import new_figure, outside_legend, save, style_axes

#: The levels beyond the classes' edges the contours are drawn to [dB(A)].
_OPEN_ENDS_DB = (-1000.0, 1000.0)


def figure_noise_map(path: str | Path, xs: np.ndarray, ys: np.ndarray, image: np.ndarray,
                     roads: Sequence[np.ndarray], receivers: np.ndarray | None = None, *,
                     label: str = "LAeq [dB(A)]", title: str | None = None,
                     metadata: Mapping[str, str] | None = None) -> Path:
    """A grid's levels as filled contours in the NF S31-130 classes, on the road plan.

    Parameters
    ----------
    path : str or pathlib.Path
        The PNG to write.
    xs, ys : numpy.ndarray
        The grid's x and y [m], increasing.
    image : numpy.ndarray
        Levels [dB(A)], shape (len(ys), len(xs)), row i at ys[i]; NaN off the grid's points.
    roads : sequence of numpy.ndarray
        The roads' centre lines (rows x, y[, z]) [m].
    receivers : numpy.ndarray, optional
        (n, 2) the receivers' x, y [m].
    label : str
        The metric and its unit, in the title.
    title : str, optional
    metadata : dict, optional
        The run's metadata for the PNG's text chunks.
    """
    width = max(float(xs[-1] - xs[0]), 1.0)
    height = max(float(ys[-1] - ys[0]), 1.0)
    fig, (ax,) = new_figure(size=(10.0, float(np.clip(10.0 * height / width + 1.5, 3.5, 9.0))))
    edges = [_OPEN_ENDS_DB[0], *CONTOUR_EDGES_DB, _OPEN_ENDS_DB[1]]
    cmap = ListedColormap(NF_S31_130_COLOURS)
    ax.contourf(xs, ys, np.ma.masked_invalid(image), levels=edges, cmap=cmap,
                norm=BoundaryNorm(edges, cmap.N))
    for line in roads:
        ax.plot(line[:, 0], line[:, 1], color="0.25", linewidth=0.8)
    handles = [Patch(facecolor=c, edgecolor="0.5") for c in NF_S31_130_COLOURS]
    labels = [f"{k} dB(A)" for k in class_labels()]
    if receivers is not None and len(receivers):
        handles.append(ax.scatter(receivers[:, 0], receivers[:, 1], s=14, color="black",
                                  marker="^", zorder=3))
        labels.append("receivers")
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_aspect("equal", adjustable="box")
    style_axes(ax, xlabel="x [m]", ylabel="y [m]", legend=False)
    outside_legend(fig, handles, labels)
    fig.suptitle(f"{title}: {label}" if title else label)
    return save(fig, path, metadata)
