"""SUMO road networks with slopes built from a :class:`~hvsumo.profile.GradeProfile`, and the map
from SUMO positions back to the profile's chainage.

:func:`build_network` writes plain XML (``{name}.nod.xml``, ``{name}.edg.xml``) with one node per
grade change and one edge per constant-grade segment (``seg0``, ``seg1``, … in driving order), and
runs SUMO's ``netconvert`` on it to produce ``{name}.net.xml``. :func:`network_for_profile` does
the same into a cache folder. :class:`hvsumo.sumo.layout.NetworkLayout` reads a built net back.

SUMO facts used here
--------------------
Checked by experiment with eclipse-sumo, libsumo and sumolib 1.28.0 (pinned down again in
``tests/test_network.py``):

- netconvert's ``--geometry.max-grade`` (default 10 %) only warns, but its companion
  ``--geometry.max-grade.fix`` defaults to ``true`` and may smooth z. We pass the fix off and a
  threshold of 30 % (the steepest grade a profile may hold), so Mount Ousley (8.6 %) and even
  25 % build silently with z exactly as given; :func:`build_network` checks the built net's z,
  lane counts, speeds and lane lengths afterwards.
- Lane length is the 3-D length (500 m plan at 8 % → 501.60 m), so lane positions are 3-D
  distances and chainage (plan distance) is ``start + pos · plan / lane length``.
- On a straight plan netconvert does not shorten the edges at junctions: each lane starts and
  ends exactly at its node. Each junction gets an internal edge ``:n{i}_0`` (one lane per lane)
  whose two shape points coincide, of length 0.10 m (SUMO's minimum) and plan length 0; a front
  on it maps to the node's chainage. SUMO's odometer (``getDistance``) therefore gains 0.10 m per
  junction over the 3-D road length (0.50 m over Mount Ousley's 5 junctions). A bend *at* (or
  within about a road width of) a node, by contrast, makes netconvert build a junction with a
  real shape: edges shortened, z ramped across it, and the straight-on speed cut for sharp
  angles (30°: to 7.6 m/s). So :func:`build_network` never bends the plan near a node.
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import json
import math
import subprocess
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from hvsumo.elevation import arc_length
from hvsumo.errors import InputError, SimulationError
from hvsumo.files import atomic_path
from hvsumo.profile import MAX_ABS_GRADE, GradeProfile
from hvsumo.sumo.install import sumo_binary, sumo_env, sumo_version

#: Changes whenever the built network would change for the same inputs (invalidates the cache).
BUILDER_VERSION = 1

#: Digits after the decimal point in the built net (netconvert's default 2 would round z to 1 cm,
#: a grade error of 2e-5 on a 500 m segment).
NET_PRECISION = 6

#: Half length of the straight chord that replaces a plan bend near a grade change, per lane [m]
#: (netconvert builds a junction with a real shape, shortening the edges and ramping z, wherever
#: the offset lanes bend within about a road width of a node; 2 m per lane avoided that for bends
#: up to 45° with 1, 2 and 4 lanes).
BEND_CHORD_HALF_M_PER_LANE = 2.0

_NETCONVERT_TIMEOUT_S = 600

#: Lane width of the built roads [m] (SUMO's default 3.2 m) and the median between the two
#: carriageways of a two-way road [m] (centre line to the nearest lane's edge).
LANE_WIDTH_M = 3.2
MEDIAN_M = 3.0


# ---------------------------------------------------------------------------------------------
# plan geometry


def _polyline_at(s: np.ndarray, xy: np.ndarray, at: ArrayLike) -> np.ndarray:
    at = np.asarray(at, float)
    return np.stack([np.interp(at, s, xy[:, 0]), np.interp(at, s, xy[:, 1])], axis=-1)


def _plan(profile: GradeProfile, plan_xy: ArrayLike | None, lanes: int = 2):
    """Plan geometry of the road: node x,y per breakpoint and each segment's inner shape points.

    Returns
    -------
    nodes : numpy.ndarray
        Plan x, y of each breakpoint [m], shape (n + 1, 2).
    inner : list of numpy.ndarray
        For each segment, the polyline vertices strictly inside it as rows x, y, chainage [m].
    """
    c = profile.chainage_m
    n = len(c) - 1
    if plan_xy is None:
        return np.column_stack([c, np.zeros_like(c)]), [np.empty((0, 3))] * n
    xy = np.asarray(plan_xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 2:
        raise InputError(f"plan_xy: expected an array of plan points x, y [m] of shape (k ≥ 2, 2), "
                         f"got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise InputError("plan_xy: non-finite coordinate")
    keep = np.concatenate([[True], np.hypot(*np.diff(xy, axis=0).T) > 1e-9])
    xy = xy[keep]
    s = arc_length(xy)
    length = profile.length_m
    # straighten the plan within ±d of each inner grade change that has a vertex there, so
    # netconvert sees a straight road at every node (a bend at a node makes it build a junction)
    drop = np.zeros(len(xy), bool)
    extra_s: list[float] = []
    for i in range(1, n):
        d = min(BEND_CHORD_HALF_M_PER_LANE * lanes, 0.25 * (c[i] - c[i - 1]),
                0.25 * (c[i + 1] - c[i]))
        window = (s > c[i] - d) & (s < c[i] + d)
        window[[0, -1]] = False
        if window.any():
            drop |= window
            extra_s += [c[i] - d, c[i] + d]
    if extra_s:
        s_all = np.concatenate([s[~drop], extra_s])
        order = np.argsort(s_all, kind="stable")
        xy = np.concatenate([xy[~drop], _polyline_at(s, xy, extra_s)])[order]
        s = arc_length(xy)
    if s[-1] < length - 1e-6 * max(1.0, length):
        raise InputError(f"plan_xy: the polyline is {s[-1]:.3f} m long; expected at least the "
                         f"profile's {length:.3f} m")
    # cut at the profile's end
    inside = s < length - 1e-9
    xy = np.concatenate([xy[inside], _polyline_at(s, xy, [length])])
    s = np.concatenate([s[inside], [length]])
    nodes = _polyline_at(s, xy, c)
    inner = []
    for i in range(n):
        sel = (s > c[i] + 1e-6) & (s < c[i + 1] - 1e-6)
        inner.append(np.column_stack([xy[sel], s[sel]]))
    return nodes, inner


# ---------------------------------------------------------------------------------------------
# building


def _num(value: float) -> str:
    text = f"{value:.{NET_PRECISION + 3}f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text


def _check_name(name: str) -> str:
    if (not isinstance(name, str) or not name.strip() or name != name.strip()
            or any(ch in name for ch in '/\\:*?"<>|') or name.startswith(".")):
        raise InputError(f"network name {name!r}: expected a plain file name such as "
                         "'mount_ousley' (no path separators, not starting with '.')")
    return name


def _comment_safe(text: str) -> str:
    return text.replace("--", "- -")


@dataclass(frozen=True)
class _EdgeSpec:
    id: str
    from_node: str
    to_node: str
    shape: np.ndarray  # rows x, y, z [m], from node to node
    chainage_start_m: float
    chainage_end_m: float
    grade: float

    @property
    def length_3d_m(self) -> float:
        return float(np.sqrt((np.diff(self.shape, axis=0) ** 2).sum(axis=1)).sum())


def _opposite(nodes, edges, lanes: int, lefthand: bool):
    """The opposite carriageway of a straight road along +x: nodes ``s{i}`` beside ``n{i}``
    (on the side of the oncoming traffic: −y in left-hand traffic), edges ``-seg{i}`` from
    ``s{i+1}`` to ``s{i}`` with the reversed shapes (z as the profile: the slopes negated in
    the direction of travel)."""
    offset = (-1.0 if lefthand else 1.0) * (lanes * LANE_WIDTH_M + MEDIAN_M)
    south_nodes = [(f"s{node_id[1:]}", x, y + offset, z) for node_id, x, y, z in nodes]
    south_edges = []
    for e in edges:
        shape = e.shape[::-1].copy()
        shape[:, 1] += offset
        south_edges.append(_EdgeSpec(f"-{e.id}", f"s{e.to_node[1:]}", f"s{e.from_node[1:]}",
                                     shape, e.chainage_end_m, e.chainage_start_m, -e.grade))
    return south_nodes, south_edges[::-1]


def _specs(profile: GradeProfile, plan_xy: ArrayLike | None, lanes: int):
    nodes_xy, inner = _plan(profile, plan_xy, lanes)
    z = profile.elevation_m
    nodes = [(f"n{i}", x, y, float(z[i])) for i, (x, y) in enumerate(nodes_xy)]
    edges = []
    for i, pts in enumerate(inner):
        shape = np.vstack([
            [*nodes_xy[i], z[i]],
            np.column_stack([pts[:, :2], profile.elevation_at(pts[:, 2])]),
            [*nodes_xy[i + 1], z[i + 1]],
        ])
        edges.append(_EdgeSpec(f"seg{i}", f"n{i}", f"n{i + 1}", shape,
                               float(profile.chainage_m[i]), float(profile.chainage_m[i + 1]),
                               float(profile.grades[i])))
    return nodes, edges


def _write_plain_xml(nodes, edges, nod_path: Path, edg_path: Path, lanes: int, speed: float,
                     source: str) -> None:
    note = _comment_safe(f"generated by hvsumo build-network from {Path(source).name}: "
                         f"{len(edges)} constant-grade segments")
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', f"<!-- {note} -->",
             '<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
             'xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">']
    for node_id, x, y, z in nodes:
        lines.append(f'    <node id="{node_id}" x="{_num(x)}" y="{_num(y)}" z="{_num(z)}"/>')
    lines.append("</nodes>")
    with atomic_path(nod_path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")

    lines = ['<?xml version="1.0" encoding="UTF-8"?>', f"<!-- {note} -->",
             '<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
             'xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">']
    for e in edges:
        shape = ""
        if len(e.shape) > 2:
            shape = ' shape="' + " ".join(",".join(_num(v) for v in p) for p in e.shape) + '"'
        lines.append(f'    <edge id="{e.id}" from="{e.from_node}" to="{e.to_node}" '
                     f'numLanes="{lanes}" speed="{_num(speed)}" spreadType="center"{shape}>')
        lines.append(f'        <param key="chainage_start_m" value="{_num(e.chainage_start_m)}"/>')
        lines.append(f'        <param key="chainage_end_m" value="{_num(e.chainage_end_m)}"/>')
        lines.append(f'        <param key="grade_pct" value="{_num(100.0 * e.grade)}"/>')
        lines.append("    </edge>")
    lines.append("</edges>")
    with atomic_path(edg_path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")


def _one_line(text: str) -> str:
    return " ".join(text.split())


def run_netconvert(arguments: Sequence[str], cwd: str | Path | None = None) -> list[str]:
    """Run netconvert with *arguments*; return its warning lines (without ``Warning: ``).

    Raises
    ------
    SimulationError
        If netconvert fails, with its own error messages on one line.
    """
    command = [sumo_binary("netconvert"), *map(str, arguments)]
    try:
        done = subprocess.run(command, cwd=cwd, env=sumo_env(), capture_output=True, text=True,
                              timeout=_NETCONVERT_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        raise SimulationError(f"netconvert did not finish within {_NETCONVERT_TIMEOUT_S} s"
                              ) from None
    except OSError as exc:
        raise SimulationError(f"netconvert could not be started: {exc}") from None
    log = (done.stderr or "") + "\n" + (done.stdout or "")
    if done.returncode != 0:
        errors = [line.strip() for line in log.splitlines() if line.startswith("Error")]
        if not errors:
            errors = [line.strip() for line in log.splitlines() if line.strip()][-1:]
        detail = _one_line(" ".join(errors)) or "no message"
        raise SimulationError(f"netconvert failed (exit status {done.returncode}): {detail}")
    return [_one_line(line.partition(":")[2]) for line in log.splitlines()
            if line.startswith("Warning:")]


def _check_built(net_path: Path, edges: list[_EdgeSpec], lanes: int, speed: float) -> None:
    """Make sure netconvert kept the geometry: edges, lanes, speeds, end z and 3-D lengths."""
    from hvsumo.sumo.net_file import sumolib_net

    net = sumolib_net().readNet(str(net_path))
    built = sorted(e.getID() for e in net.getEdges(withInternal=False))
    expected = sorted(e.id for e in edges)
    if built != expected:
        raise SimulationError(f"netconvert built edges {built}; expected {expected}")
    tol = 1e-3
    for spec in edges:
        edge = net.getEdge(spec.id)
        if edge.getLaneNumber() != lanes:
            raise SimulationError(f"netconvert built {edge.getLaneNumber()} lanes on {spec.id}; "
                                  f"expected {lanes}")
        for lane in edge.getLanes():
            shape = lane.getShape3D()
            if abs(lane.getSpeed() - speed) > tol * max(1.0, speed):
                raise SimulationError(f"netconvert set speed {lane.getSpeed()} m/s on "
                                      f"{lane.getID()}; expected {speed}")
            if abs(shape[0][2] - spec.shape[0, 2]) > tol or abs(shape[-1][2] - spec.shape[-1, 2]
                                                                ) > tol:
                raise SimulationError(f"netconvert changed the elevation of {lane.getID()}: z "
                                      f"{shape[0][2]:g}…{shape[-1][2]:g} m; expected "
                                      f"{spec.shape[0, 2]:g}…{spec.shape[-1, 2]:g} m")
            if abs(lane.getLength() - spec.length_3d_m) > tol:
                raise SimulationError(f"netconvert changed the length of {lane.getID()}: "
                                      f"{lane.getLength():.4f} m; expected the 3-D length "
                                      f"{spec.length_3d_m:.4f} m")


def build_network(profile: GradeProfile, out_dir: str | Path, name: str = "network",
                  lanes: int = 2, speed_limit: float = 100 / 3.6,
                  plan_xy: ArrayLike | None = None, lefthand: bool = True,
                  two_way: bool = False) -> Path:
    """Build a SUMO network of one road whose elevation follows *profile*.

    Writes ``{name}.nod.xml`` (one node per breakpoint, z = the profile's elevation) and
    ``{name}.edg.xml`` (edges ``seg0``, ``seg1``, … one per constant-grade segment, in driving
    order, each with params ``chainage_start_m``, ``chainage_end_m`` and ``grade_pct``) into
    *out_dir*, then runs netconvert to ``{name}.net.xml`` (written to a temporary name and
    renamed, so a net that exists is complete). netconvert keeps the z as given
    (``--geometry.max-grade.fix false``) and the plain-XML coordinates
    (``--offset.disable-normalization``); the built net is checked for that.

    Parameters
    ----------
    profile : GradeProfile
        The road's elevation [m] over chainage [m].
    out_dir : str or pathlib.Path
        Folder for the three files (created if missing).
    name : str
        Base name of the files.
    lanes : int
        Lanes of the one-way road, ≥ 1.
    speed_limit : float
        Speed limit [m/s], > 0.
    plan_xy : array_like, optional
        Plan polyline x, y [m], shape (k, 2), starting at the profile's chainage 0; chainage is the
        distance along it. It must be at least as long as the profile and is cut at the profile's
        end. Within ±d = 2 m per lane of a grade change that has a vertex the polyline is
        replaced by a straight chord (a bend at or near a node makes netconvert build a junction
        that shortens the edges, ramps z and may cut the speed); this shortens the plan by
        2·d·(1 − cos(θ/2)) for a bend θ (2 lanes: 8 mm at 5°, 0.12 m at 20°). Lanes are spread
        about the polyline (``spreadType="center"``). On curves the lanes beside the centre line
        are longer or shorter than it, and SUMO spreads a lane position evenly over its lane, so
        :meth:`NetworkLayout.chainage` is off by up to ~0.4 m there (90° arc of 300 m radius,
        lanes 1.6 m either side). Default: a straight road along +x from (0, 0), so x equals
        chainage.
    lefthand : bool
        Left-hand traffic (``netconvert --lefthand``; Australia).
    two_way : bool
        Also build the opposite carriageway: edges ``-seg{i}`` in the reverse order from nodes
        ``s{i}`` beside the road (:data:`LANE_WIDTH_M` per lane plus :data:`MEDIAN_M` on the
        side of the oncoming traffic), with the same elevations, so that their slopes are the
        negated grades in their direction of travel. Straight plans only (no *plan_xy*).

    Returns
    -------
    pathlib.Path
        The ``.net.xml``.

    Raises
    ------
    InputError
        For a bad name, lane count, speed limit or plan polyline.
    SimulationError
        If netconvert fails (its message on one line) or changed the geometry.
    """
    name = _check_name(name)
    if isinstance(lanes, bool) or not isinstance(lanes, int | np.integer) or lanes < 1:
        raise InputError(f"lanes: expected a whole number ≥ 1, got {lanes!r}")
    lanes = int(lanes)
    if not (isinstance(speed_limit, int | float | np.number) and math.isfinite(speed_limit)
            and speed_limit > 0):
        raise InputError(f"speed limit: expected a finite speed > 0 m/s, got {speed_limit!r}")
    speed = float(speed_limit)
    nodes, edges = _specs(profile, plan_xy, lanes)
    if two_way:
        if plan_xy is not None:
            raise InputError("two_way: the opposite carriageway is built for straight plans "
                             "only; expected no plan_xy")
        south_nodes, south_edges = _opposite(nodes, edges, lanes, lefthand)
        nodes, edges = nodes + south_nodes, edges + south_edges
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    nod, edg, net = (out_dir / f"{name}.{kind}.xml" for kind in ("nod", "edg", "net"))
    _write_plain_xml(nodes, edges, nod, edg, lanes, speed, profile.source)
    with atomic_path(net) as tmp:
        found = run_netconvert([
            "--node-files", nod.name, "--edge-files", edg.name, "--output-file", tmp.name,
            "--lefthand", str(bool(lefthand)).lower(),
            "--offset.disable-normalization", "true",
            "--geometry.max-grade", _num(100 * MAX_ABS_GRADE),
            "--geometry.max-grade.fix", "false",
            "--precision", str(NET_PRECISION),
            "--no-turnarounds", "true",
        ], cwd=out_dir)
        try:
            _check_built(tmp, edges, lanes, speed)
        except SimulationError as exc:
            if plan_xy is None:
                raise
            raise SimulationError(f"{exc} (a sharp plan bend close to a grade change? smooth "
                                  "plan_xy there)") from None
        # the net's header comment records the options; name the final file, not the temporary
        text = tmp.read_text()
        tmp.write_text(text.replace(f'"{tmp.name}"', f'"{net.name}"', 1))
    for message in dict.fromkeys(found):
        warnings.warn(f"netconvert ({net.name}): {message}", RuntimeWarning, stacklevel=2)
    return net


def _cache_key(profile_bytes: bytes, options: Mapping[str, object]) -> str:
    canonical = {
        key: (np.asarray(value, float).tolist() if key == "plan_xy" and value is not None
              else value)
        for key, value in options.items()
    }
    text = json.dumps({"options": canonical, "sumo": sumo_version(),
                       "builder": BUILDER_VERSION}, sort_keys=True, default=str)
    return hashlib.sha256(profile_bytes + b"\0" + text.encode()).hexdigest()


def network_for_profile(profile_path: str | Path, cache_dir: str | Path, **options) -> Path:
    """The network of a profile CSV, built once into *cache_dir* and reused afterwards.

    The folder ``{cache_dir}/{name}-{key}`` is keyed by a SHA-256 of the profile file's bytes,
    the build options (defaults filled in) and the SUMO and builder versions, so any change gives
    a new folder; a finished ``.net.xml`` there is returned without running netconvert.

    Parameters
    ----------
    profile_path : str or pathlib.Path
        Profile CSV (see :meth:`GradeProfile.from_csv`).
    cache_dir : str or pathlib.Path
        Cache root (created if missing).
    **options
        Keyword arguments of :func:`build_network` (``name``, ``lanes``, ``speed_limit``
        [m/s], ``plan_xy``, ``lefthand``, ``two_way``).

    Returns
    -------
    pathlib.Path
        The ``.net.xml``.

    Raises
    ------
    InputError
        For an unreadable profile or a bad option.
    SimulationError
        If netconvert fails.
    """
    parameters = inspect.signature(build_network).parameters
    unknown = [key for key in options if key not in parameters or key in ("profile", "out_dir")]
    if unknown:
        raise InputError(f"network option {unknown[0]!r}: expected one of "
                         f"{', '.join(list(parameters)[2:])}")
    filled = {key: options.get(key, p.default) for key, p in list(parameters.items())[2:]}
    profile_path = Path(profile_path)
    profile = GradeProfile.from_csv(profile_path)  # validates (InputError) before hashing
    key = _cache_key(profile_path.read_bytes(), filled)
    folder = Path(cache_dir) / f"{_check_name(filled['name'])}-{key[:16]}"
    net = folder / f"{filled['name']}.net.xml"
    if net.is_file():
        return net
    return build_network(profile, folder, **filled)


# ---------------------------------------------------------------------------------------------
# CLI


def read_plan_xy(path: str | Path) -> np.ndarray:
    """Read a plan polyline CSV with columns ``x_m,y_m`` (``#`` lines are comments).

    Returns
    -------
    numpy.ndarray
        Plan points [m], shape (k, 2).

    Raises
    ------
    InputError
        Naming the file and line for a missing file, wrong header or non-numeric value.
    """
    import csv

    path = Path(path)
    if not path.is_file():
        raise InputError("plan file not found; expected a CSV of x_m,y_m", str(path))
    points, header = [], None
    with path.open(newline="") as f:
        for lineno, row in enumerate(csv.reader(f), start=1):
            cells = [cell.strip() for cell in row]
            if not any(cells) or cells[0].startswith("#"):
                continue
            if header is None:
                header = cells
                if cells != ["x_m", "y_m"]:
                    raise InputError(f"line {lineno}: header {','.join(cells)!r}; expected "
                                     "'x_m,y_m'", str(path))
                continue
            try:
                if len(cells) != 2:
                    raise ValueError
                x, y = float(cells[0]), float(cells[1])
            except ValueError:
                raise InputError(f"line {lineno}: {','.join(cells)!r}; expected two numbers "
                                 "x_m,y_m", str(path)) from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise InputError(f"line {lineno}: non-finite value", str(path))
            points.append((x, y))
    if len(points) < 2:
        raise InputError(f"{len(points)} plan points; expected at least 2", str(path))
    return np.array(points)


def default_name(profile_path: str | Path) -> str:
    """Network name for a profile file: its stem, or its folder's name for ``profile.csv``."""
    path = Path(profile_path)
    if path.stem.lower() == "profile" and path.resolve().parent.name:
        return path.resolve().parent.name
    return path.stem


def add_build_network_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``build-network`` command's arguments to *parser* (units as on the command line)."""
    parser.add_argument("profile", help="grade profile CSV (start_m,end_m,grade_pct or "
                                        "chainage_m,elevation_m)")
    parser.add_argument("--out", default=".", help="output folder (default: .)")
    parser.add_argument("--name", default=None,
                        help="base name of the .nod/.edg/.net.xml files (default: the profile "
                             "file's stem, or its folder's name for profile.csv)")
    parser.add_argument("--lanes", type=int, default=2, help="lanes (default: 2)")
    parser.add_argument("--speed-limit-kmh", type=float, default=100.0,
                        help="speed limit [km/h] (default: 100)")
    parser.add_argument("--plan-xy", default=None,
                        help="CSV x_m,y_m of the road's plan polyline (default: straight along x)")
    parser.add_argument("--two-way", action="store_true",
                        help="also build the opposite carriageway (edges -seg0 …, the slopes "
                             "negated in its direction of travel)")
    parser.add_argument("--righthand", action="store_true",
                        help="right-hand traffic (default: left-hand, as in Australia)")
    return parser


def build_network_command(args: argparse.Namespace) -> int:
    """Run ``build-network``: build the net from ``args`` and print its path. Returns 0.

    Raises
    ------
    InputError
        For a bad profile, plan file or option.
    SimulationError
        If netconvert fails.
    """
    if not (math.isfinite(args.speed_limit_kmh) and args.speed_limit_kmh > 0):
        raise InputError(f"--speed-limit-kmh: expected a speed > 0 km/h, got "
                         f"{args.speed_limit_kmh:g}")
    profile = GradeProfile.from_csv(args.profile)
    plan = read_plan_xy(args.plan_xy) if args.plan_xy else None
    net = build_network(profile, args.out, name=args.name or default_name(args.profile),
                        lanes=args.lanes, speed_limit=args.speed_limit_kmh / 3.6, plan_xy=plan,
                        lefthand=not args.righthand, two_way=args.two_way)
    print(net)
    return 0


__all__ = [
    "add_build_network_arguments",
    "build_network",
    "build_network_command",
    "default_name",
    "network_for_profile",
    "read_plan_xy",
    "run_netconvert",
]

