"""What a noise map adds to a run: the bundled day with and without its receiver grid.

Runs the bundled 24 h Mount Ousley day (``scenarios/mount_ousley_day.toml``, or ``--scenario``)
as ``hvsumo run`` processes, alternating for ``--rounds`` rounds (the machine is noisy; the
medians are compared): once as it is, with its 10 m grid over the 8 % grade (about 12,000
points over flat ground at the road's height, no barriers), once with the grid taken out.
Prints each wall time and peak RSS of the process tree (sampled every 50 ms, as
``day_of_traffic.py``), the time the energy path took (``wall_noise_maps_s``), and the ratios
(target: the grid adds at most 20 % to the wall time; the peak RSS stays bounded).

Then the precompute a DEM and walls need: the same grid over the bundled walls scenario's
site (``scenarios/mount_ousley_walls.toml``: its DEM and two 4 m walls;
:func:`hvsumo.road_attenuation.road_attenuation`) against flat open ground, timed on a sample
of the grid's points and extrapolated to the grid.

    python benchmarks/noise_map_cost.py [--scenario FILE] [--rounds 1] [--sample-points 40]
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
WALLS = ROOT / "scenarios" / "mount_ousley_walls.toml"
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


def precompute(scenario: Path, sample_points: int, tmp: Path) -> None:
    """The grid's attenuation over the bundled walls scenario's site (its DEM and two 4 m
    walls) against flat open ground, timed on a sample of the grid's points, extrapolated."""
    from hvsumo.run.noise_maps import point_levels
    from hvsumo.run.runner import _place_maps, resolve_network
    from hvsumo.scenario import load_scenario
    from hvsumo.sumo.layout import NetworkLayout

    text = scenario.read_text()
    walls = WALLS.read_text() + text[text.index(GRID_MARK):]
    path = tmp / "walls_grid.toml"
    path.write_text(walls.replace('"../', f'"{WALLS.parent.parent.as_posix()}/'))
    sc = load_scenario(path)
    net = resolve_network(sc)
    plan = _place_maps(sc, NetworkLayout.from_net(net), net)
    (grid,) = plan.grids
    driven = len(plan.element_xyz) // 2  # the northbound elements carry the traffic
    energy = np.zeros((4, len(plan.element_xyz), 4, 8))
    energy[:, :driven] = 1e9
    heights = np.array([0.01, 0.30, 0.30, 3.66])  # tyres, a car's engine, a truck's stack
    pick = np.random.default_rng(1).choice(len(grid.xyz), sample_points, replace=False)
    per_point = {}
    for name, site in (("flat", None), ("DEM and walls", plan.site)):
        started = time.perf_counter()
        point_levels(grid.xyz[pick], grid.spec.height_m, energy, np.full(4, 900.0),
                     plan.element_xyz, plan.element_runs, heights,
                     sc.propagation, 900.0, 0.0, site)
        per_point[name] = (time.perf_counter() - started) / sample_points
    flat, screened = per_point["flat"], per_point["DEM and walls"]
    print(f"the grid's attenuation per point ({sample_points} of {len(grid.xyz):,}, {driven} "
          f"elements, 3 source heights): flat ground {flat * 1e3:.1f} ms, over the DEM with "
          f"two walls {screened * 1e3:.1f} ms: {screened / flat:.0f} ×; for the whole grid "
          f"{flat * len(grid.xyz):.0f} s against {screened * len(grid.xyz) / 60:.1f} min")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DAY)
    parser.add_argument("--rounds", type=int, default=1, help="0: the precompute only")
    parser.add_argument("--sample-points", type=int, default=40)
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
        if args.rounds:
            med = {name: np.median(np.array(r), axis=0) for name, r in results.items()}
            for name in paths:
                print(f"{name:>4}: {med[name][0]:6.1f} s (process, median), peak RSS "
                      f"{med[name][1]:5.0f} MiB, noise maps {med[name][2]:5.1f} s")
            ratio = med["grid"][0] / med["none"][0]
            print(f"the grid adds {100 * (ratio - 1):.1f} % to the wall time (ratio "
                  f"{ratio:.3f}, target ≤ 1.20), its energy path {med['grid'][2]:.1f} s "
                  f"({100 * med['grid'][2] / med['grid'][0]:.1f} % of its run); peak RSS ratio "
                  f"{med['grid'][1] / med['none'][1]:.3f}")
        precompute(args.scenario, args.sample_points, Path(tmp))


if __name__ == "__main__":
    main()
