"""Test set-up: real ROS 2 over real DDS, isolated per run.

Discovery stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST)
and each pytest run picks its own ROS_DOMAIN_ID, so parallel runs never
cross-talk. Subprocesses started by the tests inherit both.
"""
from __future__ import annotations

import os
import random
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.prefix) / "bin"

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 100)))
os.environ["RERUN_STRICT"] = "1"

from paper_ros.ros_env import ensure_ros_environment  # noqa: E402

ensure_ros_environment()


@pytest.fixture
def harness():
    from paper_ros.harness import Harness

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
