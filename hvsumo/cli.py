"""The ``hvsumo`` command: ``run | compare | batch | profile | presets | examples |
build-network | grades | elevate | export-noisemodelling``.

Options follow sumolib's conventions (long dashed names, units in the name: ``--v0-kmh``).
Bad input ends with one line on stderr naming the file, key and what was expected, exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from hvsumo.bundled import DEFAULT_PROFILE, bundled_scenario_names, copy_bundled
from hvsumo.errors import InputError, SimulationError


def _presets(args) -> int:
    from hvsumo.dynamics import crawl_speed
    from hvsumo.fleet import PRESETS

    print(f"{'preset':<16}{'axles':>6}{'mass t':>8}{'power kW':>10}{'kW/t':>7}"
          f"{'length m':>10}{'crawl 8% km/h':>15}")
    for name, spec in PRESETS.items():
        print(f"{name:<16}{spec.axles:>6}{spec.mass_kg / 1000:>8.1f}{spec.power_kw:>10.0f}"
              f"{spec.power_to_mass_kw_per_t:>7.2f}{spec.length_m:>10.1f}"
              f"{3.6 * float(crawl_speed(spec, 0.08)):>15.1f}")
    return 0


def _profile(args) -> int:
    from hvsumo import plots
    from hvsumo.files import check_writable, write_table
    from hvsumo.fleet import preset
    from hvsumo.profile import GradeProfile, noise_profile

    truck = preset(args.truck)
    profile = GradeProfile.from_csv(args.grade_profile)
    if not 0 <= args.v0_kmh <= 200:
        raise InputError(f"--v0-kmh: expected a speed in [0, 200] km/h, got {args.v0_kmh:g}")
    if not 0 < args.step_m <= 50:
        raise InputError(f"--step-m: expected a step in (0, 50] m, got {args.step_m:g}")
    out = Path(args.out)
    df = noise_profile(truck, profile, args.v0_kmh / 3.6, args.step_m)
    check_writable(out.parent)
    write_table(out, df)
    fig1 = plots.figure_levels_vs_speed(out.parent / "fig1_levels_vs_speed.png", truck.axles)
    fig2 = plots.figure_grade_speed(out.parent / "fig2_grade_speed.png", {truck.name: df})
    v = df.speed_kmh
    engine_first = df.chainage_m[df.rolling_dBA < df.engine_dBA]
    print(f"{truck.name} ({truck.power_to_mass_kw_per_t:.1f} kW/t) on {profile.source}: "
          f"{v.iloc[0]:.1f} → min {v.min():.1f} km/h at {df.chainage_m[v.idxmin()]:.0f} m, "
          f"{df.time_s.iloc[-1]:.0f} s over {profile.length_m:.0f} m")
    if len(engine_first):
        print(f"engine noise above rolling noise from {engine_first.iloc[0]:.0f} m")
    if df.attrs["stalled_at_m"] is not None:
        print(f"the truck stalls at {df.attrs['stalled_at_m']:.0f} m (grade beyond its "
              "gradeability)")
    print(f"wrote {out}, {fig1}, {fig2}")
    return 0


def _run(args) -> int:
    from dataclasses import replace

    from hvsumo.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    from hvsumo.run.runner import run_scenario  # after validation: it loads SUMO
    if args.bands:
        scenario = replace(scenario, output=replace(scenario.output, bands=True))
    result = run_scenario(scenario, args.out, trucks=args.trucks, gui=args.gui,
                          progress=False if args.no_progress else None,
                          step_child=None if args.gui else args.step_child)
    s = result.summary
    print(f"{scenario.name} ({s['trucks']} trucks, seed {s['seed']}): {s['simulated_s']:.0f} s "
          f"simulated in {s['wall_s']:.1f} s, {s['vehicles']['seen']} vehicles, "
          f"{s['collisions']} collisions, {s['teleports']} teleports")
    v = result.vehicles
    driven = [t for t, c in s["vehicle_types"].items() if c["driven_type"]]
    for type_id, group in v[v.vehicle_type.isin(driven)].groupby("vehicle_type"):
        print(f"  {type_id}: {len(group)} trucks, min speed {group.min_speed_kmh.min():.1f} km/h, "
              f"engine dominates {group.engine_dominated_m.mean():.0f} m of the route on average")
    if s["vehicles"]["stalled"]:
        print(f"  stalled (grade beyond gradeability): {', '.join(s['vehicles']['stalled'])}")
    print(f"outputs in {result.out_dir}/")
    return 0


def _compare(args) -> int:
    from hvsumo.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    from hvsumo.studies.compare import compare_scenario

    h = compare_scenario(scenario, args.out,
                         progress=False if args.no_progress else None).headline
    print(f"{scenario.name}: plugin trucks vs the speed-limit model (SUMO-driven trucks)")
    print(f"  heavy-vehicle rolling noise overestimated by {h['rolling_overestimate_mean_dB']:.1f}"
          f" dB per point source on average ({h['rolling_overestimate_route_dB']:.1f} dB in the "
          f"route's energetic mean), up to {h['rolling_overestimate_max_dB']:.1f} dB at "
          f"{_compare_place(h)}")
    print(f"  engine-dominated road: {h['engine_dominated_m_plugin']:.0f} m with plugin trucks, "
          f"{h['engine_dominated_m_sumo']:.0f} m with the speed-limit model "
          f"({h['engine_dominated_missed_m']:.0f} m missed)")
    print(f"  heavy vehicles' mean speed {h['heavy_mean_speed_kmh_plugin']:.1f} vs "
          f"{h['heavy_mean_speed_kmh_sumo']:.1f} km/h")
    print(f"  plugin − speed limit over the route: {h['passby_total_difference_route_dB']:+.1f} "
          f"dB per pass-by, {h['energy_difference_route_dB']:+.1f} dB in the energy emitted "
          f"per metre ({h['heavy_energy_difference_route_dB']:+.1f} dB for heavy vehicles)")
    print("  per grade: pass-by | emitted energy per metre (plugin − speed limit), heavy "
          "vehicles' speed plugin / speed limit")
    for g in h["by_grade"]:
        print(f"    {_grade_class(g)}: "
              f"{g['passby_total_difference_dB']:+5.1f} dB | {g['energy_difference_dB']:+5.1f} dB"
              f", {g['heavy_mean_speed_kmh_plugin']:.0f} / {g['heavy_mean_speed_kmh_sumo']:.0f}"
              " km/h")
    print("  heavy vehicles per grade under each emission model, per pass-by [dB(A)] / emitted "
          "energy per metre [dB re 1 pJ/m]:")
    print("    grade   " + "".join(f"{m:>30}" for m in h["models"]))
    for g in h["models_by_grade"]:
        cells = "".join(f"{g[m]['passby_dBA']:>21.1f} / {g[m]['LE_per_m_dB']:5.1f}"
                        for m in h["models"])
        grade = f"{g['grade_pct']:5.1f} %" if "grade_pct" in g else \
            f"{g['grade_from_pct']:+.0f}..{g['grade_to_pct']:+.0f} %"
        print(f"    {grade}{cells}")
    screened = [r for r in h.get("receivers", ()) if "insertion_loss_dB_plugin" in r]
    if screened:
        print("  the barriers' insertion loss at each receiver, plugin trucks / speed-limit "
              "model [dB]:")
        for r in screened:
            print(f"    {r['name']}: {r['insertion_loss_dB_plugin']:.1f} / "
                  f"{r['insertion_loss_dB_speed_limit']:.1f}")
    print(f"outputs in {args.out}/")
    return 0


def _compare_place(headline: dict) -> str:
    """Where the loudest rolling overestimate is: a chainage, or (a network that is not one
    road) a lane and a lane position."""
    if "rolling_overestimate_max_at_m" in headline:
        return f"{headline['rolling_overestimate_max_at_m']:.0f} m"
    at = headline["rolling_overestimate_max_at"]
    return f"lane {at['lane_id']} at {at['pos_m']:.0f} m" if at else "no source"


def _grade_class(g: dict) -> str:
    """A by-grade entry's label: a profile segment, or a grade class of a network."""
    if "grade_pct" in g:
        return f"{g['grade_pct']:5.1f} % ({g['start_m']:.0f}-{g['end_m']:.0f} m)"
    return (f"{g['grade_from_pct']:+5.1f} to {g['grade_to_pct']:+5.1f} % "
            f"({g['elements']} elements, {g['length_m']:.0f} m)")


