"""Scenario files: a sheet, its handles and their keyframed motion (YAML).

Format (all lengths in metres, times in seconds, angles in radians)::

    name: two_corner_lift          # optional, default: the file's stem
    description: free text         # optional
    seed: 0                        # optional, the run's random seed
    sheet:
      size: [0.10, 0.10]           # rectangle [0, w] x [0, h] ...
      # outline: [[u, v], ...]     # ... or any simple polygon (not both)
      paper: printer               # a preset of paper_ros.material
      params: {sigma: 0.01}        # optional sheet core parameters (SheetConfig fields)
      creases:                     # optional pre-set creases (Fig. 2.26 row 4)
        - {from: [0.05, 0.0], to: [0.05, 0.1], angle: 0.6}
    rate: 60                       # Hz of the handle stream
    duration: 3.0                  # optional, default: last key time
    interpolation: linear          # step | linear | cubic (monotone, no overshoot)
    sound: {walls: [0, 0.15, 0, 0, -1, 0]}   # optional audio-node parameters of the
                                   # session (SoundConfig synthesis fields: a wall, the listener…)
    handles:
      - id: left                   # stable, unique
        pattern_point: [0.0, 0.0]  # the sheet point it holds; inside the outline
        interpolation: cubic       # optional per-handle override
        keyframes:                 # times strictly increasing; first = appearance
          - {t: 0.0, position: [0, 0, 0]}
          - {t: 1.0, position: [0.02, 0, 0.03], rpy: [0, 0.3, 0]}
          # orientation: [x, y, z, w] instead of rpy; default identity
        events:                    # optional grip changes; grip = true by default
          - {t: 2.5, grip: false}

:func:`load_scenario` validates everything and raises :class:`ScenarioError`
naming the file, the field and what was expected. Bounds: positions within
100 m of the origin, outline, pattern and crease points within 10 m, times
and the duration at most 10⁶ s, rate at most 10 kHz.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from paper_ros.geometry import outline as outline_mod
from paper_ros.material import PRESETS
from paper_ros.sheet.config import SheetConfig
from paper_ros.sound.config import SoundConfig, synthesis_fields

INTERPOLATIONS = ("step", "linear", "cubic")


class ScenarioError(ValueError):
    """A scenario file is malformed: ``file``, ``field`` and ``expected`` say how."""

    def __init__(self, file: str, field: str, expected: str, got: Any = None):
        self.file, self.field, self.expected, self.got = file, field, expected, got
        msg = f"{file}: {field}: expected {expected}"
        if got is not None:
            msg += f", got {got!r}"
        super().__init__(msg)


@dataclass
class Keyframe:
    t: float
    position: np.ndarray          # (3,)
    orientation: np.ndarray       # (4,) unit quaternion x, y, z, w


@dataclass
class GripEvent:
    t: float
    grip: bool


@dataclass
class HandleSpec:
    id: str
    pattern_point: np.ndarray     # (2,)
    interpolation: str
    keyframes: list[Keyframe]
    events: list[GripEvent] = field(default_factory=list)


@dataclass
class SheetSpec:
    outline: np.ndarray           # (n, 2) counter-clockwise polygon
    paper: str
    params: dict = field(default_factory=dict)    # sheet core parameters (SheetConfig fields)
    creases: list = field(default_factory=list)   # [(from (2,), to (2,), angle rad), ...]


@dataclass
class Scenario:
    name: str
    description: str
    seed: int
    sheet: SheetSpec
    rate: float
    duration: float
    handles: list[HandleSpec]
    source: str = "<memory>"
    sound: dict = field(default_factory=dict)     # audio-node parameters (SoundConfig synthesis fields)

    @property
    def frame_count(self) -> int:
        """Number of handle messages the scenario produces (t = 0 included)."""
        return int(math.floor(self.duration * self.rate + 1e-9)) + 1


_TOP_KEYS = {"name", "description", "seed", "sheet", "rate", "duration", "interpolation", "handles", "sound"}
PATTERN_REACH = 10.0     # m: outline, pattern and crease points (sheet.size is at most 10 m too)
MAX_SECONDS = 1.0e6      # s: keyframe times and duration (11.6 days of frames)
_SHEET_KEYS = {"size", "outline", "paper", "params", "creases"}
_HANDLE_KEYS = {"id", "pattern_point", "interpolation", "keyframes", "events"}
_KEY_KEYS = {"t", "position", "orientation", "rpy"}
_EVENT_KEYS = {"t", "grip"}


class _Checker:
    """Small typed accessors that raise ScenarioError with the field path."""

    def __init__(self, file: str):
        self.file = file

    def fail(self, field: str, expected: str, got: Any = None) -> None:
        raise ScenarioError(self.file, field, expected, got)

    def mapping(self, value: Any, field: str, allowed: set[str]) -> dict:
        if not isinstance(value, dict):
            self.fail(field, "a mapping", value)
        unknown = sorted(set(map(str, value)) - allowed)
        if unknown:
            self.fail(f"{field}.{unknown[0]}" if field else unknown[0],
                      f"one of the known keys ({', '.join(sorted(allowed))})", "unknown key")
        return value

    def number(self, value: Any, field: str, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(field, "a finite number", value)
        v = float(value)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            self.fail(field, f"a number {'>' if lo_open else '>='} {lo}", value)
        if hi is not None and v > hi:
            self.fail(field, f"a number <= {hi}", value)
        return v

    def vector(self, value: Any, field: str, n: int) -> np.ndarray:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            self.fail(field, f"a list of {n} numbers", value)
        return np.array([self.number(x, f"{field}[{i}]") for i, x in enumerate(value)])

    def point(self, value: Any, field: str, n: int, reach: float) -> np.ndarray:
        """A vector of n numbers, each within ``reach`` of 0 (absurd coordinates are
        refused here, before any geometry overflows on them)."""
        v = self.vector(value, field, n)
        if np.max(np.abs(v)) > reach:
            self.fail(field, f"coordinates within {reach:g} m of the origin", v.tolist())
        return v

    def string(self, value: Any, field: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(field, "a non-empty string", value)
        return value

    def choice(self, value: Any, field: str, options: tuple[str, ...]) -> str:
        if value not in options:
            self.fail(field, f"one of {', '.join(options)}", value)
        return value


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file. Raises ScenarioError or FileNotFoundError."""
    path = Path(path)
    text = path.read_text()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "document"
        raise ScenarioError(str(path), where, "valid YAML", str(exc).splitlines()[0]) from None
    return parse_scenario(data, source=str(path), default_name=path.stem)


