"""Benchmark: real time as the user runs it (JSON on the last line).

(a) ``main_job``: ``paper-ros demo`` as ``make demo`` runs it, a subprocess:
    ``realtime_factor`` = simulated seconds ÷ wall seconds of its simulation
    session, and ``main_job_realtime_factor`` = simulated seconds ÷ the whole
    command's wall time (re-simulation and rendering included).
(b) ``live_SCENARIO``: the simulation (timer mode, 60 Hz), audio and recorder
    nodes each in a process of its own over DDS, and the script node playing
    the scenario at wall-clock pace with wall-clock stamps. A probe node here
    counts the meshes as they arrive: ``mesh_hz`` (meshes per second while the
    script plays) and ``mesh_gap_p99_ms``; the simulation node's own
    diagnostics give the handle → mesh latency (now − the applied handle
    message's stamp when its mesh goes out): ``latency_p50_ms``,
    ``latency_p99_ms``.

Targets (design.md): realtime_factor ≥ 2; mesh_hz ≥ 59 and latency_p99_ms ≤ 33
on each live scenario.

    .venv/bin/python bench/realtime.py [--live crumple_tear free_play tear_junction] [--skip-main-job]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

from paper_ros.ros.env import ensure_ros_environment

ensure_ros_environment()

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from paper_msgs.msg import PaperMesh  # noqa: E402
from physics_step import machine  # noqa: E402

from paper_ros.ros.topics import DIAGNOSTICS, MESH, STATE_QOS  # noqa: E402
from paper_ros.runtime.paths import scenario_path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.prefix) / "bin"
LIVE = ["crumple_tear", "free_play", "tear_junction"]


def warm_up(out: Path) -> None:
    """A short demo first: every kernel of the pipeline (sheet, sound, render) compiled or
    loaded from numba's cache, so neither run below pays for compiling."""
    subprocess.run([str(BIN / "paper-ros"), "demo", "--scenario", "tear_junction", "--out", str(out)],
                   capture_output=True, text=True, check=True)


def main_job(out: Path) -> dict:
    t0 = time.perf_counter()
    r = subprocess.run([str(BIN / "paper-ros"), "demo", "--out", str(out)], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"paper-ros demo failed: {r.stderr[-2000:]}")
    m = re.search(r"(\d+) frames = ([\d.]+) s simulated in ([\d.]+) s", r.stdout)
    frames, simulated, session = int(m.group(1)), float(m.group(2)), float(m.group(3))
    return {"scenario": "main_job", "frames": frames, "simulated_s": simulated, "session_wall_s": session,
            "main_job_wall_s": round(wall, 2), "realtime_factor": round(simulated / session, 3),
            "main_job_realtime_factor": round(simulated / wall, 3)}


class Probe:
    """Arrival times of /paper/mesh and the simulation node's last diagnostics values."""

    def __init__(self, context):
        self.node = rclpy.create_node("realtime_probe", context=context)
        self.arrivals: list[float] = []
        self.diag: dict = {}
        self.node.create_subscription(PaperMesh, MESH, lambda m: self.arrivals.append(time.perf_counter()),
                                      STATE_QOS)
        self.node.create_subscription(DiagnosticArray, DIAGNOSTICS, self._on_diag, STATE_QOS)

    def _on_diag(self, msg) -> None:
        for s in msg.status:
            if s.name == "paper_ros: simulation":
                self.diag = {kv.key: kv.value for kv in s.values}


def _node(name: str, *params: str) -> list[str]:
    return [str(BIN / "paper-ros"), "node", name, "--ros-args", *sum((["-p", p] for p in params), [])]


def live(name: str, workdir: Path, domain: int) -> dict:
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    path = str(scenario_path(name))
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for cmd in (
        _node("simulation", f"scenario:={path}", "rate:=60.0"),
        _node("audio"),
        [str(BIN / "paper-ros"), "record", "-o", str(workdir / f"live_{name}.mcap")],
    )]
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = Probe(context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(probe.node)
    try:
        deadline = time.perf_counter() + 60.0          # the simulation node compiles or loads its kernels first
        while probe.node.count_publishers(MESH) == 0 and time.perf_counter() < deadline:
            executor.spin_once(timeout_sec=0.1)
        while len(probe.arrivals) < 10 and time.perf_counter() < deadline:     # it steps (timer mode)
            executor.spin_once(timeout_sec=0.1)
        script = subprocess.Popen(_node("script", f"scenario:={path}", "stamp_origin:=clock",
                                        "wait_for_subscribers:=2"), env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t_start = time.perf_counter()
        while script.poll() is None:
            executor.spin_once(timeout_sec=0.05)
        t_end = time.perf_counter()
        settle = time.perf_counter() + 1.5              # the diagnostics of the last second
        while time.perf_counter() < settle:
            executor.spin_once(timeout_sec=0.05)
    finally:
        for p in procs:
            p.send_signal(signal.SIGINT)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        executor.shutdown()
        probe.node.destroy_node()
        rclpy.shutdown(context=context)
    during = np.array([t for t in probe.arrivals if t_start <= t <= t_end])
    gaps = np.diff(during) * 1e3
    d = probe.diag
    return {"scenario": f"live_{name}", "played_s": round(t_end - t_start, 2), "meshes": int(len(during)),
            "mesh_hz": round(float((len(during) - 1) / (during[-1] - during[0])), 2) if len(during) > 1 else 0.0,
            "mesh_gap_p99_ms": round(float(np.percentile(gaps, 99)), 2) if len(gaps) else None,
            "mesh_gap_max_ms": round(float(gaps.max()), 2) if len(gaps) else None,
            "latency_p50_ms": float(d["handle_age_ms/p50"]) if "handle_age_ms/p50" in d else None,
            "latency_p99_ms": float(d["handle_age_ms/p99"]) if "handle_age_ms/p99" in d else None,
            "skipped_handles": int(d.get("skipped", 0)), "steps_failed": int(d.get("steps_failed", 0))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--live", nargs="*", default=LIVE, help="scenarios of the live session (default: %(default)s)")
    ap.add_argument("--skip-main-job", action="store_true")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        warm_up(Path(tmp) / "warm")
        if not args.skip_main_job:
            results.append(main_job(Path(tmp) / "demo"))
            print(results[-1], flush=True)
        base = 150 + os.getpid() % 70                    # a domain of our own per live run
        for k, name in enumerate(args.live):
            results.append(live(name, Path(tmp), base + k))
            print(results[-1], flush=True)
    print(json.dumps({"bench": "realtime", "machine": machine(-1), "results": results}))


if __name__ == "__main__":
    main()
