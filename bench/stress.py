"""Stress: fuzzed inputs through real DDS (issue 7, first part); JSON on the last line.

For each input type (Handles → simulation node, SoundEvents → audio node):
``messages`` generated from paper_ros.fuzz's catalogue of malformed and
edge-case values, sent in lockstep; ``crashes`` (exceptions out of a node),
``rejections`` by cause, ``published`` (meshes / audio chunks that went out)
and whether the node still publishes afterwards (``alive``).

Not yet here (issue 7): the recorder kill test, the 1 kHz handle load, the
10-minute soak, the restart of nodes.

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--messages", type=int, default=10000, help="per input type (default 10 000)")
    args = ap.parse_args()
    results = [fuzz("handles", args.messages), fuzz("sound_events", args.messages)]
    for r in results:
        print({k: v for k, v in r.items() if k != "rejections"}, r["rejections"], file=sys.stderr)
    print(json.dumps({"bench": "stress", "machine": machine(-1), "results": results}))


if __name__ == "__main__":
    main()
