"""Sound events as struct-of-arrays messages (ros/conversions.py): a real session's
events survive core → SoundEvents → core, and messages whose arrays disagree are
refused with the reason."""
from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from paper_msgs.msg import SoundEvents
from rclpy.serialization import deserialize_message, serialize_message

from conftest import REPO
from paper_ros.ros.conversions import SoundMessageError, sound_events_from_msg, sound_events_to_msg
from paper_ros.run.core_run import run_scenario
from paper_ros.run.frame import FrameBuilder
from paper_ros.sound.config import SoundConfig


@pytest.fixture(scope="module")
def session_events() -> list:
    """Every frame's events of first_sharp_feature (crumpling and friction, resonators)."""
    out = []
    builder = {}

    def on_frame(k, sheet, report):
        fb = builder.setdefault("fb", FrameBuilder(sheet, SoundConfig()))
        out.append(fb.frame(report).events)
    run_scenario(REPO / "config" / "scenarios" / "first_sharp_feature.yaml", on_frame=on_frame)
    return out


def test_a_sessions_events_round_trip_through_the_message(session_events):
    total = sum(e.resonator_count for ev in session_events for e in ev)
    assert total > 100 and {e.kind for ev in session_events for e in ev} >= {0, 1}
    for k, events in enumerate(session_events):
        msg = deserialize_message(serialize_message(sound_events_to_msg(events, k, 1 / 60, Time(sec=k))), SoundEvents)
        back = sound_events_from_msg(msg)
        assert [(e.kind, e.amplitude, e.contact, e.tear_speed) for e in back] == \
            [(e.kind, e.amplitude, e.contact, e.tear_speed) for e in events]
        for a, b in zip(events, back):
            assert np.array_equal(a.position, b.position)
            assert b.resonators == [] and b.rows is not None          # rows, no object per resonator
            assert np.allclose(b.resonator_rows(), a.resonator_rows(), rtol=0, atol=1e-15)
            assert np.array_equal(b.region_ids, [r.region_id for r in a.resonators])
        again = sound_events_to_msg(back, k, 1 / 60, Time(sec=k))       # the audio side's events re-sent
        assert list(again.resonator_offsets) == list(msg.resonator_offsets)
        assert list(again.constrained) == [bool(x <= 0) for x in msg.l_c]


def _one_event() -> SoundEvents:
    return SoundEvents(frame=0, frame_dt=1 / 60, kinds=[0], amplitudes=[0.003], positions=[0.0, 0.0, 0.01],
                       contacts=[0], tear_speeds=[0.0], resonator_offsets=[0, 1], region_ids=[2], l_r=[0.05],
                       l_c=[0.1], centers=[0.0, 0.0, 0.01], normals=[0.0, 0.0, 2.0], sizes=[0.04],
                       constrained=[False])


def test_a_well_formed_message_reads_with_unit_normals():
    (e,) = sound_events_from_msg(_one_event())
    assert e.resonator_count == 1 and np.allclose(e.rows[0, 3:6], [0.0, 0.0, 1.0])
    assert sound_events_from_msg(SoundEvents(frame=1, frame_dt=1 / 60)) == []       # a silent frame


@pytest.mark.parametrize("spoil, cause", [
    (lambda m: setattr(m, "positions", [0.0, 0.0]), "shape"),
    (lambda m: setattr(m, "resonator_offsets", [0, 2]), "shape"),        # promises a resonator that is not there
    (lambda m: setattr(m, "resonator_offsets", [1, 1]), "shape"),
    (lambda m: setattr(m, "sizes", []), "shape"),
    (lambda m: setattr(m, "constrained", [False, True]), "shape"),
    (lambda m: setattr(m, "kinds", [7]), "kind"),
    (lambda m: setattr(m, "contacts", [9]), "contact"),
    (lambda m: setattr(m, "amplitudes", [float("nan")]), "event value"),
    (lambda m: setattr(m, "tear_speeds", [-1.0]), "event value"),
    (lambda m: setattr(m, "normals", [0.0, 0.0, 0.0]), "resonator value"),
    (lambda m: setattr(m, "sizes", [11.0]), "resonator value"),
    (lambda m: setattr(m, "frame_dt", 0.0), "frame_dt"),
])
def test_a_message_whose_arrays_disagree_or_hold_bad_values_is_refused(spoil, cause):
    m = _one_event()
    spoil(m)
    with pytest.raises(SoundMessageError) as err:
        sound_events_from_msg(m)
    assert err.value.cause == cause, str(err.value)
