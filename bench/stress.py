"""Stress: fuzzed inputs through real DDS (issue 7, first part); JSON on the last line.

For each input type (Handles → simulation node, SoundEvents → audio node):
``messages`` generated from paper_ros.ros.fuzz's catalogue of malformed and
edge-case values, sent in lockstep; ``crashes`` (exceptions out of a node),
``rejections`` by cause, ``published`` (meshes / audio chunks that went out)
and whether the node still publishes afterwards (``alive``).

Kill test: the recorder (its own process, ``paper-ros record``, flush every
0.2 s) is SIGKILLed at ``kills`` random moments of a recording; each file must
be readable (our reader and ``rerun mcap check --recover``) and hold every
message published before its last sure flush (``lost_before_flush``).

Load: a publisher process sends handle poses at ``--load-hz`` (1 kHz) for
``--load-seconds`` into a simulation node stepping at 60 Hz (timer mode, the
default sheet): messages sent / received / applied / skipped, frames, the age
of the applied pose when its mesh goes out (p50, p99; first and last
quarter, so a growing backlog shows) and the node's RSS.

Soak: ``--soak-minutes`` (10) of scripted sessions in the harness, over and
over — a crumple (first_sharp_feature), a tear (tear_equidistant), a
release and re-grip (regrip), each through script → simulation → audio →
recorder: RSS at the end of each cycle (growth from the first), and the
median step time of each scenario in the first and the last cycle.

Restart (the simulation node killed and resumed from its checkpoint) is
tested in tests/ros/test_restart.py.

    .venv/bin/python bench/stress.py [--messages N] [--kills N] [--soak-minutes M] [--only fuzz kills load soak]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine  # noqa: E402

from paper_ros.ros.env import ensure_ros_environment  # noqa: E402

ensure_ros_environment()

from paper_msgs.msg import Handles, SoundEvents  # noqa: E402

from paper_ros.ros.fuzz import Sender, handles_batch, sound_batch  # noqa: E402
from paper_ros.ros.harness import Harness  # noqa: E402
from paper_ros.ros.nodes.audio_node import AudioNode  # noqa: E402
from paper_ros.ros.nodes.simulation_node import SimulationNode  # noqa: E402
from paper_ros.ros.topics import HANDLES, SOUND_EVENTS  # noqa: E402
from paper_ros.ros.sessions import batch_domain  # noqa: E402

BATCH = 500
PROBE = 1_000_000      # sequence numbers of the kill test's "is it recording yet" probes


def _has_messages(path: Path) -> bool:
    from paper_ros.io.bag import BagReader
    try:
        return any(True for _ in BagReader(path).messages())
    except Exception:  # noqa: BLE001 — not written yet, or no chunk yet
        return False


def fuzz(kind: str, total: int) -> dict:
    crashes, sent, t0 = 0, 0, time.perf_counter()
    with Harness(domain_id=batch_domain()) as h:
        if kind == "handles":
            node = h.add(SimulationNode, lockstep=True, width=0.05, height=0.05, rho_bound=80.0, rho_int=2000.0,
                         geometric=False)
            topic, msg_type, make = HANDLES, Handles, handles_batch
        else:
            node = h.add(AudioNode, reliable=True)
            topic, msg_type, make = SOUND_EVENTS, SoundEvents, sound_batch
        send = h.add(Sender, msgs=[], topic=topic, msg_type=msg_type)
        seed = 0
        while sent < total:
            send.msgs += make(seed, min(BATCH, total - sent))
            seed += 1
            try:
                h.lockstep(send, [(node, topic)])
            except Exception as exc:  # noqa: BLE001 — counted: a crash is what this measures
                crashes += 1
                print(f"crash: {type(exc).__name__}: {exc}", file=sys.stderr)
            sent = send.k
            print(f"{kind}: {sent}/{total}", file=sys.stderr)
        published = node.published if kind == "handles" else node.chunks
        # still alive: one more good message goes through
        before = published
        if kind == "handles":
            send.msgs.append(Handles())
        else:
            last = int(node.engine._last_frame or 0)
            send.msgs += [SoundEvents(frame=last + k, frame_dt=1 / 60) for k in range(1, 4)]
        h.lockstep(send, [(node, topic)])
        after = node.published if kind == "handles" else node.chunks
        return {"scenario": f"fuzz_{kind}", "messages": sent, "crashes": crashes,
                "processed": node.processed, "rejections": dict(node.rejected), "published": published,
                "alive": bool(after > before),
                "seconds": round(time.perf_counter() - t0, 2)}


def kills(n: int, out_dir: Path, seed: int = 0) -> dict:
    import random
    import shutil
    import signal
    import subprocess
    import tempfile

    from rclpy.serialization import deserialize_message

    from paper_ros.io.bag import BagReader
    from paper_ros.ros.topics import STATE_QOS

    rnd = random.Random(seed)
    venv_bin = Path(sys.executable).parent
    tmp = Path(tempfile.mkdtemp(dir=out_dir))
    readable = rerun_ok = lost = 0
    t0 = time.perf_counter()
    import os

    domain = batch_domain()
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}          # the recorder must join our domain
    with Harness(domain_id=domain) as h:
        from rclpy.node import Node

        node = Node("stress_kill_pub", context=h.context)
        h.executor.add_node(node)
        pub = node.create_publisher(Handles, HANDLES, STATE_QOS)
        for i in range(n):
            out = tmp / f"k{i}.mcap"
            proc = subprocess.Popen([str(venv_bin / "paper-ros"), "record", "-o", str(out), "--topics", HANDLES,
                                     "--flush-interval", "0.2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    env=env)
            # Probes until the recorder has one on disk: from then on it is subscribed and flushing.
            deadline, j = time.monotonic() + 30, 0
            while time.monotonic() < deadline and not _has_messages(out):
                pub.publish(Handles(sequence=PROBE + j))
                j += 1
                h.spin_for(0.1)
            sure = rnd.randint(10, 200)
            for k in range(sure):
                pub.publish(Handles(sequence=k))
                h.spin_once(0.001)
            h.spin_for(1.2)                                   # several flush intervals: these are on disk
            extra = rnd.randint(0, 100)
            kill_at = time.monotonic() + rnd.uniform(0.0, 0.3)
            for k in range(sure, sure + extra):
                pub.publish(Handles(sequence=k))
                h.spin_once(0.001)
                if time.monotonic() >= kill_at:
                    break
            proc.send_signal(signal.SIGKILL)
            proc.wait(10)
            try:
                seqs = {deserialize_message(m.data, Handles).sequence for m in BagReader(out).messages()} - \
                    set(range(PROBE, PROBE + j))
                readable += 1
            except Exception:  # noqa: BLE001 — an unreadable file is what this counts
                seqs = set()
            lost += sum(1 for k in range(sure) if k not in seqs)
            chk = subprocess.run([str(venv_bin / "rerun"), "mcap", "check", "--recover", str(out)],
                                 capture_output=True, text=True)
            rerun_ok += chk.returncode == 0
            print(f"kill {i + 1}/{n}: {len(seqs)} messages kept, {sure} sure", file=sys.stderr)
    shutil.rmtree(tmp, ignore_errors=True)
    return {"scenario": "recorder_kill", "kills": n, "readable": readable, "rerun_check_ok": rerun_ok,
            "lost_before_flush": lost, "seconds": round(time.perf_counter() - t0, 2)}


def rss_mb() -> float:
    import os
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def publish_handles(hz: float, seconds: float) -> None:
    """Child process of load(): handle poses at ``hz`` on absolute deadlines, wall-clock stamps; prints the count."""
    import rclpy
    from rclpy.node import Node

    import numpy as np
    from builtin_interfaces.msg import Time

    from paper_ros.ros.conversions import handles_to_msg
    from paper_ros.ros.topics import STATE_QOS
    from paper_ros.sheet.handles import HandleState

    rclpy.init()
    node = Node("stress_handle_source")
    pub = node.create_publisher(Handles, HANDLES, STATE_QOS)
    t_end = time.time() + 30
    while pub.get_subscription_count() < 1 and time.time() < t_end:
        time.sleep(0.01)
    period, n, start = 1.0 / hz, 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        z = 0.002 + 0.003 * abs(((n / hz) % 2.0) - 1.0)      # 3 mm up and down every 2 s
        ns = time.time_ns()
        hs = [HandleState("a", np.zeros(2), np.array([0.0, 0.0, z])),
              HandleState("b", np.array([0.1, 0.0]), np.array([0.1, 0.0, z]))]
        pub.publish(handles_to_msg(hs, Time(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9), n))
        n += 1
        delay = start + n * period - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    print(json.dumps({"sent": n, "seconds": round(time.perf_counter() - start, 3)}), flush=True)
    node.destroy_node()
    rclpy.shutdown()


def load(hz: float, seconds: float) -> dict:
    import os
    import subprocess

    import numpy as np
    domain = batch_domain()
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    with Harness(domain_id=domain) as h:
        sim = h.add(SimulationNode, sound=False)
        rss0 = rss_mb()
        child = subprocess.Popen([sys.executable, __file__, "--publish-handles", str(hz), str(seconds)], env=env,
                                 stdout=subprocess.PIPE, text=True)
        t0 = time.perf_counter()
        while child.poll() is None and time.perf_counter() - t0 < seconds + 60:
            h.spin_for(0.05)
        h.spin_for(0.5)
        sent = json.loads(child.stdout.read().strip().splitlines()[-1])
        ages = np.asarray(sim.handle_age_ms)   # the last 1000 frames (≈ 16 s at 60 Hz)
        q = max(len(ages) // 4, 1)
        return {"scenario": "load_1khz", "hz": hz, "sent": sent["sent"], "publish_seconds": sent["seconds"],
                "sent_hz": round(sent["sent"] / sent["seconds"], 1), "received": sim.received,
                "applied": sim.processed, "skipped": sim.skipped, "frames": sim.published,
                "rejected": dict(sim.rejected),
                "handle_age_ms_p50": round(float(np.median(ages)), 2),
                "handle_age_ms_p99": round(float(np.percentile(ages, 99)), 2),
                "handle_age_ms_p99_first_quarter": round(float(np.percentile(ages[:q], 99)), 2),
                "handle_age_ms_p99_last_quarter": round(float(np.percentile(ages[-q:], 99)), 2),
                "backlog_growth": bool(np.percentile(ages[-q:], 99) > 2 * np.percentile(ages[:q], 99) + 20),
                "rss_mb_start": round(rss0, 1), "rss_mb_end": round(rss_mb(), 1)}


SOAK = ["first_sharp_feature", "tear_equidistant", "regrip"]


def soak(minutes: float, out_dir: Path) -> dict:
    import numpy as np

    from paper_ros.ros.sessions import simulate_scenario
    from paper_ros.ros.topics import AUDIO, MESH
    scen = Path(__file__).resolve().parents[1] / "config" / "scenarios"
    t0, cycles, rss, steps = time.perf_counter(), 0, [], {n: [] for n in SOAK}
    while time.perf_counter() - t0 < minutes * 60 or cycles < 2:
        for name in SOAK:
            run = simulate_scenario(scen / f"{name}.yaml", out_dir / "soak.mcap", topics=[HANDLES, MESH, AUDIO])
            steps[name].append(float(np.median(run["step_ms"])))
        cycles += 1
        rss.append(rss_mb())
        print(f"soak: cycle {cycles}, {time.perf_counter() - t0:.0f} s, RSS {rss[-1]:.1f} MB", file=sys.stderr)
    (out_dir / "soak.mcap").unlink(missing_ok=True)
    return {"scenario": "soak", "minutes": round((time.perf_counter() - t0) / 60, 2), "cycles": cycles,
            "rss_mb_first_cycle": round(rss[0], 1), "rss_mb_end": round(rss[-1], 1),
            "rss_growth_pct": round(100 * (rss[-1] - rss[0]) / rss[0], 2),
            "step_ms_first_cycle": {n: round(v[0], 3) for n, v in steps.items()},
            "step_ms_last_cycle": {n: round(v[-1], 3) for n, v in steps.items()},
            "step_drift_pct": {n: round(100 * (v[-1] - v[0]) / v[0], 1) for n, v in steps.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--messages", type=int, default=10000, help="per input type (default 10 000)")
    ap.add_argument("--kills", type=int, default=20, help="recorder SIGKILLs (default 20)")
    ap.add_argument("--load-hz", type=float, default=1000.0, help="handle rate of the load test (default 1000)")
    ap.add_argument("--load-seconds", type=float, default=15.0, help="length of the load test (default 15 s)")
    ap.add_argument("--soak-minutes", type=float, default=10.0, help="length of the soak (default 10)")
    ap.add_argument("--only", nargs="*", choices=["fuzz", "kills", "load", "soak"],
                    default=["fuzz", "kills", "load", "soak"])
    ap.add_argument("--publish-handles", nargs=2, type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.publish_handles:
        return publish_handles(*args.publish_handles)
    out = Path(__file__).resolve().parents[1] / "out"
    out.mkdir(exist_ok=True)
    results = []
    if "fuzz" in args.only:
        results += [fuzz("handles", args.messages), fuzz("sound_events", args.messages)]
    if "kills" in args.only:
        results.append(kills(args.kills, out))
    if "load" in args.only:
        results.append(load(args.load_hz, args.load_seconds))
    if "soak" in args.only:
        results.append(soak(args.soak_minutes, out))
    crashes = sum(r.get("crashes", 0) for r in results)
    lost = sum(r.get("lost_before_flush", 0) for r in results)
    for r in results:
        print(r, file=sys.stderr)
    print(json.dumps({"bench": "stress", "machine": machine(-1), "crashes": crashes, "lost_before_flush": lost,
                      "results": results}))


if __name__ == "__main__":
    main()
