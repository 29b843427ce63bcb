"""QoS profiles ↔ the ``offered_qos_profiles`` YAML of rosbag2 (Jazzy and later)."""
from __future__ import annotations

import yaml
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from paper_ros.ros.topics import STATE_QOS

_INFINITE = {"sec": 9223372036, "nsec": 854775807}


def _duration(d: Duration) -> dict:
    ns = d.nanoseconds
    if ns <= 0 or ns >= 9223372036854775807:
        return dict(_INFINITE)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _name(policy) -> str:
    return policy.name.lower()


def profiles_to_yaml(profiles: list[QoSProfile]) -> str:
    """YAML list of profiles as rosbag2 writes it in channel metadata."""
    out = []
    for q in profiles:
        out.append({
            "history": _name(q.history),
            "depth": int(q.depth),
            "reliability": _name(q.reliability),
            "durability": _name(q.durability),
            "deadline": _duration(q.deadline),
            "lifespan": _duration(q.lifespan),
            "liveliness": _name(q.liveliness),
            "liveliness_lease_duration": _duration(q.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(q.avoid_ros_namespace_conventions),
        })
    return yaml.safe_dump(out, sort_keys=False)


def profile_from_yaml(text: str, default: QoSProfile = STATE_QOS) -> QoSProfile:
    """The first profile of an offered_qos_profiles YAML (default when absent or unreadable)."""
    try:
        items = yaml.safe_load(text) if text else None
        q = items[0] if isinstance(items, list) and items else None
        if not isinstance(q, dict):
            return default

        def policy(enum, key, fallback):
            v = q.get(key)
            if isinstance(v, str):
                return enum[v.upper()] if v.upper() in enum.__members__ else fallback
            if isinstance(v, int):  # Humble-era integer enums
                try:
                    return enum(v)
                except ValueError:
                    return fallback
            return fallback

        history = policy(HistoryPolicy, "history", default.history)
        if history in (HistoryPolicy.SYSTEM_DEFAULT, HistoryPolicy.UNKNOWN):
            history = HistoryPolicy.KEEP_LAST
        return QoSProfile(
            history=history,
            depth=max(int(q.get("depth", default.depth) or default.depth), 1),
            reliability=policy(ReliabilityPolicy, "reliability", default.reliability),
            durability=policy(DurabilityPolicy, "durability", default.durability),
            liveliness=policy(LivelinessPolicy, "liveliness", default.liveliness),
        )
    except Exception:  # a foreign bag's odd QoS must not stop a replay
        return default
