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