def _examples(args) -> int:
    names = bundled_scenario_names()
    if args.copy is None:
        width = max(map(len, names)) + 2
        for file_name, name in names.items():
            print(f"{file_name:<{width}}{name}")
        return 0
    dest = copy_bundled(args.copy)
    print(f"copied the {len(names)} bundled scenario files into {dest / 'scenarios'}/ and their "
          f"networks into {dest / 'networks'}/; run one with: "
          f"hvsumo run {dest / 'scenarios' / 'mount_ousley_mixed.toml'}")
    return 0


def _grades_summary(grades, threshold_pct: float) -> str:
    p = grades.percentiles_pct()
    steep = grades.steeper_than(threshold_pct)
    edges = grades.segments.edge.nunique()
    where = ""
    if len(grades.segments):
        row = grades.segments.iloc[int(grades.segments.grade_pct.abs().to_numpy().argmax())]
        where = f" (edge {row.edge})"
    return (f"{edges} edges, {grades.length_m / 1000:.2f} km: |grade| p50 {p[50]:.1f} %, "
            f"p90 {p[90]:.1f} %, p99 {p[99]:.1f} %, max {grades.max_pct:.1f} %{where}; "
            f"{len(steep)} edges steeper than {threshold_pct:g} %"
            + (f" ({', '.join(steep.edge[:5])}{' …' if len(steep) > 5 else ''})"
               if len(steep) else ""))


