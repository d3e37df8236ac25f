"""Screening by barriers, buildings and terrain ridges (ISO 9613-2:1996 §7.4, ISO/TR 17534-3).

The barrier attenuation of one diffracted path, per octave band (ISO 9613-2, Eq. 14)::

    D_z = 10·lg(3 + (C2/λ)·C3·z·K_met)   [dB]

* C2 = 20 (ground reflections are in A_gr, not image sources);
* C3 = 1 for single diffraction, for multiple diffraction (Eq. 15)
  C3 = (1 + (5λ/e)²) / (1/3 + (5λ/e)²), e the path length between the outer diffraction edges;
* z the path difference: the length of the diffracted path minus the direct distance d
  (Eqs. 16 and 17; over the top z = d_ss + d_sr + e − d in the vertical plane through source
  and receiver, around the vertical edges the same in the lateral plane);
* K_met = exp(−(1/2000)·√(d_ss·d_sr·d/(2z))) for z > 0 (Eq. 18), 1 for lateral paths;
* λ = 340 m/s / f with f = 62.5, 125, … 8000 Hz: the TR's screened cases sit within 0.01 dB in
  the 63 Hz band with 62.5 Hz and up to 0.045 dB low with 63 Hz (T16, whose printed
  C3 = 1.76 at e = 37.07 m follows 62.5 Hz, as a public transcription of the TR,
  morbuzaglo/noisebox-python-toolbox, also notes).

The paths are combined (ISO 9613-2, Eqs. 12 and 13, with the choices of ISO/TR 17534-3:2015,
clause 5, each kept here):

* the path over the top is the upper convex hull, in the vertical plane through source and
  receiver, of the cross-sections of every barrier, building and the terrain profile (a rubber
  band from source to receiver; its vertices between them are the diffraction edges);
* the caps of 20 dB (one edge) and 25 dB (two or more) apply to D_z of that path only;
* A_bar,top = D_z − A_gr in the bands where A_gr > 0, D_z where A_gr ≤ 0 (A_bar replaces the
  ground attenuation only where the ground attenuates), floored at 0; A_gr is that of the path
  without the screen;
* the lateral paths (left and right) go around the vertical edges in the plane through source
  and receiver normal to the vertical plane: a rubber band around the obstacles' footprints,
  each cut where that plane runs above the obstacle's top; they start from the obstacles that
  block the path over the top, and an obstacle the band would cut through joins it (T17);
  A_bar,lateral = D_z (Eq. 13), no cap, K_met = 1; over terrain an obstacle's edge where that
  plane runs underground is no support for it;
* no lateral path where the terrain screens (a terrain point is a vertex of the path over the
  top): a ridge has no ends to go around;
* A_bar = −10·lg Σ_paths 10^(−A_bar,i/10), floored at 0;
* a screen whose top stays below the line of sight does not attenuate (z ≤ 0 gives no path
  over the top: the 1996 edition; the negative path differences of ISO 9613-2:2024 are not
  modelled).

The path over the top (:func:`vertical_sections`, :func:`top_paths`) is vectorised over paths;
the lateral paths are built one path at a time (:func:`lateral_paths`), only for the paths an
obstacle blocks; :func:`diffraction_attenuation` and :func:`combined_barrier_attenuation` are
vectorised over paths and bands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.octaves import N_BANDS

#: The speed of sound of λ = c/f in Eq. 14 [m/s] (ISO 9613-2 §7.4: λ at the nominal mid-band
#: frequency, c = 340 m/s).
SPEED_OF_SOUND_M_S = 340.0
#: The frequencies of λ [Hz]: 62.5 Hz for the 63 Hz band (ISO/TR 17534-3, T16), then nominal.
DIFFRACTION_BANDS_HZ = 62.5 * 2.0 ** np.arange(N_BANDS)
DIFFRACTION_BANDS_HZ.flags.writeable = False
#: C2 of Eq. 14 with the ground reflections in A_gr.
C2 = 20.0
#: Caps on D_z of the path over the top [dB]: single and multiple diffraction (§7.4).
CAP_SINGLE_DB = 20.0
CAP_MULTIPLE_DB = 25.0

_TOL = 1e-9


def wavelength() -> np.ndarray:
    """λ per octave band [m], as used in Eqs. 14 and 15."""
    return SPEED_OF_SOUND_M_S / DIFFRACTION_BANDS_HZ


def diffraction_attenuation(z_m: ArrayLike, d_ss_m: ArrayLike, d_sr_m: ArrayLike,
                            distance_m: ArrayLike, e_m: ArrayLike, lateral: ArrayLike = False
                            ) -> np.ndarray:
    """D_z of diffracted paths per octave band (ISO 9613-2, Eqs. 14, 15, 18), capped over the top.

    Parameters
    ----------
    z_m : array_like
        Path difference z ≥ 0 [m] (Eqs. 16, 17).
    d_ss_m, d_sr_m : array_like
        Source to first edge and last edge to receiver [m].
    distance_m : array_like
        Direct source–receiver distance d [m].
    e_m : array_like
        Path length between the outer edges e [m]; 0 for a single edge (C3 = 1).
    lateral : array_like of bool, default False
        True for a path around vertical edges: K_met = 1 and no cap.

    Returns
    -------
    numpy.ndarray
        D_z [dB], shape ``broadcast(inputs) + (8,)``. Over the top capped at 20 dB (e = 0) or
        25 dB (e > 0).

    References
    ----------
    ISO 9613-2:1996, §7.4, Eqs. (14), (15), (18); ISO/TR 17534-3:2015, clause 5.
    """
    z, dss, dsr, d, e, lat = (np.asarray(v)[..., None] for v in np.broadcast_arrays(
        np.asarray(z_m, float), np.asarray(d_ss_m, float), np.asarray(d_sr_m, float),
        np.asarray(distance_m, float), np.asarray(e_m, float), np.asarray(lateral, bool)))
    lam = wavelength()
    multiple = e > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (5.0 * lam / np.where(multiple, e, 1.0)) ** 2
        c3 = np.where(multiple, (1.0 + t) / (1.0 / 3.0 + t), 1.0)  # Eq. (15)
        kmet = np.where(lat | (z <= 0), 1.0,
                        np.exp(-np.sqrt(dss * dsr * d / (2.0 * np.where(z > 0, z, 1.0)))
                               / 2000.0))  # Eq. (18)
    zpos = np.maximum(z, 0.0)
    dz = 10.0 * np.log10(3.0 + (C2 / lam) * c3 * zpos * kmet)  # Eq. (14)
    cap = np.where(multiple, CAP_MULTIPLE_DB, CAP_SINGLE_DB)
    return np.where(lat, dz, np.minimum(dz, cap))


def combined_barrier_attenuation(dz_top: ArrayLike, has_top: ArrayLike, dz_lateral: ArrayLike,
                                 has_lateral: ArrayLike, ground_db: ArrayLike) -> np.ndarray:
    """A_bar from the path over the top and the lateral paths (ISO 9613-2, Eqs. 12, 13).

    Parameters
    ----------
    dz_top : array_like
        D_z over the top [dB], shape (n, 8) (capped, from :func:`diffraction_attenuation`).
    has_top : array_like of bool
        Whether a screen is in the path over the top, shape (n,); without one A_bar = 0.
    dz_lateral : array_like
        D_z of the left and right paths [dB], shape (n, 2, 8).
    has_lateral : array_like of bool
        Which lateral paths exist, shape (n, 2).
    ground_db : array_like
        A_gr of the path without the screen [dB], shape (n, 8).

    Returns
    -------
    numpy.ndarray
        A_bar [dB] ≥ 0, shape (n, 8): A_bar,top = D_z − A_gr where A_gr > 0, else D_z (≥ 0);
        the paths summed in energy, 10^(−A/10).
    """
    dz_top = np.asarray(dz_top, float)
    has_top = np.asarray(has_top, bool)
    agr = np.asarray(ground_db, float)
    top = np.maximum(np.where(agr > 0, dz_top - agr, dz_top), 0.0)
    energy = 10.0 ** (-top / 10.0)
    lat = np.maximum(np.asarray(dz_lateral, float), 0.0)
    energy = energy + np.sum(np.where(np.asarray(has_lateral, bool)[..., None],
                                      10.0 ** (-lat / 10.0), 0.0), axis=-2)
    return np.where(has_top[..., None], np.maximum(-10.0 * np.log10(energy), 0.0), 0.0)


# --- the ray construction ---------------------------------------------------------------------

@dataclass(frozen=True)
class Obstacle:
    """A screening object in absolute coordinates: plan outline and top height per vertex.

    ``xy`` (k, 2) [m], ``top`` (k,) absolute z of its top edge [m], ``closed`` True for a
    building footprint (a polygon), False for a thin barrier (a polyline).
    """

    xy: np.ndarray
    top: np.ndarray
    closed: bool

    def edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Edge start and end points (m, 2) and their tops (m,)."""
        if self.closed:
            return self.xy, np.roll(self.xy, -1, axis=0), self.top, np.roll(self.top, -1)
        return self.xy[:-1], self.xy[1:], self.top[:-1], self.top[1:]


