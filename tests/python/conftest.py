"""Shared fixtures of the Python module's tests (CTest label python).

Run by CTest with PYTHONPATH=<build>/python and SKYPRUNE_BINARY=<build>/skyprune; by hand:
    PYTHONPATH=build/python SKYPRUNE_BINARY=build/skyprune /usr/bin/python3 -m pytest tests/python
"""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")


def scenario_file(name):
    return str(SCENARIOS / name)


def without_wall_clock(summary):
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK_FIELDS}


@pytest.fixture
def skyprune_binary():
    path = os.environ.get("SKYPRUNE_BINARY")
    if not path or not os.path.exists(path):
        pytest.skip("SKYPRUNE_BINARY does not name the built command line")
    return path
