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

from paper_ros.io.bag import BagReader
from paper_ros.ros.harness import Harness
from paper_ros.ros.nodes.audio_node import AudioNode
from paper_ros.ros.nodes.recorder_node import RecorderNode
from paper_ros.ros.nodes.replay_node import ReplayNode
from paper_ros.ros.nodes.script_node import ScriptNode
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.rerun_render import render_bag
from paper_ros.ros.topics import AUDIO, HANDLES, MARKERS, MESH, SOUND_EVENTS
from paper_ros.runtime.paths import scenario_path


def batch_domain() -> int:
    """A ROS domain of its own for a batch session (lockstep record, simulate,
    replay): two sessions run side by side must not hear each other's
    /paper/handles. ROS_DOMAIN_ID, when set, is used as given; otherwise a
    domain in 101–199 derived from the process id (0 is left to live use)."""
    import os

    env = os.environ.get("ROS_DOMAIN_ID")
    if env:
        return int(env)
    return 101 + os.getpid() % 99

def record_scenario(scenario: str | Path, output: str | Path, rate: float = 0.0, lockstep: bool = True) -> dict:
    """Play ``scenario`` into the bag ``output``; returns frames and scenario name."""
    with Harness(domain_id=batch_domain()) as h:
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


def simulate_scenario(scenario: str | Path, output: str | Path, topics: list[str] | None = None,
                      audio: dict | None = None, **sim_params) -> dict:
    """Script → simulation (→ audio) → recorder, in lockstep; returns frames and step timings (ms).

    topics: what to record (default handles, mesh and markers; also
    /paper/sound_events and /paper/audio). audio: parameters of an audio node
    (e.g. ``{"wav_path": "out/x.wav"}``, over the scenario's ``sound:`` ones;
    its ``paper`` is the sheet's unless given); one runs when given or when
    /paper/audio is recorded, with reliable QoS so the bag loses nothing."""
    import numpy as np

    topics = list(topics or [HANDLES, MESH, MARKERS])
    known = {HANDLES, MESH, MARKERS, SOUND_EVENTS, AUDIO}
    unknown = set(topics) - known
    if unknown:
        raise ValueError(f"simulate records {', '.join(sorted(known))} only, not {sorted(unknown)}")
    with Harness(domain_id=batch_domain()) as h:
        script = h.add(ScriptNode, scenario=str(scenario), lockstep=True)
        sim = h.add(SimulationNode, scenario=str(scenario), lockstep=True, **sim_params)
        snd = None
        if audio is not None or AUDIO in topics:
            # the sheet's bank, the scenario's sound parameters (a wall, …), then the caller's
            params = {"paper": sim.cfg.paper, **script.scenario.sound, **(audio or {})}
            snd = h.add(AudioNode, reliable=True, **params)
        rec = h.add(RecorderNode, output=str(output), topics=topics, log_time="header")
        times = []
        consumers = [(sim, HANDLES)]
        if snd is not None:
            consumers.append((snd, SOUND_EVENTS, sim))
        for t in topics:
            consumers.append((rec, t) if t == HANDLES else (rec, t, snd) if t == AUDIO else (rec, t, sim))
        h.lockstep(script, consumers, on_frame=lambda n: times.append(sum(sim.last_report.stages_ms.values())))
        out = {"frames": len(times), "scenario": script.scenario.name, "step_ms": np.array(times),
               "triangles": len(sim.sheet.mesh.F), "vertices": len(sim.sheet.X),
               "singular_points": int(len(sim.sheet.singular_vertices())),
               "rejected": dict(sim.rejected), "dt": sim.cfg.frame_dt, "sound_events": sim.sound_events}
        if snd is not None:
            h.remove(snd)                     # rings out the last sounds into a final chunk
            if AUDIO in topics:
                h.spin_until(lambda: rec.message_count(AUDIO) >= snd.chunks, 10, "recorder to take the last chunks")
            lat = snd.latency_chunks
            out["audio"] = {"chunks": snd.chunks, "seconds": snd.engine.rendered / snd.cfg.sample_rate,
                            "bank": snd.engine.bank.material,
                            "latency_chunks_max": max(lat) if lat else 0.0, **snd.engine.stats,
                            "wav": str(snd.wav.path) if snd.wav is not None else None,
                            "clipped": snd.wav.clipped if snd.wav is not None else 0}
        return out