@dataclass(frozen=True)
class Edges:
    """Every edge of a list of obstacles, as arrays: starts and ends (m, 2) [m], tops (m,) [m]
    and the index of the obstacle each belongs to (m,)."""

    p0: np.ndarray
    p1: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    owner: np.ndarray
    count: int

    @classmethod
    def of(cls, obstacles: list[Obstacle]) -> Edges:
        parts = [o.edges() for o in obstacles]
        if not parts:
            e2, e1 = np.empty((0, 2)), np.empty(0)
            return cls(e2, e2, e1, e1, np.empty(0, np.intp), 0)
        owner = np.concatenate([np.full(len(p[0]), i) for i, p in enumerate(parts)])
        p0, p1, t0, t1 = (np.concatenate([p[k] for p in parts]) for k in range(4))
        return cls(p0, p1, t0, t1, owner, len(obstacles))


@dataclass(frozen=True)
class Path:
    """One diffracted path: z, d_ss, d_sr, e [m]."""

    z: float
    d_ss: float
    d_sr: float
    e: float


def _cross(o, a, b):
    """z of (a − o) × (b − o), broadcast over leading axes of 2-vectors."""
    o, a, b = np.asarray(o), np.asarray(a), np.asarray(b)
    return ((a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1])
            - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0]))


