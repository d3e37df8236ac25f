"""hvsumo against its floor: bare SUMO on the same net and route file, with its Parquet FCD.

Runs the mixed Mount Ousley hour (or ``--scenario``) with ``hvsumo run`` (plugin trucks), then
the ``sumo`` executable alone on the network and the route file that run wrote, with the same
options and the same native Parquet FCD output; each in its own process, alternating for
``--rounds`` rounds (the machine is noisy; the medians are compared). Prints the wall
time per vehicle-step of each, the ratio of the medians (target ≤ 2.5; also the ratio of the
fastest rounds and each round's own), and where hvsumo's time goes (SUMO's stepping, the truck
control, the passes over the FCD).

    python benchmarks/sumo_floor.py [--scenario FILE | --sumocfg CFG] [--duration-s 3600]
                                    [--rounds 3]

``--sumocfg CFG`` runs the bundled scenario of that ``.sumocfg`` where there is one
(``networks/mount_ousley_interchange/interchange.sumocfg``: the interchange hour,
``scenarios/mount_ousley_interchange.toml``), else a minimal hvsumo scenario of it: the
``.sumocfg`` as it is, hvsumo driving every vehicle of vClass ``trailer`` (as ``semi-6``) and
``truck`` (as ``rigid-3``), no receivers. A bundled scenario's noise map (its
``[[receiver_grids]]``) is left out: ``benchmarks/noise_map_cost.py`` measures it.
"""

from __future__ import annotations

import argparse
import compileall
import json
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from hvsumo.run import resolve_network
from hvsumo.scenario import load_scenario
from hvsumo.sumo.fcd import fcd_options
from hvsumo.sumo.simulation import sumo_command

ROOT = Path(__file__).resolve().parents[1]
MIXED = ROOT / "scenarios" / "mount_ousley_mixed.toml"
#: Where a bundled scenario's noise map begins: left out here (its cost, one-off after the
#: passes, is benchmarks/noise_map_cost.py's).
GRID_MARK = "\n# A noise map over the 8 % grade"
MINIMAL = """[scenario]
name = "{name} (a .sumocfg, hvsumo driving its trailers and trucks)"
sumocfg = "{cfg}"

[trucks.articulated]
vclass = "trailer"
preset = "semi-6"

[trucks.rigid]
vclass = "truck"
preset = "rigid-3"
"""


def scenario_of_sumocfg(cfg: Path, tmp: Path) -> Path:
    """The bundled scenario that runs *cfg*, else a minimal one written to *tmp*."""
    cfg = cfg.resolve()
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        sumocfg = tomllib.loads(path.read_text()).get("scenario", {}).get("sumocfg")
        if sumocfg is not None and (path.parent / sumocfg).resolve() == cfg:
            return path
    path = tmp / f"{cfg.stem}_sumocfg.toml"
    path.write_text(MINIMAL.format(name=cfg.stem, cfg=cfg.as_posix()))
    return path


