"""What a noise map adds to a run: the bundled day with and without its receiver grid.

Runs the bundled 24 h Mount Ousley day (``scenarios/mount_ousley_day.toml``, or ``--scenario``)
as ``hvsumo run`` processes, alternating for ``--rounds`` rounds (the machine is noisy; the
medians are compared): once as it is, with its 10 m grid over the 8 % grade (about 12,000
points over flat ground at the road's height, no barriers), once with the grid taken out.
Prints each wall time and peak RSS of the process tree (sampled every 50 ms, as
``day_of_traffic.py``), the time the energy path took (``wall_noise_maps_s``), and the ratios
(target: the grid adds at most 20 % to the wall time; the peak RSS stays bounded).

Then the precompute a DEM and walls would need: ISO 9613-2 with screening and terrain
(:func:`hvsumo.propagation.path_attenuation`) timed on a sample of the grid's paths (a wall
along the road, a hill of terrain), against the flat-ground table
(:func:`hvsumo.propagation.attenuation_matrix`) on the same paths, and both extrapolated to the
grid's points × road elements × source heights. Runs do not use screened tables yet.

    python benchmarks/noise_map_cost.py [--scenario FILE] [--rounds 1] [--sample-points 20]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from day_of_traffic import run  # noqa: E402  (the run in its own process, its peak RSS)

ROOT = Path(__file__).resolve().parents[1]
DAY = ROOT / "scenarios" / "mount_ousley_day.toml"
#: Where the bundled scenarios' noise map begins (its comment before [[receiver_grids]]).
GRID_MARK = "\n# A noise map over the 8 % grade"


def scenarios(scenario: Path, tmp: Path) -> dict[str, Path]:
    """The scenario as it is and without its grid, its relative paths made absolute."""
    text = scenario.read_text().replace('"../', f'"{scenario.parent.parent.as_posix()}/')
    if GRID_MARK not in text:
        raise SystemExit(f"{scenario}: no bundled receiver grid (expected '{GRID_MARK.strip()}')")
    out = {"grid": tmp / "grid.toml", "none": tmp / "none.toml"}
    out["grid"].write_text(text)
    out["none"].write_text(text[:text.index(GRID_MARK)] + "\n")
    return out


def precompute(scenario: Path, sample_points: int) -> None:
    """The screened precompute's cost per path, against the flat table's, extrapolated."""
    from hvsumo.propagation import attenuation_matrix, path_attenuation
    from hvsumo.run.runner import _place_maps, resolve_network
    from hvsumo.scenario import load_scenario
    from hvsumo.sumo.layout import NetworkLayout
    from hvsumo.terrain import Terrain

    sc = load_scenario(scenario)
    layout = NetworkLayout.from_net(resolve_network(sc))
    plan = _place_maps(sc, layout, resolve_network(sc))
    (grid,), xyz = plan.grids, plan.element_xyz
    driven = xyz[:len(xyz) // len(layout.roads)]  # the first road's elements
    heights = (0.01, 0.30, 3.66)  # the day's: tyres, a car's engine, a truck's stack
    rng = np.random.default_rng(1)
    points = grid.xyz[rng.choice(len(grid.xyz), sample_points, replace=False)]
    h_r = grid.spec.height_m
    started = time.perf_counter()
    attenuation_matrix(driven, points, heights[0], h_r, sc.propagation.ground)
    flat_s = (time.perf_counter() - started) / (len(points) * len(driven))
    # a 4 m wall 8 m left of the road along the climb, and a hill of terrain beside it
    x0, x1 = grid.xs[0], grid.xs[-1]
    wall = np.array([[x0, 8.0, 0.0], [x1, 8.0, 0.0]])
    wall[:, 2] = layout.centre_at(layout.roads[0], wall[:, 0])[:, 2] + 4.0
    tx = np.linspace(min(x0, driven[:, 0].min()) - 100, max(x1, driven[:, 0].max()) + 100, 300)
    ty = np.linspace(grid.ys[0] - 100, grid.ys[-1] + 100, 30)
    road_z = layout.centre_at(layout.roads[0], np.clip(tx, 0, layout.length_m))[:, 2]
    # the ground 0.2 m below the road surface (a low embankment), a 10 m hill 150 m to its left
    tz = road_z[None, :] - 0.2 + 10.0 * np.exp(-((ty[:, None] - 150.0) / 60.0) ** 2)
    terrain = Terrain(tx, ty, tz)
    sources = driven.copy()
    sources[:, 2] += heights[0]
    receivers = points.copy()
    receivers[:, 2] = terrain.height(points[:, 0], points[:, 1]) + h_r
    started = time.perf_counter()
    path_attenuation(sources[None, :, :], receivers[:, None, :], ground=sc.propagation.ground,
                     barriers=[wall], terrain=terrain)
    screened_s = (time.perf_counter() - started) / (len(points) * len(driven))
    paths = len(grid.xyz) * len(driven) * len(heights)
    print(f"precompute per path ({len(points)} grid points × {len(driven)} elements): flat "
          f"ground {flat_s * 1e6:.2f} µs, with a wall and terrain {screened_s * 1e6:.1f} µs: "
          f"{screened_s / flat_s:.0f} ×")
    print(f"for the grid ({len(grid.xyz):,} points × {len(driven)} elements × {len(heights)} "
          f"source heights = {paths / 1e6:.1f} M paths): flat {paths * flat_s:.0f} s, "
          f"screened {paths * screened_s / 60:.0f} min")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DAY)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--sample-points", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        paths = scenarios(args.scenario, Path(tmp))
        results: dict[str, list] = {name: [] for name in paths}
        for k in range(args.rounds):
            for name, path in paths.items():
                wall, _, peak, _, _ = run(path, Path(tmp) / f"{name}{k}")
                summary = json.loads((Path(tmp) / f"{name}{k}" / "summary.json").read_text())
                results[name].append((wall, peak, summary.get("wall_noise_maps_s", 0.0)))
                print(f"round {k + 1}, {name:>4}: {wall:6.1f} s, peak RSS {peak:5.0f} MiB")
    med = {name: np.median(np.array(r), axis=0) for name, r in results.items()}
    for name in paths:
        print(f"{name:>4}: {med[name][0]:6.1f} s (process, median), peak RSS "
              f"{med[name][1]:5.0f} MiB, noise maps {med[name][2]:5.1f} s")
    print(f"the grid adds {100 * (med['grid'][0] / med['none'][0] - 1):.1f} % to the wall time "
          f"(ratio {med['grid'][0] / med['none'][0]:.3f}, target ≤ 1.20); peak RSS ratio "
          f"{med['grid'][1] / med['none'][1]:.3f}")
    precompute(args.scenario, args.sample_points)


if __name__ == "__main__":
    main()