def upper_hull(points: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The upper convex hull from points[0] to *end*: a rubber band pulled over the points.

    *points* (n, 2) sorted by the first coordinate, points[0] the start; returns the hull
    vertices (start and end included) as an (m, 2) array; a point on the straight line is not
    a vertex.
    """
    pts = np.vstack([points, end[None, :]])
    hull: list[np.ndarray] = []
    scale = max(1.0, float(np.abs(pts).max()))
    for p in pts:
        while len(hull) >= 2 and _cross(hull[-2], hull[-1], p) >= -_TOL * scale**2:
            hull.pop()
        hull.append(p)
    return np.array(hull)


def _path_from_hull(hull: np.ndarray) -> Path | None:
    """z, d_ss, d_sr, e of a rubber band (its inner vertices the edges); None if straight."""
    if len(hull) < 3:
        return None
    seg = np.hypot(*np.diff(hull, axis=0).T)
    d = float(np.hypot(*(hull[-1] - hull[0])))
    return Path(z=float(seg.sum() - d), d_ss=float(seg[0]), d_sr=float(seg[-1]),
                e=float(seg[1:-1].sum()))


def vertical_sections(source: np.ndarray, receiver: np.ndarray, edges: Edges
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the plan paths cross the obstacles' edges, for n paths at once.

    Parameters
    ----------
    source, receiver : numpy.ndarray
        (n, 3) absolute [m] (z unused).
    edges : Edges

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        s [m] along each plan path where it crosses each edge, the z of the edge's top there
        [m], each shape (n, m) for the m edges, and whether it crosses (n, m).
    """
    a, b = source[:, None, :2], receiver[:, None, :2]
    d = b - a
    e = (edges.p1 - edges.p0)[None]
    den = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
    ap = edges.p0[None] - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ap[..., 0] * e[..., 1] - ap[..., 1] * e[..., 0]) / den
        u = (ap[..., 0] * d[..., 1] - ap[..., 1] * d[..., 0]) / den
        z = edges.t0[None] + u * (edges.t1 - edges.t0)[None]
    hit = (np.abs(den) > 1e-12) & (t > 0) & (t < 1) & (u >= 0) & (u <= 1)
    length = np.hypot(d[..., 0], d[..., 1])
    return np.where(hit, t * length, 0.0), np.where(hit, z, 0.0), hit


@dataclass(frozen=True)
class Paths:
    """Diffracted paths of n source–receiver pairs: z, d_ss, d_sr, e [m] (n,) each (as
    :class:`Path`), whether each exists (n,), and the objects that hold each one's diffraction
    edges, (n, objects) bool."""

    z: np.ndarray
    d_ss: np.ndarray
    d_sr: np.ndarray
    e: np.ndarray
    exists: np.ndarray
    used: np.ndarray