def one_round(scenario_path: Path, tmp: Path, k: int) -> tuple[float, dict, float, int]:
    """(hvsumo's process wall, its summary, bare SUMO's process wall, its vehicle-steps)."""
    out = tmp / f"hvsumo{k}"
    begin = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hvsumo.cli", "run", str(scenario_path), "--out",
                    str(out), "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    hvsumo_wall = time.perf_counter() - begin
    summary = json.loads((out / "summary.json").read_text())
    scenario = load_scenario(scenario_path)
    fcd = tmp / f"fcd{k}.parquet"
    command = sumo_command(scenario, resolve_network(scenario), out / "sumo" / "routes.rou.xml",
                           tmp / "sumo.log") + fcd_options(fcd)
    begin = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    sumo_wall = time.perf_counter() - begin
    table = pq.read_table(fcd, columns=["vehicle_id"])
    return hvsumo_wall, summary, sumo_wall, table.num_rows - table.column("vehicle_id").null_count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--scenario", type=Path, default=MIXED)
    which.add_argument("--sumocfg", type=Path, default=None,
                       help="a .sumocfg: its bundled scenario, else a minimal one")
    parser.add_argument("--duration-s", type=float, default=None)
    parser.add_argument("--rounds", type=int, default=3,
                        help="alternating rounds; the medians are compared")
    args = parser.parse_args()
    # hvsumo's bytecode first, as pip compiles an installed wheel's: a checkout's modules are
    # otherwise compiled again by every run where PYTHONDONTWRITEBYTECODE is set (this
    # machine's default), about 0.3 s of start-up in each of a run's processes
    compileall.compile_dir(ROOT / "hvsumo", quiet=1)
    with tempfile.TemporaryDirectory() as tmp:
        scenario_path = (args.scenario if args.sumocfg is None
                         else scenario_of_sumocfg(args.sumocfg, Path(tmp))).resolve()
        print(f"scenario: {scenario_path}")
        if args.duration_s is not None:
            text = scenario_path.read_text()
            old = next((line for line in text.splitlines() if line.startswith("duration_s")),
                       None)
            duration = f"duration_s = {args.duration_s:g}"
            text = (text.replace(old, duration) if old is not None
                    else text.replace("[scenario]\n", f"[scenario]\n{duration}\n", 1))
            scenario_path = Path(tmp) / scenario_path.name
            scenario_path.write_text(text.replace('"../networks', f'"{ROOT.as_posix()}/networks'))
        text = scenario_path.read_text()
        if GRID_MARK in text:  # the noise map's one-off cost: benchmarks/noise_map_cost.py
            scenario_path = Path(tmp) / f"nogrid_{scenario_path.name}"
            scenario_path.write_text(text[:text.index(GRID_MARK)].replace(
                '"../networks', f'"{ROOT.as_posix()}/networks'))
        rounds = [one_round(scenario_path, Path(tmp), k) for k in range(args.rounds)]
    for k, (hv, _, bare, _) in enumerate(rounds):
        print(f"round {k + 1}: hvsumo {hv:5.1f} s, bare sumo {bare:5.1f} s")
    hvsumo_wall = float(np.median([r[0] for r in rounds]))
    sumo_wall = float(np.median([r[2] for r in rounds]))
    summary, sumo_rows = rounds[0][1], rounds[0][3]
    rows = summary["trace_rows"]
    per_hvsumo, per_sumo = hvsumo_wall / rows, sumo_wall / sumo_rows
    print(f"hvsumo run: {hvsumo_wall:6.1f} s (process, median), {rows:9d} vehicle-steps, "
          f"{1e6 * per_hvsumo:5.1f} µs per vehicle-step")
    print(f"bare sumo:  {sumo_wall:6.1f} s (process, median), {sumo_rows:9d} vehicle-steps, "
          f"{1e6 * per_sumo:5.1f} µs per vehicle-step (SUMO drives the trucks: fewer steps)")
    print(f"ratio per vehicle-step: {per_hvsumo / per_sumo:.2f} (target ≤ 2.5); per run: "
          f"{hvsumo_wall / sumo_wall:.2f}")
    fastest = min(r[0] for r in rounds) / rows / (min(r[2] for r in rounds) / sumo_rows)
    print(f"ratio of the fastest rounds (the least disturbed by the machine's other load): "
          f"{fastest:.2f}")
    paired = [hv / rows / (bare / bare_rows) for hv, _, bare, bare_rows in rounds]
    print(f"each round's ratio per vehicle-step (hvsumo and bare SUMO run one after the other): "
          f"{', '.join(f'{r:.2f}' for r in paired)}; median {np.median(paired):.2f}")
    run_wall = float(np.median([r[1]["wall_s"] for r in rounds]))
    print(f"without hvsumo's fixed costs (Python start-up, network, figures: they do not grow "
          f"with the traffic), SUMO start to the end of the passes: {run_wall:.1f} s, "
          f"{1e6 * run_wall / rows:.1f} µs per vehicle-step, "
          f"ratio {run_wall / rows / per_sumo:.2f}")
    stepping = float(np.median([r[1]["wall_sumo_s"] + r[1]["wall_control_s"] for r in rounds]))
    print(f"of which SUMO's stepping with the truck control alone (the child process, median): "
          f"{stepping:.1f} s, {1e6 * stepping / rows:.1f} µs per vehicle-step, ratio "
          f"{stepping / rows / per_sumo:.2f}: what the passes and outputs may add within the "
          f"target is {2.5 - stepping / rows / per_sumo:.2f}")
    rest = rounds[0][0] - summary["wall_s"]
    print(f"hvsumo's time (round 1): SUMO stepping {summary['wall_sumo_s']:.1f} s, truck control "
          f"{summary['wall_control_s']:.1f} s, passes {summary['wall_passes_s']:.1f} s, "
          f"start-up, network and outputs (figures) {rest:.1f} s")


if __name__ == "__main__":
    main()