def parse_scenario(data: Any, source: str = "<memory>", default_name: str = "scenario") -> Scenario:
    """Validate an already-parsed YAML document (see module doc for the format)."""
    c = _Checker(source)
    top = c.mapping(data, "", _TOP_KEYS)
    name = c.string(top.get("name", default_name), "name")
    description = str(top.get("description", ""))
    seed = top.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        c.fail("seed", "a non-negative integer", seed)
    sheet = _parse_sheet(c, top.get("sheet", {}))
    rate = c.number(top.get("rate", 60.0), "rate", lo=0.0, hi=10000.0, lo_open=True)
    default_interp = c.choice(top.get("interpolation", "linear"), "interpolation", INTERPOLATIONS)

    raw_handles = top.get("handles")
    if not isinstance(raw_handles, list) or not raw_handles:
        c.fail("handles", "a non-empty list of handles", raw_handles)
    handles = [_parse_handle(c, h, f"handles[{i}]", default_interp, sheet) for i, h in enumerate(raw_handles)]
    seen: dict[str, int] = {}
    for i, h in enumerate(handles):
        if h.id in seen:
            c.fail(f"handles[{i}].id", f"an id not used before (handles[{seen[h.id]}] has it)", h.id)
        seen[h.id] = i

    last = max(max(k.t for k in h.keyframes) for h in handles)
    last = max([last] + [e.t for h in handles for e in h.events])
    duration = c.number(top.get("duration", last), "duration", lo=0.0, hi=MAX_SECONDS)
    return Scenario(name, description, int(seed), sheet, rate, duration, handles, source,
                    _parse_sound(c, top.get("sound", {})))


def _parse_sound(c: _Checker, raw: Any) -> dict:
    """The session's audio-node parameters: SoundConfig fields the audio node reads."""
    sound = c.mapping(raw, "sound", set(synthesis_fields()))
    try:
        SoundConfig.from_dict(dict(sound))
    except ValueError as exc:
        c.fail("sound", f"valid sound parameters ({exc})")
    return {k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in sound.items()}