def top_paths(plan_m: np.ndarray, z_source: np.ndarray, z_receiver: np.ndarray,
              s: np.ndarray, z: np.ndarray, owner: np.ndarray, objects: int) -> Paths:
    """The paths over the top of n source–receiver pairs at once: in each one's vertical plane
    the rubber band from source to receiver over its points (an upper convex hull).

    Parameters
    ----------
    plan_m : numpy.ndarray
        Plan distance d_p from source to receiver [m], (n,).
    z_source, z_receiver : numpy.ndarray
        Absolute heights of source and receiver [m], (n,).
    s, z : numpy.ndarray
        Each pair's screening points in its vertical plane: s [m] along the plan path and z
        [m], (n, k): the obstacles' sections (:func:`vertical_sections`) and the terrain
        profile.
    owner : numpy.ndarray
        The object each point belongs to, (n, k) int; −1 for no point (padding).
    objects : int
        The number of objects (the width of :attr:`Paths.used`).

    Returns
    -------
    Paths
        Where the line of sight is free, ``exists`` is False and the lengths are 0.

    Notes
    -----
    Gift wrapping, vectorised over the pairs: from the source, the next vertex is the point
    ahead that the steepest line reaches (the farthest of equally steep ones); the receiver
    ends the band. Only points above the straight line can lift it, so only those take part
    (a point on it is not a vertex), and a pair whose line of sight is free is done at once.
    """
    n = len(plan_m)
    out = {k: np.zeros(n) for k in ("z", "d_ss", "d_sr", "e")}
    exists = np.zeros(n, bool)
    used = np.zeros((n, objects), bool)
    dp = np.asarray(plan_m, float)
    inside = (owner >= 0) & (s > _TOL) & (s < dp[:, None] - _TOL)
    with np.errstate(divide="ignore", invalid="ignore"):
        line = z_source[:, None] + (z_receiver - z_source)[:, None] * s / dp[:, None]
    above = inside & (z > line + _TOL)
    rows = np.flatnonzero(above.any(axis=1))
    if not len(rows):
        return Paths(**out, exists=exists, used=used)
    cols = np.flatnonzero(above[rows].any(axis=0))
    ps, pz, po = s[rows][:, cols], z[rows][:, cols], owner[rows][:, cols]
    ok = above[rows][:, cols]
    end_s, end_z, start_z = dp[rows], z_receiver[rows], z_source[rows]
    cs, cz = np.zeros(len(rows)), start_z.copy()          # the band's current vertex
    total, first, last = np.zeros(len(rows)), np.full(len(rows), np.nan), np.zeros(len(rows))
    vertices = np.zeros(len(rows), np.int64)
    active = np.arange(len(rows))
    while len(active):
        a = active
        ahead = ok[a] & (ps[a] > cs[a, None] + _TOL)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.where(ahead, (pz[a] - cz[a, None]) / (ps[a] - cs[a, None]), -np.inf)
            to_end = (end_z[a] - cz[a]) / (end_s[a] - cs[a])
        best = slope.max(axis=1, initial=-np.inf)
        scale = np.maximum(1.0, np.abs(to_end))
        turn = best > to_end + _TOL * scale  # a point lifts the band above the receiver line
        # of the steepest points, the farthest
        steep = ahead & (slope >= best[:, None] - _TOL * scale[:, None])
        k = np.argmax(np.where(steep, ps[a], -np.inf), axis=1)
        vs = np.where(turn, ps[a, k], end_s[a])
        vz = np.where(turn, pz[a, k], end_z[a])
        seg = np.hypot(vs - cs[a], vz - cz[a])
        total[a] += seg
        first[a] = np.where(np.isnan(first[a]), seg, first[a])
        last[a] = seg
        vertices[a] += turn
        hit = a[turn]
        used[rows[hit], po[hit, k[turn]]] = True
        cs[a], cz[a] = vs, vz
        active = hit
    band = vertices > 0
    r = rows[band]
    d = np.hypot(end_s[band], end_z[band] - start_z[band])
    exists[r] = True
    out["z"][r] = total[band] - d
    out["d_ss"][r] = first[band]
    out["d_sr"][r] = last[band]
    out["e"][r] = np.where(vertices[band] > 1, total[band] - first[band] - last[band], 0.0)
    used[rows[~band]] = False
    return Paths(**out, exists=exists, used=used)


