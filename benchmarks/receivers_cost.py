"""What receivers add to a run: the mixed hour without receivers, and with 50 of them.

Runs the bundled mixed Mount Ousley hour (``scenarios/mount_ousley_mixed.toml``) as ``hvsumo run``
processes, alternating for ``--rounds`` rounds (the machine is noisy; the medians are compared):
once with its receivers taken out, once with 50 receivers (10 receiver lines of 5 along the
climb, on both sides) instead of its 16. Prints each wall time, the part of it in the passes
and the ratio (target: 50 receivers add at most 50 %).

    python benchmarks/receivers_cost.py [--rounds 3] [--receivers 50]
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
MIXED = ROOT / "scenarios" / "mount_ousley_mixed.toml"
#: Where the bundled scenario's receivers begin (its comment before [propagation]).
RECEIVERS_MARK = "\n# Houses at typical distances"


def scenarios(tmp: Path, n_receivers: int) -> dict[str, Path]:
    """The mixed hour without receivers, and with *n_receivers* (lines of 5 offsets)."""
    text = MIXED.read_text().replace('"../networks', f'"{ROOT.as_posix()}/networks')
    bare = text[:text.index(RECEIVERS_MARK)]
    lines = "\n[propagation]\nground_factor = 0.5\n"
    for k, chainage in enumerate(np.linspace(300, 4700, n_receivers // 5)):
        lines += (f'[[receiver_lines]]\nname = "l{k}"\nchainage_m = {chainage:.0f}\n'
                  "offsets_m = [-100, -30, 15, 40, 120]\n")
    out = {"none": tmp / "none.toml", f"{n_receivers}": tmp / "receivers.toml"}
    out["none"].write_text(bare)
    out[f"{n_receivers}"].write_text(bare + lines)
    return out


def run(path: Path, out: Path) -> tuple[float, dict]:
    begin = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hvsumo.cli", "run", str(path), "--out", str(out),
                    "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - begin
    return wall, json.loads((out / "summary.json").read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--receivers", type=int, default=50)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        paths = scenarios(Path(tmp), args.receivers)
        results: dict[str, list] = {name: [] for name in paths}
        for k in range(args.rounds):
            for name, path in paths.items():
                results[name].append(run(path, Path(tmp) / f"{name}{k}"))
                print(f"round {k + 1}, {name:>4} receivers: {results[name][-1][0]:5.1f} s")
    walls = {name: float(np.median([w for w, _ in r])) for name, r in results.items()}
    passes = {name: float(np.median([s["wall_passes_s"] for _, s in r]))
              for name, r in results.items()}
    for name in paths:
        print(f"{name:>4} receivers: {walls[name]:6.1f} s (process, median), passes "
              f"{passes[name]:5.1f} s")
    with_receivers = walls[f"{args.receivers}"]
    print(f"ratio with {args.receivers} receivers / without: {with_receivers / walls['none']:.2f}"
          " (target ≤ 1.5)")


if __name__ == "__main__":
    main()
