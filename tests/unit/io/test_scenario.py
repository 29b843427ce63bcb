"""Scenario files: validation errors name file, field and expectation; the
timeline produces the poses the keyframes define."""
from __future__ import annotations

import textwrap

import numpy as np
import pytest
import yaml

from paper_ros.io.scenario import ScenarioError, load_scenario, parse_scenario
from paper_ros.run.timeline import Timeline

BASE = {
    "sheet": {"size": [0.1, 0.08], "paper": "printer"},
    "rate": 10,
    "handles": [
        {"id": "a", "pattern_point": [0.0, 0.0],
         "keyframes": [{"t": 0.0, "position": [0, 0, 0]}, {"t": 1.0, "position": [0.02, 0, 0.04]}]},
        {"id": "b", "pattern_point": [0.1, 0.08], "interpolation": "cubic",
         "keyframes": [{"t": 0.5, "position": [0.1, 0.08, 0]}, {"t": 1.0, "position": [0.1, 0.08, 0.02]},
                       {"t": 2.0, "position": [0.1, 0.08, 0.02]}],
         "events": [{"t": 1.5, "grip": False}, {"t": 1.8, "grip": True}]},
    ],
}


def _with(path: str, value):
    """BASE with one field (dotted path, list indices as ints) replaced or deleted."""
    data = yaml.safe_load(yaml.safe_dump(BASE))
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    node = data
    for k in keys[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return data


_DELETE = object()


def test_all_shipped_scenarios_load(scenarios_dir):
    files = sorted(scenarios_dir.glob("*.yaml"))
    assert files
    for f in files:
        sc = load_scenario(f)
        assert sc.frame_count >= 2 and sc.handles


def test_defaults_and_duration():
    sc = parse_scenario(BASE)
    assert sc.duration == 2.0  # last keyframe / event time
    assert sc.frame_count == 21
    assert np.allclose(sc.sheet.outline[2], [0.1, 0.08])
    assert sc.handles[0].interpolation == "linear" and sc.handles[1].interpolation == "cubic"


def test_keyframes_are_met_and_linear_midpoint():
    tl = Timeline(parse_scenario(BASE))
    a0, a1 = tl.at(0.0)[0], tl.at(1.0)[0]
    assert np.allclose(a0.position, [0, 0, 0]) and np.allclose(a1.position, [0.02, 0, 0.04])
    assert np.allclose(tl.at(0.5)[0].position, [0.01, 0, 0.02])
    assert np.allclose(tl.at(5.0)[0].position, [0.02, 0, 0.04])  # holds after the last key


def test_cubic_does_not_overshoot_a_plateau():
    tl = Timeline(parse_scenario(BASE))
    zs = [next(h for h in tl.at(t) if h.id == "b").position[2] for t in np.linspace(0.5, 2.0, 301)]
    assert max(zs) <= 0.02 + 1e-12 and min(zs) >= -1e-12


def test_handle_appears_at_first_keyframe_and_grip_events():
    tl = Timeline(parse_scenario(BASE))
    assert [h.id for h in tl.at(0.4)] == ["a"]
    assert [h.id for h in tl.at(0.5)] == ["a", "b"]
    grips = {t: next(h for h in tl.at(t) if h.id == "b").grip for t in (0.6, 1.5, 1.7, 1.8, 2.0)}
    assert grips == {0.6: True, 1.5: False, 1.7: False, 1.8: True, 2.0: True}


def test_orientation_slerp_and_rpy():
    data = _with("handles.0.keyframes", [{"t": 0.0, "position": [0, 0, 0]},
                                          {"t": 1.0, "position": [0, 0, 0], "rpy": [0.0, 0.0, 1.0]}])
    tl = Timeline(parse_scenario(data))
    q = tl.at(0.5)[0].orientation
    assert np.isclose(2 * np.arctan2(q[2], q[3]), 0.5)  # half the yaw at half time


def test_a_huge_quaternion_is_normalised_not_zeroed():
    """|q| of [0, 0, 1e200, 1e200] overflows to inf; q/|q| would be the zero quaternion."""
    data = _with("handles.0.keyframes", [{"t": 0.0, "position": [0, 0, 0], "orientation": [0, 0, 1e200, 1e200]},
                                          {"t": 1.0, "position": [0, 0, 0]}])
    q = Timeline(parse_scenario(data)).at(0.0)[0].orientation
    assert np.allclose(q, [0, 0, np.sqrt(0.5), np.sqrt(0.5)])


@pytest.mark.parametrize("path,value,field,expected", [
    ("rate", -5, "rate", "a number > 0.0"),
    ("rate", "fast", "rate", "a finite number"),
    ("sheet.paper", "papyrus", "sheet.paper", "one of"),
    ("sheet.size", [0.1], "sheet.size", "a list of 2 numbers"),
    ("sheet.colour", "red", "sheet.colour", "one of the known keys"),
    ("handles", [], "handles", "a non-empty list"),
    ("handles.0.id", "", "handles[0].id", "a non-empty string"),
    ("handles.1.id", "a", "handles[1].id", "an id not used before"),
    ("handles.0.pattern_point", [0.2, 0.0], "handles[0].pattern_point", "inside the sheet outline"),
    ("handles.0.pattern_point", _DELETE, "handles[0].pattern_point", "pattern point"),
    ("handles.0.keyframes.1.t", 0.0, "handles[0].keyframes[1].t", "greater than the previous"),
    ("handles.0.keyframes.1.position", [0, 0], "handles[0].keyframes[1].position", "a list of 3"),
    ("handles.0.keyframes.1.position", [0, float("nan"), 0], "handles[0].keyframes[1].position[1]",
     "a finite number"),
    ("handles.0.keyframes.1.position", [1e6, 0, 0], "handles[0].keyframes[1].position", "within 100 m"),
    # absurd pattern coordinates and times are refused before any geometry overflows on them
    ("handles.0.pattern_point", [1e300, 0.0], "handles[0].pattern_point", "within 10 m"),
    ("handles.0.keyframes.1.t", 1e300, "handles[0].keyframes[1].t", "<= 1000000.0"),
    ("duration", 1e300, "duration", "<= 1000000.0"),
    ("handles.0.keyframes.1.orientation", [0, 0, 0, 0], "handles[0].keyframes[1].orientation", "non-zero"),
    ("handles.0.interpolation", "spline", "handles[0].interpolation", "one of step, linear, cubic"),
    ("handles.1.events.0.grip", "no", "handles[1].events[0].grip", "true or false"),
    ("handles.1.events.1.t", 1.0, "handles[1].events[1].t", "not before the previous event"),
    ("seed", -1, "seed", "a non-negative integer"),
])
def test_malformed_fields_are_named(tmp_path, path, value, field, expected):
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_with(path, value)))
    with pytest.raises(ScenarioError) as err:
        load_scenario(f)
    assert err.value.file == str(f)
    assert err.value.field == field
    assert expected in err.value.expected
    assert str(f) in str(err.value) and field in str(err.value)


def test_invalid_yaml_names_line(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text(textwrap.dedent("""\
        rate: 60
        handles: [
          {id: a
    """))
    with pytest.raises(ScenarioError) as err:
        load_scenario(f)
    assert "line" in err.value.field and "valid YAML" in str(err.value)


def test_not_a_mapping_and_self_intersecting_outline(tmp_path):
    with pytest.raises(ScenarioError, match="expected a mapping"):
        parse_scenario(["a", "b"], source="x.yaml")
    bow = _with("sheet", {"outline": [[0, 0], [0.1, 0.1], [0.1, 0], [0, 0.1]]})
    with pytest.raises(ScenarioError, match="simple polygon"):
        parse_scenario(bow)
    far = _with("sheet", {"outline": [[0, 0], [1e300, 0], [0.1, 0.1]]})
    with pytest.raises(ScenarioError, match=r"sheet.outline\[1\].*within 10 m"):
        parse_scenario(far)


def test_clockwise_outline_is_reoriented():
    data = _with("sheet", {"outline": [[0, 0], [0, 0.1], [0.1, 0.1], [0.1, 0]]})
    from paper_ros.geometry.outline import signed_area

    assert signed_area(parse_scenario(data).sheet.outline) > 0