def lateral_sections(source: np.ndarray, receiver: np.ndarray, edges: Edges, ground=None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The obstacles in the lateral plane: edge segments in (u, v) [m] and their owners.

    The plane holds source and receiver and the horizontal normal n of the vertical plane
    (u along source → receiver, v along n); an edge is cut where the plane runs above its top
    (the plane's height at (x, y) is that of the straight source–receiver line over the plan
    projection), and dropped where it runs above it all along. With *ground* (a function
    (x, y) → ground height [m]) an edge is also dropped where the plane runs below the ground
    at both its ends: the lateral path cannot go round it through the hillside.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Segments (k, 2, 2) [m] and the obstacle of each (k,).
    """
    pd = receiver[:2] - source[:2]
    dz = receiver[2] - source[2]
    n2 = float(pd @ pd)
    d = float(np.sqrt(n2 + dz * dz))
    normal = np.array([-pd[1], pd[0]]) / np.sqrt(n2)
    p0, p1 = edges.p0, edges.p1
    h0 = edges.t0 - (source[2] + ((p0 - source[:2]) @ pd) / n2 * dz)
    h1 = edges.t1 - (source[2] + ((p1 - source[:2]) @ pd) / n2 * dz)
    keep = (h0 >= 0) | (h1 >= 0)
    p0, p1, h0, h1 = p0[keep], p1[keep], h0[keep], h1[keep]
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where((h0 >= 0) != (h1 >= 0), h0 / (h0 - h1), 0.0)
    x = p0 + f[:, None] * (p1 - p0)
    a = np.where((h0 >= 0)[:, None], p0, x)
    b = np.where((h1 >= 0)[:, None], p1, x)

    owner = edges.owner[keep]
    if ground is not None and len(a):
        def plane(xy):
            return source[2] + ((xy - source[:2]) @ pd) / n2 * dz

        below = ((plane(a) < ground(a[:, 0], a[:, 1]) - _TOL)
                 & (plane(b) < ground(b[:, 0], b[:, 1]) - _TOL))
        a, b, owner = a[~below], b[~below], owner[~below]

    def uv(xy):
        w = xy - source[:2]
        return np.stack([(w @ pd) * d / n2, w @ normal], axis=-1)

    return np.stack([uv(a), uv(b)], axis=1), owner


def lateral_paths_many(source: np.ndarray, receiver: np.ndarray, edges: Edges,
                       blocking: np.ndarray, ground=None) -> tuple[Paths, Paths, np.ndarray]:
    """The paths around the vertical edges of n source–receiver pairs at once, left and right,
    where no other obstacle joins the band (:func:`lateral_paths` for one pair).

    Parameters
    ----------
    source, receiver : numpy.ndarray
        (n, 3) absolute [m].
    edges : Edges
    blocking : numpy.ndarray
        (n, obstacles) bool: the obstacles that block each pair's path over the top.
    ground : callable, optional
        (x, y) → ground height [m] (as :func:`lateral_sections`).

    Returns
    -------
    (Paths, Paths, numpy.ndarray)
        The left (v > 0) and right paths around the blocking obstacles, and (n,) bool the pairs
        where another obstacle's segment lies within the band's reach on either side: there it
        may join the band, and :func:`lateral_paths` gives the paths.
    """
    n = len(source)
    pd = receiver[:, :2] - source[:, :2]
    dz = receiver[:, 2] - source[:, 2]
    n2 = np.einsum("ij,ij->i", pd, pd)
    d = np.sqrt(n2 + dz * dz)
    ok = (np.sqrt(n2) >= _TOL) & blocking.any(axis=1)
    n2 = np.where(ok, n2, 1.0)
    normal = np.stack([-pd[:, 1], pd[:, 0]], axis=-1) / np.sqrt(n2)[:, None]
    zs = source[:, 2]

    def plane(xy):  # the lateral plane's height at points (n, m, 2)
        return zs[:, None] + np.einsum("nmk,nk->nm", xy - source[:, None, :2], pd) / n2[
            :, None] * dz[:, None]

    p0 = np.broadcast_to(edges.p0[None], (n, edges.p0.shape[0], 2))
    p1 = np.broadcast_to(edges.p1[None], p0.shape)
    h0 = edges.t0[None] - plane(p0)
    h1 = edges.t1[None] - plane(p1)
    keep = ((h0 >= 0) | (h1 >= 0)) & ok[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where((h0 >= 0) != (h1 >= 0), h0 / (h0 - h1), 0.0)
    x = p0 + f[..., None] * (p1 - p0)
    a = np.where((h0 >= 0)[..., None], p0, x)
    b = np.where((h1 >= 0)[..., None], p1, x)
    if ground is not None and edges.p0.shape[0]:
        keep &= ~((plane(a) < ground(a[..., 0], a[..., 1]) - _TOL)
                  & (plane(b) < ground(b[..., 0], b[..., 1]) - _TOL))

    def uv(xy):
        w = xy - source[:, None, :2]
        return (np.einsum("nmk,nk->nm", w, pd) * (d / n2)[:, None],
                np.einsum("nmk,nk->nm", w, normal))

    (ua, va), (ub, vb) = uv(a), uv(b)
    member = blocking[:, edges.owner] & keep
    others = keep & ~member
    owner = np.where(member, edges.owner[None, :], -1)
    u_pts = np.concatenate([ua, ub], axis=1)
    owner_pts = np.concatenate([owner, owner], axis=1)
    zero = np.zeros(n)
    out, fallback = [], np.zeros(n, bool)
    for sign in (1.0, -1.0):
        v_pts = sign * np.concatenate([va, vb], axis=1)
        paths = top_paths(np.where(ok, d, 0.0), zero, zero, u_pts, v_pts, owner_pts,
                          edges.count)
        # the band reaches v up to its highest point (always a vertex of the upper hull)
        candidate = (owner_pts >= 0) & (u_pts > _TOL) & (u_pts < d[:, None] - _TOL) & (
            v_pts > _TOL)
        reach = np.max(np.where(candidate, v_pts, 0.0), axis=1)
        sa, sb = sign * va, sign * vb
        near = others & (np.maximum(ua, ub) > 0) & (np.minimum(ua, ub) < d[:, None]) & (
            np.maximum(sa, sb) > 0) & (np.minimum(sa, sb) < reach[:, None])
        fallback |= paths.exists & near.any(axis=1)
        out.append(paths)
    return out[0], out[1], fallback


def _crossings(hull: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Which segments (k, 2, 2) the polyline *hull* (m, 2) properly crosses, shape (k,)."""
    a, b = hull[:-1, None, :], hull[1:, None, :]
    c, d = segs[None, :, 0, :], segs[None, :, 1, :]
    o1, o2 = _cross(a, b, c), _cross(a, b, d)
    o3, o4 = _cross(c, d, a), _cross(c, d, b)
    return ((o1 * o2 < -_TOL) & (o3 * o4 < -_TOL)).any(axis=0)


def lateral_paths(source: np.ndarray, receiver: np.ndarray, edges: Edges,
                  blocking: np.ndarray, ground=None) -> list[Path | None]:
    """The paths around the vertical edges, left and right (ISO/TR 17534-3, clause 5).

    Parameters
    ----------
    source, receiver : numpy.ndarray
        (x, y, z) absolute [m].
    edges : Edges
        Every barrier's and building's edges.
    blocking : numpy.ndarray
        The obstacles that block the path over the top (the band starts around these; an
        obstacle it would cut through joins, and the band is pulled again).
    ground : callable, optional
        (x, y) → ground height [m]: edges where the lateral plane runs underground are no
        support (see :func:`lateral_sections`).

    Returns
    -------
    list of (Path or None)
        Left (v > 0) and right; None where the side holds no support point.
    """
    d = float(np.linalg.norm(receiver - source))
    if np.hypot(*(receiver[:2] - source[:2])) < _TOL or not len(blocking):
        return [None, None]
    segs, owner = lateral_sections(source, receiver, edges, ground)
    out: list[Path | None] = []
    for sign in (1.0, -1.0):
        s = segs * np.array([1.0, sign])
        member = np.zeros(edges.count, bool)
        member[blocking] = True
        hull = None
        for _ in range(edges.count + 1):
            pts = s[member[owner]].reshape(-1, 2)
            pts = pts[(pts[:, 0] > _TOL) & (pts[:, 0] < d - _TOL) & (pts[:, 1] > _TOL)]
            if not len(pts):
                hull = None
                break
            pts = pts[np.argsort(pts[:, 0], kind="stable")]
            hull = upper_hull(np.vstack([[0.0, 0.0], pts]), np.array([d, 0.0]))
            others = ~member[owner]
            if not others.any():
                break
            lo, hi = hull.min(axis=0), hull.max(axis=0)
            near = others & (s[..., 0].max(axis=1) > lo[0]) & (s[..., 0].min(axis=1) < hi[0]) \
                & (s[..., 1].max(axis=1) > lo[1]) & (s[..., 1].min(axis=1) < hi[1])
            if not near.any():
                break
            hit = np.flatnonzero(near)[_crossings(hull, s[near])]
            if not len(hit):
                break
            member[owner[hit]] = True
        out.append(None if hull is None else _path_from_hull(hull))
    return out
