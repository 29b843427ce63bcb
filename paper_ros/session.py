"""Whole sessions through the nodes, in one process (the harness).

``record_scenario`` plays a scenario through script → recorder;
``demo`` is the main job (``make demo``): it records a scripted session,
replays the bag through a second recorder, checks that the replay
reproduced the recording byte for byte, renders the bag to .rrd, and prints
a summary. It grows with each capability of the simulation.
"""
from __future__ import annotations

import time
from pathlib import Path

from paper_ros.harness import Harness
from paper_ros.io.bag import BagReader
from paper_ros.nodes.recorder_node import RecorderNode
from paper_ros.nodes.replay_node import ReplayNode
from paper_ros.nodes.script_node import ScriptNode
from paper_ros.nodes.topics import HANDLES


def record_scenario(scenario: str | Path, output: str | Path, rate: float = 0.0, lockstep: bool = True) -> dict:
    """Play ``scenario`` into the bag ``output``; returns frames and scenario name."""
    with Harness() as h:
        script = h.add(ScriptNode, scenario=str(scenario), rate=float(rate), lockstep=lockstep,
                       wait_for_subscribers=1)
        rec = h.add(RecorderNode, output=str(output), topics=[HANDLES],
                    log_time="header" if lockstep else "receive")
        if lockstep:
            frames = h.lockstep(script, [(rec, HANDLES)])
        else:
            h.spin_until(lambda: script.done, timeout=script.scenario.duration * 2 + 30, what="scenario end")
            h.spin_until(lambda: rec.message_count(HANDLES) >= script.published, 10, "recorder to catch up")
            frames = script.published
        name = script.scenario.name
    return {"frames": frames, "scenario": name}


def replay_into(bag: str | Path, output: str | Path, topics: list[str] | None = None) -> int:
    """Replay ``bag`` (lockstep) into a new recording ``output``; returns messages played."""
    info = BagReader(bag).topics()
    played = [t for t in info if not topics or t in topics]
    with Harness() as h:
        replay = h.add(ReplayNode, bag=str(bag), topics=played, lockstep=True)
        rec = h.add(RecorderNode, output=str(output), topics=played, log_time="header")
        return h.lockstep(replay, [(rec, t) for t in played])


def same_messages(a: str | Path, b: str | Path) -> bool:
    """True when two bags hold the same (topic, bytes) sequence."""
    ma = [(m.topic, m.data) for m in BagReader(a).messages()]
    mb = [(m.topic, m.data) for m in BagReader(b).messages()]
    return ma == mb


def demo(out: Path, scenario: str = "two_corner_lift") -> dict:
    """The main job. Writes out/demo.mcap, out/demo_replay.mcap, out/demo.rrd."""
    from paper_ros.io.rerun_render import render_bag
    from paper_ros.paths import scenario_path

    out.mkdir(parents=True, exist_ok=True)
    bag, replayed, rrd = out / "demo.mcap", out / "demo_replay.mcap", out / "demo.rrd"
    t0 = time.perf_counter()
    rec = record_scenario(scenario_path(scenario), bag)
    t1 = time.perf_counter()
    n_replayed = replay_into(bag, replayed)
    identical = same_messages(bag, replayed)
    t2 = time.perf_counter()
    rendered = render_bag(bag, rrd)
    t3 = time.perf_counter()
    topics = BagReader(bag).topics()
    summary = {
        "scenario": rec["scenario"], "frames": rec["frames"],
        "topics": {t: i.message_count for t, i in topics.items()},
        "replayed_messages": n_replayed, "replay_identical": identical,
        "files": {"mcap": str(bag), "replay_mcap": str(replayed), "rrd": str(rrd)},
        "seconds": {"record": round(t1 - t0, 3), "replay": round(t2 - t1, 3), "render": round(t3 - t2, 3)},
        "render_errors": rendered["errors"],
    }
    print(f"paper_ros demo — scenario {summary['scenario']}")
    print(f"  script → recorder : {rec['frames']} handle frames in {t1 - t0:.2f} s  ({bag})")
    print(f"  replay → recorder : {n_replayed} messages in {t2 - t1:.2f} s, "
          f"byte-identical: {'yes' if identical else 'NO'}  ({replayed})")
    print(f"  render            : {rrd} in {t3 - t2:.2f} s")
    for t, n in summary["topics"].items():
        print(f"  {t}: {n} messages")
    if not identical:
        raise RuntimeError("demo: the replayed bag differs from the recording")
    return summary
