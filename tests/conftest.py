"""Test set-up: real ROS 2 over real DDS, isolated per run.

Discovery stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST)
and each pytest run, and each of its xdist workers, picks its own
ROS_DOMAIN_ID, so parallel runs never cross-talk. Subprocesses started by
the tests inherit both.
"""
from __future__ import annotations

import hashlib
import os
import random
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.prefix) / "bin"

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


def _domain_id() -> str:
    """This process' ROS_DOMAIN_ID: the user's if set, else one drawn for the run. Under
    pytest-xdist (`make test` runs two workers) each worker offsets it by its number,
    so that the workers' nodes never see each other's topics."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")            # "gw0", "gw1", ...
    if worker is None:
        return os.environ.get("ROS_DOMAIN_ID") or str(random.SystemRandom().randint(1, 100))
    base = int(os.environ.get("ROS_DOMAIN_ID") or
               int(hashlib.sha1(os.environ["PYTEST_XDIST_TESTRUNUID"].encode()).hexdigest(), 16) % 100)
    return str(1 + (base + int(worker[2:])) % 100)            # distinct for up to 100 workers


os.environ["ROS_DOMAIN_ID"] = _domain_id()
os.environ["RERUN_STRICT"] = "1"

from paper_ros.ros.env import ensure_ros_environment  # noqa: E402

ensure_ros_environment()


@pytest.fixture
def harness():
    from paper_ros.ros.harness import Harness

    h = Harness()
    try:
        yield h
    finally:
        h.close()


@pytest.fixture
def scenarios_dir() -> Path:
    return REPO / "config" / "scenarios"


def bin_path(name: str) -> str:
    return str(VENV_BIN / name)


SLOW_FIRST = ("test_jit_cache.py", "test_cli.py", "test_colcon.py", "test_view.py")   # minutes each: a clean
# compile, the demo, colcon, the web viewer under headless Chromium


def pytest_collection_modifyitems(items):
    """The slowest files first: `make test`'s workers take whole files in collection
    order (--dist loadfile), so a slow file taken last leaves the other worker idle."""
    rank = {name: k for k, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(SLOW_FIRST)))
