"""Shared fixtures: the CLI to compare with, the shared recordings, a small simulated scan."""

import os
import pathlib
import shutil

import pytest

import planemap

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The planemap executable (PLANEMAP_CLI, set by CTest), or skip when it was not built."""
    path = os.environ.get("PLANEMAP_CLI") or shutil.which("planemap")
    if not path or not os.path.exists(path):
        pytest.skip("the planemap CLI is not available (set PLANEMAP_CLI)")
    return path


@pytest.fixture(scope="session")
def shared_data() -> pathlib.Path:
    """../shared/data next to the checkout; tests that need it skip when it is absent."""
    path = pathlib.Path(os.environ.get("PLANEMAP_SHARED_DATA_DIR", SOURCE_DIR.parent / "shared" / "data"))
    if not path.is_dir():
        pytest.skip(f"shared data not found at {path}")
    return path


@pytest.fixture(scope="session")
def stairs():
    """Two sweeps of the stairs by the head LIDAR at a quarter of its columns (fast)."""
    return planemap.simulate("stairs", seed=3, num_scans=2, width=541, height=120)