def _parse_sheet(c: _Checker, raw: Any) -> SheetSpec:
    sheet = c.mapping(raw, "sheet", _SHEET_KEYS)
    if "size" in sheet and "outline" in sheet:
        c.fail("sheet", "either size or outline, not both")
    if "outline" in sheet:
        pts = sheet["outline"]
        if not isinstance(pts, list) or len(pts) < 3:
            c.fail("sheet.outline", "a list of at least 3 [u, v] points", pts)
        poly = np.array([c.point(p, f"sheet.outline[{i}]", 2, PATTERN_REACH) for i, p in enumerate(pts)])
        area = outline_mod.signed_area(poly)
        if abs(area) < 1e-12 or not outline_mod.is_simple(poly):
            c.fail("sheet.outline", "a simple polygon with non-zero area")
        if area < 0:
            poly = poly[::-1].copy()
    else:
        size = c.vector(sheet.get("size", [0.1, 0.1]), "sheet.size", 2)
        for i in range(2):
            c.number(size[i], f"sheet.size[{i}]", lo=0.0, hi=10.0, lo_open=True)
        poly = outline_mod.rectangle(size[0], size[1])
    paper = c.choice(sheet.get("paper", "printer"), "sheet.paper", tuple(sorted(PRESETS)))
    params = sheet.get("params", {})
    if not isinstance(params, dict):
        c.fail("sheet.params", "a mapping of sheet core parameters", params)
    try:
        SheetConfig.from_dict(dict(params))
    except ValueError as exc:
        c.fail("sheet.params", f"valid sheet parameters ({exc})")
    creases = []
    for i, cr in enumerate(sheet.get("creases", []) or []):
        w = f"sheet.creases[{i}]"
        m = c.mapping(cr, w, {"from", "to", "angle"})
        a = c.point(m.get("from"), f"{w}.from", 2, PATTERN_REACH)
        b = c.point(m.get("to"), f"{w}.to", 2, PATTERN_REACH)
        ang = c.number(m.get("angle", 0.5), f"{w}.angle", lo=-3.1, hi=3.1)
        for name, p in (("from", a), ("to", b)):
            if not outline_mod.contains(poly, p, tol=1e-6):
                c.fail(f"{w}.{name}", "a point on the sheet", p.tolist())
        creases.append((a, b, float(ang)))
    return SheetSpec(poly, paper, dict(params), creases)


def _parse_handle(c: _Checker, raw: Any, where: str, default_interp: str, sheet: SheetSpec) -> HandleSpec:
    h = c.mapping(raw, where, _HANDLE_KEYS)
    hid = c.string(h.get("id"), f"{where}.id")
    if "pattern_point" not in h:
        c.fail(f"{where}.pattern_point", "the [u, v] pattern point the handle holds")
    pp = c.point(h["pattern_point"], f"{where}.pattern_point", 2, PATTERN_REACH)
    if not outline_mod.contains(sheet.outline, pp, tol=1e-6):
        c.fail(f"{where}.pattern_point", "a point inside the sheet outline", pp.tolist())
    interp = c.choice(h.get("interpolation", default_interp), f"{where}.interpolation", INTERPOLATIONS)

    raw_keys = h.get("keyframes")
    if not isinstance(raw_keys, list) or not raw_keys:
        c.fail(f"{where}.keyframes", "a non-empty list of keyframes", raw_keys)
    keys: list[Keyframe] = []
    for j, rk in enumerate(raw_keys):
        kw = f"{where}.keyframes[{j}]"
        k = c.mapping(rk, kw, _KEY_KEYS)
        if "t" not in k:
            c.fail(f"{kw}.t", "a time in seconds")
        t = c.number(k["t"], f"{kw}.t", lo=0.0, hi=MAX_SECONDS)
        if keys and t <= keys[-1].t:
            c.fail(f"{kw}.t", f"a time greater than the previous keyframe's ({keys[-1].t})", t)
        if "position" not in k:
            c.fail(f"{kw}.position", "an [x, y, z] position")
        pos = c.point(k["position"], f"{kw}.position", 3, 100.0)
        keys.append(Keyframe(t, pos, _orientation(c, k, kw)))

    events: list[GripEvent] = []
    raw_events = h.get("events", [])
    if not isinstance(raw_events, list):
        c.fail(f"{where}.events", "a list of {t, grip} events", raw_events)
    for j, re_ in enumerate(raw_events):
        ew = f"{where}.events[{j}]"
        e = c.mapping(re_, ew, _EVENT_KEYS)
        t = c.number(e.get("t"), f"{ew}.t", lo=0.0)
        if events and t < events[-1].t:
            c.fail(f"{ew}.t", f"a time not before the previous event's ({events[-1].t})", t)
        g = e.get("grip")
        if not isinstance(g, bool):
            c.fail(f"{ew}.grip", "true or false", g)
        events.append(GripEvent(t, g))
    return HandleSpec(hid, pp, interp, keys, events)


def _orientation(c: _Checker, k: dict, where: str) -> np.ndarray:
    if "orientation" in k and "rpy" in k:
        c.fail(where, "either orientation or rpy, not both")
    if "orientation" in k:
        q = c.vector(k["orientation"], f"{where}.orientation", 4)
        m = float(np.max(np.abs(q)))            # scaled first: |q| of a huge q would overflow to inf
        n = float(np.linalg.norm(q / m)) * m if m > 0 else 0.0
        if n < 1e-6:
            c.fail(f"{where}.orientation", "a non-zero quaternion [x, y, z, w]", q.tolist())
        return (q / m) / (n / m)
    if "rpy" in k:
        from scipy.spatial.transform import Rotation

        rpy = c.vector(k["rpy"], f"{where}.rpy", 3)
        return Rotation.from_euler("xyz", rpy).as_quat()
    return np.array([0.0, 0.0, 0.0, 1.0])
