"""The attenuation from every point of a road to receivers, over terrain, past barriers and
buildings: exact at sampled points, interpolated in energy between them.

A run's lookup tables hold the attenuation A [dB] per source height, receiver, road point (every
metre of lane) and octave band. Over flat open ground that is :func:`~hvsumo.propagation.
attenuation_matrix`, vectorised and cheap, at every point. Screens, terrain, ground areas and the
alternative ground method change it by the correction ΔA = A_path − A_flat, with A_path from
:func:`~hvsumo.propagation.path_attenuation` (the ray construction, about 0.1–0.2 ms a path).
:func:`road_attenuation` computes ΔA exactly only at sampled points and interpolates the energy
factor 10^(−ΔA/10) linearly in between:

* the samples are spaced by the angle under which a receiver sees the road: a step of at most
  ``angle_step`` × the plan distance to the receiver (at least 1 m, at most ``max_step_m``;
  every point where the points lie farther apart), and every run of points (a lane) has both
  its ends sampled;
* an interval whose two ends' ΔA differ by more than ``refine_db`` in any band (and source
  height) is halved, again and again, down to neighbouring points: the shadow edges of a
  barrier's ends and of the terrain are found to the point.

The error bound: between two neighbouring samples ΔA differs by at most ``refine_db`` in every
band, or the samples are neighbours; a table point between them is off the exact ΔA by less
than that where ΔA is monotonic between the samples. A feature narrower than a sample interval
whose ends agree (a gap between two barriers seen from a far receiver) can be missed.
``tests/test_road_attenuation.py`` measures it against the exact table: a wall with an end, a
terrain ridge.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.propagation import attenuation_matrix, path_attenuation

#: Default sample spacing as a fraction of the plan distance to the receiver [rad]: ~2.9°.
ANGLE_STEP = 0.05
#: Default largest sample spacing [m].
MAX_STEP_M = 64.0
#: Default largest ΔA difference between two neighbouring samples [dB] before refining.
REFINE_DB = 1.0


def _samples(distance: np.ndarray, along: np.ndarray, runs: np.ndarray, angle_step: float,
             max_step: float) -> np.ndarray:
    """Sorted indices of the sampled points of one receiver: a step of about
    ``angle_step`` × distance along the road (1 m to *max_step* m; every point where the points
    lie farther apart), both ends of every run. *along*: each point's plan distance from the
    previous one [m]."""
    step = np.clip(distance * angle_step, 1.0, max_step)
    w = np.cumsum(along / step)
    marks = np.flatnonzero(np.diff(np.floor(w)) > 0) + 1
    ends = np.flatnonzero(np.diff(runs) != 0)
    return np.unique(np.concatenate([[0, len(distance) - 1], marks, ends, ends + 1]))


def road_attenuation(road_xyz: ArrayLike, receiver_xyz: ArrayLike, source_heights_m: ArrayLike,
                     receiver_height_m: ArrayLike, *, runs: ArrayLike | None = None,
                     ground=0.0, ground_areas=(), barriers=(), buildings=(), terrain=None,
                     ground_method: str = "general", temperature_c: float = 10.0,
                     humidity_pct: float = 70.0, angle_step: float = ANGLE_STEP,
                     max_step_m: float = MAX_STEP_M,
                     refine_db: float = REFINE_DB) -> np.ndarray:
    """A [dB] from point sources at each road point and source height to each receiver.

    Parameters
    ----------
    road_xyz : array_like
        Road-surface points (x, y, z) [m], (n, 3), in order along each run (lane).
    receiver_xyz : array_like
        Receivers (x, y, z) absolute [m], (m, 3).
    source_heights_m : array_like
        Source heights above the road surface h [m], (h,).
    receiver_height_m : array_like
        Each receiver's height above its own ground [m], (m,) (the flat part's h_r).
    runs : array_like, optional
        The run (lane) of each road point, (n,), consecutive points of a run together; None:
        one run. Interpolation never crosses from one run to the next.
    ground, ground_areas, barriers, buildings, terrain, ground_method, temperature_c, humidity_pct
        As :func:`~hvsumo.propagation.path_attenuation` (*ground* one G, or (G_s, G_m, G_r)
        without ground areas). With *terrain* the paths are absolute: a source stands *h*
        above the road surface, or above the terrain where that lies higher (a cutting the
        road's points do not resolve), the barriers' tops are absolute. Without, each path runs
        over flat ground at z = 0 (the run's convention: flat ground at the road's height under
        each source): the source *h* above it, the receiver its *receiver_height_m*, the
        barriers' tops their heights above their own ground, and ΔA is taken against the same
        path without screens or areas.
    angle_step, max_step_m, refine_db
        The sampling (module notes).

    Returns
    -------
    numpy.ndarray
        A [dB], float32, shape (h, m, n, 8): the flat open ground's
        (:func:`~hvsumo.propagation.attenuation_matrix`) where no screen, terrain, ground area
        or alternative method is given, else corrected as the module notes say.
    """
    road = np.asarray(road_xyz, float)
    rec = np.asarray(receiver_xyz, float)
    heights = np.atleast_1d(np.asarray(source_heights_m, float))
    hr = np.broadcast_to(np.asarray(receiver_height_m, float), (len(rec),))
    flat = np.stack([attenuation_matrix(road, rec, h, hr, ground, temperature_c, humidity_pct)
                     for h in heights])
    if not (len(barriers) or len(buildings) or len(ground_areas) or terrain is not None
            or ground_method != "general"):
        return flat
    runs = np.zeros(len(road), np.int64) if runs is None else np.asarray(runs)
    if terrain is None:  # flat ground at z = 0 under every path: heights above it
        base, rec_frame = np.zeros(len(road)), np.column_stack([rec[:, :2], hr])
    else:
        base = np.maximum(road[:, 2], terrain.height(road[:, 0], road[:, 1]))
        rec_frame = rec
    distance = np.hypot(road[None, :, 0] - rec[:, None, 0], road[None, :, 1] - rec[:, None, 1])
    n_h, n_rec = len(heights), len(rec)
    delta = np.zeros(flat.shape, np.float64)  # ΔA at the samples

    def evaluate(pairs: np.ndarray) -> None:  # (k, 2) receiver, point
        j = np.repeat(pairs[:, 0], n_h)
        i = np.repeat(pairs[:, 1], n_h)
        h = np.tile(np.arange(n_h), len(pairs))
        src = np.column_stack([road[i, :2], base[i] + heights[h]])
        common = {"ground": ground, "terrain": terrain, "temperature_c": temperature_c,
                  "humidity_pct": humidity_pct}
        exact = path_attenuation(src, rec_frame[j], ground_areas=ground_areas,
                                 barriers=barriers, buildings=buildings,
                                 ground_method=ground_method, **common)
        # over a DEM the unscreened general-method path is the flat table's (local heights,
        # 3-D distance); on flat ground at z = 0 the frame's own unscreened path is taken
        reference = flat[h, j, i] if terrain is not None else path_attenuation(
            src, rec_frame[j], **common)
        delta[h, j, i] = exact - reference

    along = np.r_[0.0, np.hypot(*np.diff(road[:, :2], axis=0).T)]
    samples = [_samples(distance[j], along, runs, angle_step, max_step_m) for j in range(n_rec)]
    evaluate(np.concatenate([np.column_stack([np.full(len(s), j), s])
                             for j, s in enumerate(samples)]))
    while True:  # halve the intervals whose ends differ by more than refine_db
        new = []
        for j, s in enumerate(samples):
            gap = np.abs(delta[:, j, s[1:]] - delta[:, j, s[:-1]]).max(axis=(0, 2))
            wide = (gap > refine_db) & (np.diff(s) > 1) & (runs[s[1:]] == runs[s[:-1]])
            mid = (s[:-1][wide] + s[1:][wide]) // 2
            if len(mid):
                new.append(np.column_stack([np.full(len(mid), j), mid]))
                samples[j] = np.union1d(s, mid)
        if not new:
            break
        evaluate(np.concatenate(new))
    factor = 10.0 ** (-delta / 10.0)
    out = np.empty_like(flat)
    points = np.arange(len(road))
    for j, s in enumerate(samples):
        right = np.clip(np.searchsorted(s, points), 1, len(s) - 1)
        left = right - 1
        w = ((points - s[left]) / np.maximum(s[right] - s[left], 1))[None, :, None]
        f = factor[:, j, s[left]] * (1.0 - w) + factor[:, j, s[right]] * w
        out[:, j] = flat[:, j] - 10.0 * np.log10(f)
    return out