def _grade_threshold(value: float) -> float:
    import math

    if not (math.isfinite(value) and 0 < value <= 100):
        raise InputError(f"--max-grade-pct: expected a grade in (0, 100] %, got {value:g}")
    return value


def _grades(args) -> int:
    from hvsumo.files import check_writable, write_table
    from hvsumo.plots.grades import figure_network_grades
    from hvsumo.sumo.elevation import network_grades

    threshold = _grade_threshold(args.max_grade_pct)
    net = Path(args.net)
    grades = network_grades(net)
    out = Path(args.out) if args.out else net.resolve().parent
    check_writable(out)
    if not grades.has_z:
        print(f"hvsumo: warning: {net.name} has no elevation (z = 0 everywhere): all grades "
              "are 0", file=sys.stderr)
    table = write_table(out / "grades.csv", grades.segments, {"network": str(net)})
    figure = figure_network_grades(grades.segments, out / "grades.png",
                                   threshold_pct=threshold,
                                   percentiles_pct=grades.percentiles_pct(), title=net.name,
                                   metadata={"network": str(net)})
    print(f"{net.name}: {_grades_summary(grades, threshold)}; wrote {table}, {figure}")
    return 0


def _elevate(args) -> int:
    from hvsumo.sumo.elevation import elevate_network

    threshold = _grade_threshold(args.max_grade_pct)
    result = elevate_network(args.net, args.out, dem=args.dem, smooth_m=args.smooth_m,
                             max_grade=threshold / 100.0, spacing_m=args.spacing_m)
    for note in result.warnings:
        print(f"hvsumo: warning: {note}", file=sys.stderr)
    did = []
    if result.dem:
        did.append(f"heights from {Path(result.dem).name} at {result.points} points")
    if result.smooth_m:
        did.append(f"{result.chains} roads smoothed over {result.smooth_m:g} m, grades capped "
                   f"at {threshold:g} %")
    print(f"{result.net}: {', '.join(did)}; {_grades_summary(result.grades, threshold)}")
    return 0


