"""The thesis scenarios recorded in bags/ (handles + PaperMesh; crumpling and tearing) are regression
fixtures: their handle stream replayed through the simulation node again gives
the same sheet — bit for bit run to run, and within tolerance of the stored
mesh (same singular-point count and topology every frame, vertices within
1 mm). Tolerance, not identity, against the stored file: it was made on
another machine of this kind, and floating-point sums may differ in the last
bits across CPUs."""
from __future__ import annotations

import numpy as np
import pytest
from paper_msgs.msg import PaperMesh
from rclpy.serialization import deserialize_message

from conftest import REPO
from paper_ros.io.bag import BagReader
from paper_ros.ros.topics import MESH
from paper_ros.ros.sessions import resimulate, same_messages

SCENARIOS = ["first_sharp_feature", "cylinder_bend", "cylinder_second_bend", "singular_unload", "twisted_strip",
             "newspaper", "free_play", "progressive_crumple", "tear_equidistant", "tear_unequal", "tear_junction",
             "two_hand_tear", "slide_and_pinch", "near_wall", "shake"]
TOLERANCE_M = 1e-3


def meshes(bag):
    return [deserialize_message(m.data, PaperMesh) for m in BagReader(bag).messages([MESH])]


@pytest.mark.parametrize("name", SCENARIOS)
def test_replayed_handles_reproduce_the_stored_sheet(tmp_path, name):
    stored = REPO / "bags" / f"{name}.mcap"
    fresh = tmp_path / f"{name}.mcap"
    frames = resimulate(stored, REPO / "config" / "scenarios" / f"{name}.yaml", fresh)
    old, new = meshes(stored), meshes(fresh)
    assert frames == len(old) == len(new) > 0
    worst = 0.0
    for a, b in zip(old, new):
        assert len(a.singular_vertices) == len(b.singular_vertices), f"frame {a.frame}"
        assert list(a.triangles) == list(b.triangles), f"frame {a.frame}: topology differs"
        worst = max(worst, float(np.max(np.abs(np.asarray(a.vertices) - np.asarray(b.vertices)))))
    print(f"{name}: {len(old)} frames, {len(old[-1].singular_vertices)} singular points, "
          f"largest vertex difference {worst * 1e3:.3g} mm")
    assert worst < TOLERANCE_M


def test_two_replays_are_bit_identical(tmp_path):
    stored = REPO / "bags" / "first_sharp_feature.mcap"
    scenario = REPO / "config" / "scenarios" / "first_sharp_feature.yaml"
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    resimulate(stored, scenario, a)
    resimulate(stored, scenario, b)
    assert same_messages(a, b, [MESH])