def resimulate(bag: str | Path, scenario: str | Path, output: str | Path,
               topics: tuple[str, ...] = (MESH,)) -> int:
    """Replay a bag's handle stream through a fresh simulation into ``output``
    (recording the simulation's ``topics``: mesh, markers, sound events)."""
    with Harness(domain_id=batch_domain()) as h:
        replay = h.add(ReplayNode, bag=str(bag), topics=[HANDLES], lockstep=True)
        sim = h.add(SimulationNode, scenario=str(scenario), lockstep=True)
        rec = h.add(RecorderNode, output=str(output), topics=list(topics), log_time="header")
        return h.lockstep(replay, [(sim, HANDLES)] + [(rec, t, sim) for t in topics])


def replay_into(bag: str | Path, output: str | Path, topics: list[str] | None = None) -> int:
    """Replay ``bag`` (lockstep) into a new recording ``output``; returns messages played."""
    info = BagReader(bag).topics()
    played = [t for t in info if not topics or t in topics]
    with Harness(domain_id=batch_domain()) as h:
        replay = h.add(ReplayNode, bag=str(bag), topics=played, lockstep=True)
        rec = h.add(RecorderNode, output=str(output), topics=played, log_time="header")
        return h.lockstep(replay, [(rec, t) for t in played])


def same_messages(a: str | Path, b: str | Path, topics: list[str] | None = None) -> bool:
    """True when two bags hold the same (topic, bytes) sequence (on ``topics`` if given)."""
    ma = [(m.topic, m.data) for m in BagReader(a).messages(topics)]
    mb = [(m.topic, m.data) for m in BagReader(b).messages(topics)]
    return ma == mb


def demo(out: Path, scenario: str = "crumple_tear", tear_scenario: str | None = None) -> dict:
    """The main job: one session that crumples and tears (``crumple_tear``).
    Writes out/demo.mcap (handles, mesh, markers, sound events, audio),
    out/demo.wav, out/demo_resim.mcap (the bag's handles simulated again) and
    out/demo.rrd (with the waveform, spectrogram and audio); with
    ``tear_scenario``, a second session to out/demo_tear.{mcap,wav,rrd}."""
    import numpy as np


    out.mkdir(parents=True, exist_ok=True)
    path = scenario_path(scenario)
    bag, resim, rrd, wav = out / "demo.mcap", out / "demo_resim.mcap", out / "demo.rrd", out / "demo.wav"
    t0 = time.perf_counter()
    run = simulate_scenario(path, bag, topics=[HANDLES, MESH, MARKERS, SOUND_EVENTS, AUDIO],
                            audio={"wav_path": str(wav)})
    t1 = time.perf_counter()
    n_resim = resimulate(bag, path, resim, topics=(MESH, SOUND_EVENTS))
    identical = same_messages(bag, resim, [MESH, SOUND_EVENTS])
    t2 = time.perf_counter()
    rendered = render_bag(bag, rrd)
    t3 = time.perf_counter()
    topics = BagReader(bag).topics()
    ms = run["step_ms"]
    summary = {
        "scenario": run["scenario"], "frames": run["frames"], "sim_seconds": run["frames"] * run["dt"],
        "triangles": run["triangles"], "singular_points": run["singular_points"], "step_ms_median": float(np.median(ms)), "step_ms_p95": float(np.percentile(ms, 95)),
        "topics": {t: i.message_count for t, i in topics.items()},
        "resimulated_frames": n_resim, "resimulation_identical": identical,
        "files": {"mcap": str(bag), "resim_mcap": str(resim), "rrd": str(rrd), "wav": str(wav)},
        "sound_events": run["sound_events"], "audio": run["audio"],
        "render_errors": rendered["errors"],
        **_tear_summary(bag),
    }
    print(f"paper_ros demo — scenario {summary['scenario']}")
    print(f"  script → simulation → recorder : {run['frames']} frames = {summary['sim_seconds']:.2f} s simulated "
          f"in {t1 - t0:.2f} s; sheet {run['vertices']} vertices / {run['triangles']} triangles, "
          f"{run['singular_points']} singular points; {summary['tears']} tear(s), {100 * summary['torn_m']:.1f} cm "
          f"torn, {summary['pieces']} piece(s); "
          f"step {summary['step_ms_median']:.2f} ms median, {summary['step_ms_p95']:.2f} ms p95")
    a = run["audio"]
    print(f"  sound                          : {run['sound_events']} events, {a['units']} units "
          f"({a['dropped_units']} dropped, {a['merged_units']} repeats of a resonator in its frame merged) "
          f"→ {a['seconds']:.2f} s of audio in {a['chunks']} chunks, "
          f"first samples within {a['latency_chunks_max']:.2f} chunks; {wav}")
    print(f"  bag handles → simulation again : {n_resim} frames, /paper/mesh and /paper/sound_events byte-identical: "
          f"{'yes' if identical else 'NO'} ({t2 - t1:.2f} s)")
    print(f"  render                         : {rrd} ({t3 - t2:.2f} s)")
    for t, n in summary["topics"].items():
        print(f"  {bag}: {t} x{n}")
    print(f"  view: .venv/bin/rerun {rrd}")
    if not identical:
        raise RuntimeError("demo: re-simulating the bag's handles did not reproduce its mesh stream")
    if tear_scenario:
        summary["tear"] = _demo_tear(out, tear_scenario)
    return summary


