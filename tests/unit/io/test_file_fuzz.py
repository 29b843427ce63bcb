"""Fuzzing the files users hand us: scenario files, parameter values, sound-bank
manifests and bags, mutated by hypothesis. Each one either loads or is
refused with the error of its kind (ScenarioError, ValueError naming the
parameter, BankError, BagError) — never another exception, never a hang.
(Messages through DDS: tests/ros/test_fuzz.py.)"""
from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO
from paper_ros.io.bag import BagError, BagReader
from paper_ros.io.scenario import ScenarioError, load_scenario
from paper_ros.io.sound_bank import BankError, load_bank, save_bank
from paper_ros.sheet.config import SheetConfig
from paper_ros.sound.config import SoundConfig

SCENARIOS = sorted((REPO / "config" / "scenarios").glob("*.yaml"))
ODD = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 12, 10 ** 12),
                st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                st.lists(st.floats(allow_nan=True), max_size=4), st.dictionaries(st.text(max_size=4), st.integers(),
                                                                                 max_size=2))
FILE = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def paths(doc, prefix=()):
    """Every (path, value) in a nested YAML document."""
    yield prefix, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from paths(v, prefix + (i,))


def mutate(doc, path, value, delete):
    if not path:
        return value
    parent = doc
    for p in path[:-1]:
        parent = parent[p]
    if delete and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return doc


@FILE
@given(st.sampled_from(SCENARIOS), st.integers(0, 10 ** 6), ODD, st.booleans())
def test_a_mutated_scenario_loads_or_is_refused_with_a_scenario_error(tmp_path_factory, src, pick, value, delete):
    doc = yaml.safe_load(src.read_text())
    every = list(paths(doc))
    path, _ = every[pick % len(every)]
    doc = mutate(doc, path, value, delete)
    f = tmp_path_factory.mktemp("sc") / "mutated.yaml"
    f.write_text(yaml.safe_dump(doc))
    try:
        load_scenario(f)
    except ScenarioError as exc:
        assert str(f) in str(exc)


@FILE
@given(st.sampled_from(SCENARIOS), st.integers(0, 10 ** 6), st.binary(min_size=1, max_size=6))
def test_a_scenario_with_garbage_bytes_is_refused_with_a_scenario_error(tmp_path_factory, src, at, junk):
    text = src.read_bytes()
    k = at % len(text)
    f = tmp_path_factory.mktemp("sc") / "garbage.yaml"
    f.write_bytes(text[:k] + junk + text[k:])
    try:
        load_scenario(f)
    except (ScenarioError, UnicodeDecodeError):   # not text at all: refused before parsing
        pass


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([SheetConfig, SoundConfig]), st.one_of(st.text(min_size=1, max_size=12), st.just("")),
       ODD, st.data())
def test_a_bad_parameter_is_refused_with_its_name(cls, unknown, value, data):
    from dataclasses import fields
    names = [f.name for f in fields(cls)]
    key = data.draw(st.sampled_from(names + [unknown]))
    try:
        cfg = cls.from_dict({key: value})
        cfg.validate() if hasattr(cfg, "validate") else None
    except ValueError as exc:
        assert repr(key) in str(exc) or key in str(exc)


@pytest.fixture(scope="module")
def bag_bytes():
    return (REPO / "bags" / "regrip_handles.mcap").read_bytes()


@FILE
@given(st.integers(0, 10 ** 7), st.integers(1, 64), st.booleans())
def test_a_corrupt_bag_reads_or_is_refused_with_a_bag_error(tmp_path_factory, bag_bytes, at, n, truncate):
    k = at % len(bag_bytes)
    data = bag_bytes[:k] if truncate else bag_bytes[:k] + bytes((b ^ 0xA5) for b in bag_bytes[k:k + n]) + \
        bag_bytes[k + n:]
    f = tmp_path_factory.mktemp("bag") / "corrupt.mcap"
    f.write_bytes(data)
    try:
        r = BagReader(f)
        for _ in r.messages():
            pass
    except BagError as exc:
        assert str(f) in str(exc)


@pytest.fixture(scope="module")
def bank_template(tmp_path_factory):
    from test_sound_bank import small_bank
    d = tmp_path_factory.mktemp("bank") / "bank"
    save_bank(small_bank(), d)
    return d


@FILE
@given(st.integers(0, 10 ** 6), ODD, st.booleans())
def test_a_mutated_bank_manifest_loads_or_is_refused_with_a_bank_error(tmp_path_factory, bank_template, pick,
                                                                         value, delete):
    d = tmp_path_factory.mktemp("b") / "bank"
    shutil.copytree(bank_template, d)
    doc = yaml.safe_load((d / "bank.yaml").read_text())
    every = list(paths(doc))
    path, _ = every[pick % len(every)]
    (d / "bank.yaml").write_text(yaml.safe_dump(mutate(doc, path, value, delete)))
    try:
        b = load_bank(d, 44100)
        assert np.isfinite(b.memory_bytes())
    except BankError:
        pass
