"""Typed parameter dataclasses from plain mappings (YAML, ROS parameters).

The cores' configs (SheetConfig, SoundConfig) are dataclasses whose defaults
fix each field's type; ``typed_from_dict`` builds one from a mapping and
names the key in every error: unknown keys, wrong types, non-finite numbers.
"""
from __future__ import annotations

import math
from dataclasses import fields
from typing import Any, TypeVar

T = TypeVar("T")


def typed_from_dict(cls: type[T], values: dict[str, Any], what: str) -> T:
    """``cls()`` with ``values`` set, each checked against its default's type.

    what: how errors name the parameters ("sheet", "sound"). Raises ValueError.
    """
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"unknown {what} parameter {unknown[0]!r}; known: {', '.join(sorted(known))}")
    cfg = cls()
    for k, v in values.items():
        default = getattr(cfg, k)
        if isinstance(default, bool):
            if not isinstance(v, bool):
                raise ValueError(f"{what} parameter {k!r}: expected true or false, got {v!r}")
        elif isinstance(default, int):
            if isinstance(v, bool) or not isinstance(v, int):
                raise ValueError(f"{what} parameter {k!r}: expected an integer, got {v!r}")
        elif isinstance(default, float):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{what} parameter {k!r}: expected a finite number, got {v!r}")
            v = float(v)
        elif isinstance(default, str):
            if not isinstance(v, str):
                raise ValueError(f"{what} parameter {k!r}: expected a string, got {v!r}")
        elif isinstance(default, (list, tuple)):
            if not isinstance(v, (list, tuple)) or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
                raise ValueError(f"{what} parameter {k!r}: expected a list of finite numbers, got {v!r}")
            v = [float(x) for x in v]
        setattr(cfg, k, v)
    return cfg
