"""Peak memory against run duration: the mixed scenario over 1 h and 2 h, one process each.

Traces and point sources stream to disk, so the peak RSS should not grow with the duration.

    python benchmarks/memory_bounded.py [--hours 1 2]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MIXED = ROOT / "scenarios" / "mount_ousley_mixed.toml"
CHILD = ("import resource, sys; from hvsumo.cli import main; "
         "main(['run', sys.argv[1], '--out', sys.argv[2], '--no-progress']); "
         "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, nargs="+", default=[1.0, 2.0])
    args = parser.parse_args()
    peaks = []
    with tempfile.TemporaryDirectory() as tmp:
        for hours in args.hours:
            scenario = Path(tmp) / f"mixed_{hours:g}h.toml"
            text = MIXED.read_text().replace("duration_s = 3600", f"duration_s = {3600 * hours:g}")
            scenario.write_text(text.replace('"../networks', f'"{ROOT.as_posix()}/networks'))
            done = subprocess.run([sys.executable, "-c", CHILD, str(scenario),
                                   str(Path(tmp) / f"out{hours:g}")],
                                  capture_output=True, text=True, check=True)
            peaks.append(float(done.stdout.strip().splitlines()[-1]))
            print(f"{hours:g} h of mixed traffic: peak RSS {peaks[-1]:.0f} MiB")
    print(f"peak RSS ratio {args.hours[-1]:g} h / {args.hours[0]:g} h: {peaks[-1] / peaks[0]:.2f}")


if __name__ == "__main__":
    main()
