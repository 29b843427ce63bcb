"""Stored bags in bags/ stay reproducible: today's run equals the fixture."""
from __future__ import annotations

import pytest

from conftest import REPO
from paper_ros.io.bag import BagReader
from paper_ros.ros.sessions import record_scenario, same_messages

FIXTURES = {"two_corner_lift_handles.mcap": ("two_corner_lift", 181), "regrip_handles.mcap": ("regrip", 61)}


@pytest.mark.parametrize("bag", sorted(FIXTURES))
def test_scenario_reproduces_its_fixture(tmp_path, bag):
    scenario, frames = FIXTURES[bag]
    stored = REPO / "bags" / bag
    reader = BagReader(stored)
    assert reader.topics()["/paper/handles"].message_count == frames and reader.complete
    fresh = tmp_path / bag
    record_scenario(REPO / "config" / "scenarios" / f"{scenario}.yaml", fresh)
    assert same_messages(stored, fresh)
