"""Stress: fuzzed inputs through real DDS (issue 7, first part); JSON on the last line.

For each input type (Handles → simulation node, SoundEvents → audio node):
``messages`` generated from paper_ros.fuzz's catalogue of malformed and
edge-case values, sent in lockstep; ``crashes`` (exceptions out of a node),
``rejections`` by cause, ``published`` (meshes / audio chunks that went out)
and whether the node still publishes afterwards (``alive``).

Kill test: the recorder (its own process, ``paper-ros record``, flush every
0.2 s) is SIGKILLed at ``kills`` random moments of a recording; each file must
be readable (our reader and ``rerun mcap check --recover``) and hold every
message published before its last sure flush (``lost_before_flush``).

Not yet here (issue 7): the 1 kHz handle load, the 10-minute soak, the
restart of nodes.

    .venv/bin/python bench/stress.py [--messages N]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine  # noqa: E402

from paper_ros.ros_env import ensure_ros_environment  # noqa: E402

ensure_ros_environment()

from paper_msgs.msg import Handles, SoundEvents  # noqa: E402

from paper_ros.fuzz import Sender, handles_batch, sound_batch  # noqa: E402
from paper_ros.harness import Harness  # noqa: E402
from paper_ros.nodes.audio_node import AudioNode  # noqa: E402
from paper_ros.nodes.simulation_node import SimulationNode  # noqa: E402
from paper_ros.nodes.topics import HANDLES, SOUND_EVENTS  # noqa: E402
from paper_ros.session import batch_domain  # noqa: E402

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
    from paper_ros.nodes.topics import STATE_QOS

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--messages", type=int, default=10000, help="per input type (default 10 000)")
    ap.add_argument("--kills", type=int, default=20, help="recorder SIGKILLs (default 20)")
    args = ap.parse_args()
    out = Path(__file__).resolve().parents[1] / "out"
    out.mkdir(exist_ok=True)
    results = [fuzz("handles", args.messages), fuzz("sound_events", args.messages), kills(args.kills, out)]
    for r in results:
        print(r, file=sys.stderr)
    print(json.dumps({"bench": "stress", "machine": machine(-1), "results": results}))


if __name__ == "__main__":
    main()
