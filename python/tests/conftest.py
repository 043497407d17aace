"""Shared fixtures: the command line built from this checkout, to compare bits with."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def helictl_bin() -> Path:
    """The `helictl` binary of this checkout (HELICTL_BIN, or built with cargo)."""
    given = os.environ.get("HELICTL_BIN")
    if given:
        return Path(given)
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--bin", "helictl"], cwd=REPO, check=True
    )
    return REPO / "target" / "release" / "helictl"
