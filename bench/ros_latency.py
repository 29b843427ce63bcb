"""Benchmark: handle message → mesh published, through real DDS (JSON last line).

A publisher sends /paper/handles at 60 Hz (a 2-handle lift of a 10 cm sheet);
the simulation node (lockstep: one step per message) publishes /paper/mesh;
a subscriber records when each mesh arrives. Latency = mesh arrival − handle
publish, all in one process on one executor (the harness), so it includes
both DDS hops and the step. Target (design.md): p99 ≤ 20 ms.

    .venv/bin/python bench/ros_latency.py [--seconds S]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

from paper_ros.ros.env import ensure_ros_environment

ensure_ros_environment()

from paper_msgs.msg import Handle, Handles, PaperMesh  # noqa: E402
from rclpy.node import Node  # noqa: E402

from paper_ros.ros.harness import Harness  # noqa: E402
from paper_ros.ros.nodes.simulation_node import SimulationNode  # noqa: E402
from paper_ros.ros.topics import HANDLES, MESH, STATE_QOS  # noqa: E402


def handles(k: int, rate: float) -> Handles:
    t = k / rate
    m = Handles(sequence=k)
    ns = round(t * 1e9)
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.header.frame_id = "world"
    z = 0.0005 + 0.03 * min(t, 1.0)
    for hid, x in (("left", 0.0), ("right", 0.1)):
        h = Handle(id=hid, pattern_u=x, pattern_v=0.0, grip=True)
        h.target.position.x, h.target.position.z = x + (0.01 if x == 0 else -0.01) * min(t, 1.0), z
        h.target.orientation.w = 1.0
        m.handles.append(h)
    return m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=60.0)
    args = ap.parse_args()
    with Harness() as h:
        sim = h.add(SimulationNode, lockstep=True)
        node = Node("latency_probe", context=h.context)
        h.executor.add_node(node)
        pub = node.create_publisher(Handles, HANDLES, STATE_QOS)
        arrivals: list[float] = []
        node.create_subscription(PaperMesh, MESH, lambda m: arrivals.append(time.perf_counter()), STATE_QOS)
        h.spin_until(lambda: pub.get_subscription_count() >= 1 and sim.mesh_pub.get_subscription_count() >= 1,
                     30, "discovery")
        n = int(args.seconds * args.rate)
        sent = []
        start = time.perf_counter()
        for k in range(n):
            due = start + k / args.rate
            while time.perf_counter() < due:
                h.spin_once(max(0.0, min(0.002, due - time.perf_counter())))
            sent.append(time.perf_counter())
            pub.publish(handles(k, args.rate))
        h.spin_until(lambda: len(arrivals) >= n, 30, "the last mesh")
    lat = (np.array(arrivals[:n]) - np.array(sent)) * 1e3
    warm = lat[30:]
    result = {"scenario": "two_handle_lift_60hz", "messages": n, "triangles": len(sim.sheet.mesh.F),
              "median_ms": round(float(np.median(warm)), 3), "p95_ms": round(float(np.percentile(warm, 95)), 3),
              "p99_ms": round(float(np.percentile(warm, 99)), 3), "max_ms": round(float(np.max(warm)), 3),
              "rejected": sum(sim.rejected.values())}
    print(f"handle -> mesh latency at {args.rate:g} Hz: median {result['median_ms']} ms, "
          f"p99 {result['p99_ms']} ms, max {result['max_ms']} ms over {n} messages")
    machine = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
               "python": platform.python_version()}
    print(json.dumps({"bench": "ros_latency", "machine": machine, "results": [result]}))


if __name__ == "__main__":
    main()