def _demo_tear(out: Path, scenario: str) -> dict:
    """The demo's tearing part: script → simulation → audio → recorder, then rendered."""
    import numpy as np


    bag, wav, rrd = out / "demo_tear.mcap", out / "demo_tear.wav", out / "demo_tear.rrd"
    t0 = time.perf_counter()
    run = simulate_scenario(scenario_path(scenario), bag, topics=[HANDLES, MESH, MARKERS, SOUND_EVENTS, AUDIO],
                            audio={"wav_path": str(wav)})
    t1 = time.perf_counter()
    render_bag(bag, rrd)
    tears = _tear_summary(bag)
    a = run["audio"]
    print(f"paper_ros demo — tearing scenario {run['scenario']}")
    print(f"  script → simulation → audio   : {run['frames']} frames in {t1 - t0:.2f} s; {tears['tears']} tear(s), "
          f"{100 * tears['torn_m']:.1f} cm torn, {tears['pieces']} piece(s); step {np.median(run['step_ms']):.2f} ms median")
    print(f"  sound                          : {run['sound_events']} events → {a['seconds']:.2f} s of audio; {wav}")
    print(f"  render                         : {rrd}")
    return {"scenario": run["scenario"], "frames": run["frames"], **tears,
            "files": {"mcap": str(bag), "wav": str(wav), "rrd": str(rrd)}}


def _tear_summary(bag: Path) -> dict:
    """Tears, length torn (coarse paths) and pieces in the bag's last PaperMesh."""
    import numpy as np
    from paper_msgs.msg import PaperMesh
    from rclpy.serialization import deserialize_message

    last = None
    for last in BagReader(bag).messages([MESH]):
        pass
    if last is None:
        return {"tears": 0, "torn_m": 0.0, "pieces": 0}
    mesh = deserialize_message(last.data, PaperMesh)
    torn = sum(float(np.linalg.norm(np.diff(np.asarray(t.pattern_points).reshape(-1, 2), axis=0), axis=1).sum())
               for t in mesh.tears)
    return {"tears": len(mesh.tears), "torn_m": torn, "pieces": len(set(mesh.piece_ids))}
