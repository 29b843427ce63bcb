"""Full ROS 2 message definitions, as rosbag2 stores them in MCAP schemas.

The ``ros2msg`` schema of a channel is the type's own ``.msg`` text followed
by every type it depends on, each after a separator line of exactly 80 ``=``
and a ``MSG: pkg/Name`` line (no ``/msg/``; rerun cannot decode it otherwise).
The ``.msg`` files come from each package's share directory (ament index).
"""
from __future__ import annotations

import os
import re
import struct
from functools import lru_cache
from pathlib import Path

SEPARATOR = "=" * 80

_PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
}


class MessageDefinitionError(LookupError):
    """A message type's .msg file cannot be found or parsed."""


def split_type(type_name: str) -> tuple[str, str]:
    """'pkg/msg/Name' or 'pkg/Name' → ('pkg', 'Name')."""
    parts = type_name.strip().split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise MessageDefinitionError(f"not a message type name: {type_name!r} (expected pkg/msg/Name)")


def _share_dirs() -> list[Path]:
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return [Path(p) / "share" for p in prefixes]


@lru_cache(maxsize=None)
def msg_text(pkg: str, name: str) -> str:
    """Text of share/<pkg>/msg/<name>.msg in the first prefix that has it."""
    for share in _share_dirs():
        path = share / pkg / "msg" / f"{name}.msg"
        if path.is_file():
            return path.read_text()
    raise MessageDefinitionError(
        f"no {pkg}/msg/{name}.msg under AMENT_PREFIX_PATH="
        f"{os.environ.get('AMENT_PREFIX_PATH', '')!r}")


def field_types(pkg: str, text: str) -> list[tuple[str, str]]:
    """Non-primitive field types of a .msg text, as (pkg, Name), in order."""
    out: list[tuple[str, str]] = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if len(words) < 2 or "=" in words[1] or (len(words) > 2 and words[2].startswith("=")):
            continue  # constant definition
        base = re.sub(r"\[.*\]$", "", words[0])
        base = re.sub(r"<=\d+$", "", base)
        if base in _PRIMITIVES:
            continue
        if base == "Header":
            out.append(("std_msgs", "Header"))
        elif "/" in base:
            out.append(split_type(base))
        else:
            out.append((pkg, base))
    return out


@lru_cache(maxsize=None)
def full_definition(type_name: str) -> str:
    """The concatenated ros2msg definition of 'pkg/msg/Name' and its dependencies."""
    pkg, name = split_type(type_name)
    root = msg_text(pkg, name)
    parts = [root.rstrip("\n")]
    seen = {(pkg, name)}
    stack = list(reversed(field_types(pkg, root)))
    while stack:  # depth-first, each dependency once, in first-use order
        dep = stack.pop()
        if dep in seen:
            continue
        seen.add(dep)
        text = msg_text(*dep)
        parts.append(f"{SEPARATOR}\nMSG: {dep[0]}/{dep[1]}\n{text.rstrip(chr(10))}")
        stack.extend(reversed(field_types(dep[0], text)))
    return "\n".join(parts) + "\n"


def starts_with_header(type_name: str) -> bool:
    """True when the type's first field is a std_msgs/Header (its stamp is then
    the first 8 bytes of the CDR payload)."""
    pkg, name = split_type(type_name)
    for raw in msg_text(pkg, name).splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        if len(words) >= 2 and "=" in " ".join(words[1:3]):
            continue  # a constant comes before any field
        return words[0] in ("std_msgs/Header", "Header")
    return False


def header_stamp_ns(cdr: bytes) -> int | None:
    """builtin_interfaces/Time of a leading Header in a CDR payload, in ns.

    The payload starts with a 4-byte encapsulation header (byte 1: 0 big-,
    1 little-endian) followed by int32 sec and uint32 nanosec.
    """
    if len(cdr) < 12:
        return None
    order = "<" if cdr[1] & 1 else ">"
    sec, nanosec = struct.unpack_from(order + "iI", cdr, 4)
    return sec * 1_000_000_000 + nanosec
