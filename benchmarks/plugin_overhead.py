"""The plugin's overhead: wall time per vehicle-step, plugin trucks over SUMO-driven trucks.

Runs the mixed Mount Ousley scenario twice per round, once with plugin trucks and once with
``--trucks sumo`` (both compute and write every vehicle's noise), each in its own process (one
libsumo simulation per process), alternating to spread the machine's noise over both. Prints the
wall time of the simulation loop per trace row (vehicle-step) and the ratio; target ≤ 1.3.

    python benchmarks/plugin_overhead.py [--duration-s 3600] [--rounds 1]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MIXED = ROOT / "scenarios" / "mount_ousley_mixed.toml"


def one_run(scenario: Path, trucks: str, out: Path) -> tuple[float, int]:
    subprocess.run([sys.executable, "-m", "hvsumo.cli", "run", str(scenario), "--out", str(out),
                    "--trucks", trucks, "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    summary = json.loads((out / "summary.json").read_text())
    return summary["wall_s"], summary["trace_rows"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=3600.0)
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scenario = Path(tmp) / "mixed.toml"
        text = MIXED.read_text().replace("duration_s = 3600", f"duration_s = {args.duration_s:g}")
        scenario.write_text(text.replace('"../networks', f'"{ROOT.as_posix()}/networks'))
        totals = {"plugin": [0.0, 0], "sumo": [0.0, 0]}
        for r in range(args.rounds):
            for trucks in ("plugin", "sumo"):
                wall, rows = one_run(scenario, trucks, Path(tmp) / f"{trucks}{r}")
                totals[trucks][0] += wall
                totals[trucks][1] += rows
                print(f"round {r + 1} {trucks:>6}: {wall:7.1f} s, {rows:9d} vehicle-steps, "
                      f"{1e6 * wall / rows:6.1f} µs per vehicle-step")
    per_row = {k: wall / rows for k, (wall, rows) in totals.items()}
    print(f"plugin / sumo wall time per vehicle-step: {per_row['plugin'] / per_row['sumo']:.2f} "
          "(target ≤ 1.3)")


if __name__ == "__main__":
    main()