def _export_noisemodelling(args) -> int:
    from hvsumo.run.noisemodelling import (
        MANIFEST_FILE,
        SOURCES_EMISSION_FILE,
        SOURCES_GEOM_FILE,
        export_noisemodelling,
    )

    out = export_noisemodelling(args.run_dir, args.out)
    manifest = json.loads((out / MANIFEST_FILE).read_text())
    where = f"EPSG:{manifest['srid']}" if manifest["srid"] else (
        "the network's projection (no EPSG code: give Import_File an inputSRID)"
        if manifest["crs_wkt"] else "network coordinates (give Import_File an inputSRID)")
    print(f"{manifest['sources']} point sources, {len(manifest['periods'])} periods "
          f"({manifest['rows']} emission rows) in {where}; wrote {out / SOURCES_GEOM_FILE}, "
          f"{out / SOURCES_EMISSION_FILE}, {out / MANIFEST_FILE}")
    return 0


def add_batch_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of ``hvsumo batch``."""
    parser.add_argument("study", help="study TOML (see hvsumo.studies.study; e.g. "
                                      "scenarios/fleet_study.toml)")
    parser.add_argument("--out", default=None,
                        help="output folder (default hvsumo-out/batch-<study file stem>)")
    parser.add_argument("--workers", type=int, default=None,
                        help="processes of the local pool (default: the number of CPUs)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask scheduler at ADDRESS (tcp://host:8786) instead "
                             "of a local process pool (needs hvsumo[dask])")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _batch(args) -> int:
    from hvsumo.studies.batch import batch_command  # here: pandas and the study, for a batch only

    return batch_command(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hvsumo", description="Heavy vehicles on grade in SUMO, and the noise they make.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("presets", help="list the truck presets with kW/t and crawl speed on 8 %%")
    p.set_defaults(func=_presets)

    p = sub.add_parser("profile", help="analytic speed and noise of one truck along a profile")
    p.add_argument("--truck", default="b-double-9", help="preset name (default b-double-9)")
    p.add_argument("--grade-profile", default=str(DEFAULT_PROFILE),
                   help="grade profile CSV (default: the bundled Mount Ousley climb)")
    p.add_argument("--v0-kmh", type=float, default=100.0, help="entry speed [km/h]")
    p.add_argument("--step-m", type=float, default=1.0, help="integration step [m]")
    p.add_argument("--out", default="hvsumo-out/profile.csv",
                   help="output CSV (figures are written beside it)")
    p.set_defaults(func=_profile)

    p = sub.add_parser("run", help="run a scenario in SUMO (default: the paper's single B-double)")
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario TOML (default: the bundled "
                        "scenarios/mount_ousley_single_truck.toml, see hvsumo examples)")
    p.add_argument("--out", default="hvsumo-out", help="output folder (default hvsumo-out)")
    p.add_argument("--trucks", choices=("plugin", "sumo"), default="plugin",
                   help="plugin: full-throttle equation of motion; sumo: SUMO's car-following "
                        "(slope ignored, the speed-limit model)")
    p.add_argument("--gui", action="store_true", help="run sumo-gui through traci")
    p.add_argument("--bands", action="store_true",
                   help="add third-octave band levels to the trace")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)

    p = sub.add_parser("compare", help="plugin trucks against SUMO-driven (speed-limit) trucks")
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario TOML (default: the bundled "
                        "scenarios/mount_ousley_single_truck.toml, see hvsumo examples)")
    p.add_argument("--out", default="hvsumo-out/compare", help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_compare)

    p = sub.add_parser("examples", help="list the bundled scenarios, or copy them (with their "
                                        "networks) into a folder to edit")
    p.add_argument("--copy", default=None, metavar="DIR",
                   help="copy the bundled scenarios and networks into DIR/scenarios and "
                        "DIR/networks (DIR new or empty)")
    p.set_defaults(func=_examples)

    from hvsumo.sumo.network import add_build_network_arguments, build_network_command

    p = sub.add_parser("batch", help="a fleet study over truck configurations (process pool "
                                     "or Dask)")
    add_batch_arguments(p)
    p.set_defaults(func=_batch)

    p = sub.add_parser("build-network", help="build a SUMO network with slopes from a profile")
    add_build_network_arguments(p)
    p.set_defaults(func=build_network_command)

    p = sub.add_parser("grades", help="the grades of any SUMO network's edges: grades.csv, "
                                      "grades.png and a summary line")
    p.add_argument("net", help="SUMO .net.xml")
    p.add_argument("--max-grade-pct", type=float, default=12.0,
                   help="list the edges steeper than this [%%] (default 12)")
    p.add_argument("--out", default=None, help="output folder (default: beside NET)")
    p.set_defaults(func=_grades)

    p = sub.add_parser("elevate", help="put a DEM's heights on a SUMO network and/or smooth its "
                                       "roads' profiles")
    p.add_argument("net", help="SUMO .net.xml")
    p.add_argument("--out", required=True, help="the new .net.xml (edge ids unchanged)")
    p.add_argument("--dem", default=None,
                   help="GeoTIFF of heights [m] (in the net's projection, or any CRS pyproj "
                        "transforms it to; for a net without projection, in its coordinates)")
    p.add_argument("--smooth-m", type=float, default=None,
                   help="smooth each road's profile with a Hann window over this length of "
                        "road [m] (e.g. 100) and cap the grades")
    p.add_argument("--max-grade-pct", type=float, default=12.0,
                   help="with --smooth-m, the grade cap [%%] (default 12)")
    p.add_argument("--spacing-m", type=float, default=None,
                   help="first add shape points so that none is farther than this from the "
                        "next [m] (e.g. 10 with a DEM; default: the net's shape points)")
    p.set_defaults(func=_elevate)

    p = sub.add_parser("export-noisemodelling",
                       help="a run's emission as NoiseModelling's point-source tables "
                            "(SOURCES_GEOM.geojson, SOURCES_EMISSION.csv)")
    p.add_argument("run_dir", metavar="RUN_DIR",
                   help="the output folder of a run (with element_emission.parquet)")
    p.add_argument("--out", required=True, help="a new or empty folder for the tables")
    p.set_defaults(func=_export_noisemodelling)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hvsumo`` console script; returns the exit status.

    ``hvsumo run`` starts SUMO's stepping process first
    (:class:`~hvsumo.sumo.stepping.StepChild`): its imports, about half a second, then overlap
    this process's (it ends unused if the run is refused before SUMO starts)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    with contextlib.ExitStack() as stack:
        step_child = None
        if argv[:1] == ["run"] and not {"--gui", "-h", "--help"} & set(argv):
            from hvsumo.sumo.stepping import StepChild

            step_child = stack.enter_context(StepChild())
        args = build_parser().parse_args(argv)
        args.step_child = step_child
        return _main(args)


def _main(args) -> int:
    try:
        return args.func(args)
    except (InputError, SimulationError) as err:
        print(f"hvsumo: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hvsumo: interrupted", file=sys.stderr)
        return 130


def console_main() -> None:
    """The ``hvsumo`` command: :func:`main`, and after ``hvsumo run`` (every output closed and
    renamed by then) an exit without Python's teardown of pandas, matplotlib and GDAL, which
    took 0.2 s of the mixed hour's 10.7 s."""
    status = main()
    if sys.argv[1:2] == ["run"]:
        from hvsumo.processes import exit_at_once

        exit_at_once(status)
    sys.exit(status)


if __name__ == "__main__":
    console_main()
