"""Benchmark: recording and reading bags through real DDS (JSON on the last line).

Scenarios: a /paper/handles stream (2 handles) and PaperMesh messages the size
of a ~150- and a ~1700-triangle sheet, each published in lockstep through the
recorder; then the bag read back with BagReader. Figures: messages per second,
per-message round trip (publish → recorded) median and p95, bytes per message.

    .venv/bin/python bench/bag_io.py
"""
from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

from paper_ros.ros.env import ensure_ros_environment

ensure_ros_environment()

from paper_msgs.msg import Handle, Handles, PaperMesh  # noqa: E402
from rclpy.node import Node  # noqa: E402

from paper_ros.ros.harness import Harness  # noqa: E402
from paper_ros.io.bag import BagReader  # noqa: E402
from paper_ros.ros.nodes.recorder_node import RecorderNode  # noqa: E402
from paper_ros.ros.topics import HANDLES, MESH, STATE_QOS  # noqa: E402


def _mesh(n_vertices: int, n_triangles: int) -> PaperMesh:
    rng = np.random.default_rng(0)
    m = PaperMesh()
    m.vertices = rng.random(3 * n_vertices).tolist()
    m.pattern_vertices = rng.random(2 * n_vertices).tolist()
    m.triangles = rng.integers(0, n_vertices, 3 * n_triangles).astype(np.uint32).tolist()
    m.region_ids = [0] * n_triangles
    m.region_kinds = [0] * n_triangles
    m.piece_ids = [0] * n_triangles
    return m


def run(name: str, topic: str, msg, n: int, tmp: Path) -> dict:
    with Harness() as h:
        node = Node("bench_pub", context=h.context)
        h.executor.add_node(node)
        pub = node.create_publisher(type(msg), topic, STATE_QOS)
        rec = h.add(RecorderNode, output=str(tmp / f"{name}.mcap"), topics=[topic])
        h.spin_until(lambda: pub.get_subscription_count() >= 1, 10, "recorder")
        lat = []
        t0 = time.perf_counter()
        for k in range(n):
            s = time.perf_counter()
            pub.publish(msg)
            h.spin_until(lambda: rec.message_count(topic) >= k + 1, 10, "recording")
            lat.append((time.perf_counter() - s) * 1e3)
        wall = time.perf_counter() - t0
        h.remove(rec)
    path = tmp / f"{name}.mcap"
    t1 = time.perf_counter()
    count = sum(1 for _ in BagReader(path).messages())
    read = time.perf_counter() - t1
    lat = np.array(lat[10:])  # after warm-up
    return {"scenario": name, "messages": n, "record_msgs_per_s": round(n / wall, 1),
            "median_ms": round(float(np.median(lat)), 3), "p95_ms": round(float(np.percentile(lat, 95)), 3),
            "read_msgs_per_s": round(count / read, 1), "bag_bytes_per_msg": round(path.stat().st_size / n, 1)}


def main() -> None:
    handles = Handles(handles=[Handle(id="left"), Handle(id="right")])
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        results = [run("handles", HANDLES, handles, 600, tmp),
                   run("mesh_150_triangles", MESH, _mesh(95, 150), 600, tmp),
                   run("mesh_1700_triangles", MESH, _mesh(900, 1700), 300, tmp)]
    machine = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
               "python": platform.python_version()}
    for r in results:
        print(f"{r['scenario']:>22}: {r['record_msgs_per_s']:8.1f} msg/s recorded, "
              f"round trip median {r['median_ms']} ms p95 {r['p95_ms']} ms")
    print(json.dumps({"bench": "bag_io", "machine": machine, "results": results}))


if __name__ == "__main__":
    main()
