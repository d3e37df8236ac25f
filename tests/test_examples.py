"""The bundled networks and scenarios wherever hvsumo is installed, and ``hvsumo examples``
(issue 19.1, "Installs anywhere")."""

from pathlib import Path

from hvsumo import bundled
from hvsumo.cli import main
from hvsumo.scenario import load_scenario
from hvsumo.studies.study import load_study

REPOSITORY = Path(__file__).resolve().parents[1]
#: The repository's scenarios/ folder, and the name in each file's [scenario] (or [study]) table.
BUNDLED_NAMES = {
    "fleet_study.toml": "Australian fleet on Mount Ousley",
    "mount_ousley_day.toml": "Mount Ousley northbound, 24 hours",
    "mount_ousley_interchange.toml": "Mount Ousley interchange, one hour (a .sumocfg)",
    "mount_ousley_mixed.toml": "Mount Ousley northbound, mixed traffic, one hour",
    "mount_ousley_single_truck.toml": "Mount Ousley northbound, one B-double",
    "mount_ousley_sumocfg.toml": "Mount Ousley, a SUMO scenario (.sumocfg) as it is, 06:00-06:15",
    "mount_ousley_two_way.toml": "Mount Ousley both directions, mixed traffic, one hour",
    "mount_ousley_walls.toml": "Mount Ousley northbound, mixed traffic, one hour, terrain and "
                               "two walls",
}


def test_a_source_checkout_finds_the_repository_folders():
    # issue 19.1: networks/ and scenarios/ stay at the repository's top level; the tests run from
    # a checkout, so hvsumo.bundled finds them there, and hvsumo.scenario's names are its own
    assert bundled.bundled_root() == REPOSITORY
    assert bundled.SCENARIO_DIR == REPOSITORY / "scenarios"
    assert bundled.DEFAULT_SCENARIO.is_file() and bundled.DEFAULT_PROFILE.is_file()
    assert sorted(p.name for p in bundled.SCENARIO_DIR.glob("*.toml")) == sorted(BUNDLED_NAMES)
    from hvsumo import scenario

    assert (scenario.SCENARIO_DIR, scenario.DEFAULT_SCENARIO, scenario.DEFAULT_PROFILE) == (
        bundled.SCENARIO_DIR, bundled.DEFAULT_SCENARIO, bundled.DEFAULT_PROFILE)


def test_an_installed_package_finds_its_bundled_folder(tmp_path, monkeypatch):
    # pyproject.toml maps networks/ and scenarios/ into a wheel as hvsumo/_bundled/: where that
    # folder exists (an installed wheel, here a stand-in package folder) it is the one used
    (tmp_path / "hvsumo" / "_bundled").mkdir(parents=True)
    monkeypatch.setattr(bundled, "files", lambda package: tmp_path / package)
    assert bundled.bundled_root() == tmp_path / "hvsumo" / "_bundled"


def test_examples_lists_the_bundled_scenarios(capsys):
    # issue 19.1: one line per bundled file, its name and the name its TOML gives it
    assert main(["examples"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(BUNDLED_NAMES)
    for line, (file_name, name) in zip(lines, BUNDLED_NAMES.items(), strict=True):
        assert line.startswith(file_name + " ") and name in line


def test_copied_examples_load_from_the_copy(tmp_path, capsys):
    # issue 19.1: DIR/scenarios and DIR/networks, siblings as bundled, so each scenario's
    # ../networks/... resolves inside the copy (a new folder and its parents are created)
    dest = tmp_path / "new" / "ex"
    assert main(["examples", "--copy", str(dest)]) == 0
    assert f"hvsumo run {dest}/scenarios/mount_ousley_mixed.toml" in capsys.readouterr().out
    for file_name in BUNDLED_NAMES:
        path = dest / "scenarios" / file_name
        if file_name == "fleet_study.toml":
            study = load_study(path)
            used = [study.profile, study.scenario]
        else:
            scenario = load_scenario(path)
            used = [scenario.network or scenario.profile, *scenario.user_files]
        for file in used:
            assert file.is_relative_to(dest), (file_name, file)


def test_copy_into_a_non_empty_folder_is_refused_on_one_line(tmp_path, capsys):
    # issue 19.1: a non-empty DIR is refused with the project's InputError (hvsumo.errors: one
    # line naming the folder, exit status 2) and nothing is copied
    (tmp_path / "notes.txt").write_text("mine\n")
    assert main(["examples", "--copy", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"hvsumo: error: {tmp_path}: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_copy_onto_a_file_is_refused(tmp_path, capsys):
    # the same InputError when DIR is a file (no folder can be made there)
    target = tmp_path / "ex"
    target.write_text("mine\n")
    assert main(["examples", "--copy", str(target)]) == 2
    assert "found a file" in capsys.readouterr().err


def test_the_wheel_lists_every_package_of_the_source_tree():
    # pyproject.toml lists the packages explicitly (the bundled folders are mapped in by
    # package-dir, which packages.find cannot see): every folder of hvsumo/ with an __init__.py
    # must be in that list, or the wheel would install without it
    import tomllib

    from setuptools import find_packages

    pyproject = tomllib.loads((REPOSITORY / "pyproject.toml").read_text())
    listed = pyproject["tool"]["setuptools"]["packages"]
    found = ["hvsumo", *(f"hvsumo.{p}" for p in find_packages(REPOSITORY / "hvsumo"))]
    assert sorted(p for p in listed if not p.startswith("hvsumo._bundled")) == sorted(found)
