"""What terrain and barriers add to a run: the mixed hour's receivers over the bundled DEM with
its two 4 m walls, and the same run over flat open ground.

Runs ``scenarios/mount_ousley_walls.toml`` (the mixed hour's traffic and receivers with
``[propagation] terrain`` and two ``[[barriers]]``) and a copy of it without the terrain and the
barriers as ``hvsumo run`` processes, alternating for ``--rounds`` rounds (the machine is noisy;
the medians are compared). Prints each wall time and the ratio (target: ≤ 1.15). The extra cost
is the receivers' tables (:func:`hvsumo.road_attenuation.road_attenuation`), built in a thread
while SUMO steps, and the walls' insertion loss by the energy path; ``--tables`` also times
building the tables alone, in this process.

    python benchmarks/screening_cost.py [--rounds 3] [--tables]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
WALLS = ROOT / "scenarios" / "mount_ousley_walls.toml"


def scenarios(tmp: Path) -> dict[str, Path]:
    """The walls scenario, and a copy without its terrain and barriers (in *tmp*)."""
    text = WALLS.read_text().replace('"../networks', f'"{ROOT.as_posix()}/networks')
    flat = text[:text.index("[[barriers]]")] + text[text.index("[[receiver_lines]]"):]
    flat = "\n".join(line for line in flat.splitlines() if not line.startswith("terrain ="))
    (tmp / "flat.toml").write_text(flat)
    return {"flat, no walls": tmp / "flat.toml", "DEM and 2 walls": WALLS}


def run(path: Path, out: Path) -> tuple[float, dict]:
    begin = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hvsumo.cli", "run", str(path), "--out", str(out),
                    "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - begin
    return wall, json.loads((out / "summary.json").read_text())


def tables_alone(paths: dict[str, Path]) -> dict[str, float]:
    """The receivers' tables of each scenario built in this process [s]."""
    from hvsumo.run.runner import _receiver_pass, resolve_network, vehicle_types
    from hvsumo.scenario import load_scenario
    from hvsumo.sumo.layout import NetworkLayout

    out = {}
    for name, path in paths.items():
        scenario = load_scenario(path)
        net = resolve_network(scenario)
        layout = NetworkLayout.from_net(net)
        begin = time.perf_counter()
        receivers = _receiver_pass(scenario, vehicle_types(scenario), layout, net,
                                   scenario.receivers)
        receivers.build_tables()
        out[name] = time.perf_counter() - begin
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--tables", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        paths = scenarios(Path(tmp))
        results: dict[str, list] = {name: [] for name in paths}
        for k in range(args.rounds):
            for j, (name, path) in enumerate(paths.items()):
                results[name].append(run(path, Path(tmp) / f"{j}_{k}"))
                print(f"round {k + 1}, {name}: {results[name][-1][0]:5.1f} s")
        walls = {name: float(np.median([w for w, _ in r])) for name, r in results.items()}
        for name in paths:
            print(f"{name}: {walls[name]:6.1f} s (process, median of {args.rounds})")
        flat, screened = walls.values()
        print(f"ratio DEM and 2 walls / flat, no walls: {screened / flat:.2f} (target ≤ 1.15)")
        if args.tables:
            for name, seconds in tables_alone(paths).items():
                print(f"receivers' tables alone, {name}: {seconds:5.2f} s")


if __name__ == "__main__":
    main()
