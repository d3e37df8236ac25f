"""Shared fixtures: the bundled Mount Ousley profile and the paper's B-double."""

from pathlib import Path

import pytest

from hvsumo import GradeProfile, preset

ROOT = Path(__file__).resolve().parents[1]
MOUNT_OUSLEY_PROFILE = ROOT / "networks" / "mount_ousley" / "profile.csv"


@pytest.fixture(scope="session")
def mount_ousley() -> GradeProfile:
    return GradeProfile.from_csv(MOUNT_OUSLEY_PROFILE)


@pytest.fixture(scope="session")
def bdouble():
    """The paper's 6.4 kW/t 9-axle B-double."""
    return preset("b-double-9")


#: Where the bundled mixed hour's and day's noise map begins in their files.
GRID_TABLE = "\n# A noise map over the 8 % grade"


@pytest.fixture(scope="session")
def without_grid():
    """A bundled scenario's text without its noise map (``[[receiver_grids]]``, the file's last
    table): the tests of its traffic do not pay for the map, tests/test_noise_maps.py tests
    the maps."""
    def cut(text: str) -> str:
        assert GRID_TABLE in text
        return text[:text.index(GRID_TABLE)] + "\n"
    return cut
