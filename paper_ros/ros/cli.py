"""The ``paper-ros`` command: run nodes, play scenarios, record, replay, render, inspect.

    paper-ros play SCENARIO [--record OUT.mcap] [--rate HZ] [--realtime] [--loop]
    paper-ros record -o OUT.mcap [--topics T ...] [--flush-interval S]
    paper-ros replay BAG.mcap [--topics T ...] [--rate X] [--lockstep] [--loop]
    paper-ros render BAG.mcap -o OUT.rrd
    paper-ros info BAG.mcap
    paper-ros recover BAG.mcap -o OUT.mcap
    paper-ros check SCENARIO ...
    paper-ros teleop [--scenario SCENARIO]
    paper-ros node NAME [--ros-args ...]      (NAME: script, teleop, recorder, replay, simulation, viewer, audio)
    paper-ros simulate SCENARIO -o OUT.mcap [--topics T ...] [--wav OUT.wav]
    paper-ros bank build RECORDINGS_DIR -o BANK_DIR     (a sound bank from your recordings)
    paper-ros bank synth -o BANK_DIR [--paper P]        (write a paper's synthesized default bank)
    paper-ros bank check BANK_DIR
    paper-ros demo [--out DIR] [--scenario SCENARIO]

Every node also has its own entry point (paper-ros-script, ...) taking
``--ros-args -p name:=value``. Run ``paper-ros COMMAND -h`` for the options.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from paper_ros.ros.env import ensure_ros_environment

NODE_MAINS = {
    "script": "paper_ros.ros.nodes.script_node",
    "teleop": "paper_ros.ros.nodes.teleop_node",
    "recorder": "paper_ros.ros.nodes.recorder_node",
    "replay": "paper_ros.ros.nodes.replay_node",
    "simulation": "paper_ros.ros.nodes.simulation_node",
    "viewer": "paper_ros.ros.nodes.viewer_node",
    "audio": "paper_ros.ros.nodes.audio_node",
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="paper-ros", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("play", help="play a scenario onto /paper/handles (optionally recording it)")
    s.add_argument("scenario", help="scenario YAML, or a name in config/scenarios/")
    s.add_argument("--record", metavar="OUT.mcap", help="record /paper/* to this bag while playing")
    s.add_argument("--rate", type=float, default=0.0, help="handle rate in Hz (default: the scenario's)")
    s.add_argument("--realtime", action="store_true",
                   help="with --record: publish at the scenario's pace instead of lockstep")
    s.add_argument("--loop", action="store_true", help="repeat forever (not with --record)")
    s.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                   help="hold the first frame until N subscribers matched")

    s = sub.add_parser("record", help="record topics to an MCAP bag until Ctrl-C")
    s.add_argument("-o", "--output", required=True, metavar="OUT.mcap")
    s.add_argument("--topics", nargs="*", default=[], help="topics (default: every /paper/* topic)")
    s.add_argument("--flush-interval", type=float, default=0.5, metavar="S",
                   help="seconds between chunk flushes: the most a kill can lose (default 0.5)")
    s.add_argument("--compression", choices=["zstd", "lz4", "none"], default="zstd")

    s = sub.add_parser("replay", help="play a bag back onto its topics")
    s.add_argument("bag")
    s.add_argument("--topics", nargs="*", default=[], help="subset of topics (default: all)")
    s.add_argument("--rate", type=float, default=1.0, help="pace factor (default 1; 0 = as fast as possible)")
    s.add_argument("--loop", action="store_true")
    s.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N")

    s = sub.add_parser("render", help="render a bag to a rerun recording (.rrd)")
    s.add_argument("bag")
    s.add_argument("-o", "--output", required=True, metavar="OUT.rrd")

    s = sub.add_parser("info", help="summarise a bag: topics, types, counts, duration, integrity")
    s.add_argument("bag")

    s = sub.add_parser("recover", help="rewrite the readable part of a damaged bag as a complete one")
    s.add_argument("bag")
    s.add_argument("-o", "--output", required=True, metavar="OUT.mcap")

    s = sub.add_parser("check", help="validate scenario files")
    s.add_argument("scenarios", nargs="+")

    s = sub.add_parser("teleop", help="keyboard teleop of the handles")
    s.add_argument("--scenario", default="two_corner_lift", help="initial handles (default two_corner_lift)")
    s.add_argument("--rate", type=float, default=30.0)

    s = sub.add_parser("node", help="run one node with ROS arguments")
    s.add_argument("name", choices=sorted(NODE_MAINS))
    s.add_argument("ros_args", nargs=argparse.REMAINDER, help="e.g. --ros-args -p scenario:=x.yaml")

    s = sub.add_parser("simulate", help="script → simulation → recorder in lockstep: a scenario's full session")
    s.add_argument("scenario", help="scenario YAML, or a name in config/scenarios/")
    s.add_argument("-o", "--output", required=True, metavar="OUT.mcap")
    s.add_argument("--topics", nargs="*", default=["/paper/handles", "/paper/mesh", "/paper/markers"],
                   help="topics to record (default: handles, mesh, markers; also /paper/sound_events, "
                        "/paper/audio)")
    s.add_argument("--wav", metavar="OUT.wav", help="run the audio node too and write its stream here")

    s = sub.add_parser("bank", help="sound banks: build one from recordings, write the default one, check one")
    bank = s.add_subparsers(dest="bank_command", required=True, metavar="ACTION")
    b = bank.add_parser("build", help="a bank from a folder of WAV recordings (see paper_ros/io/sound_bank.py): "
                                      "crumple_lrX_lcY*.wav, clac*.wav, friction_lrX_lcY*.wav, friction*.wav")
    b.add_argument("recordings")
    b.add_argument("-o", "--output", required=True, metavar="BANK_DIR")
    b.add_argument("--sample-rate", type=int, default=44100)
    b.add_argument("--spectrum-size", type=int, default=2048)
    b.add_argument("--material", default="", help="what paper (and obstacle) was recorded")
    b = bank.add_parser("synth", help="write the synthesized default bank as a bank directory")
    b.add_argument("-o", "--output", required=True, metavar="BANK_DIR")
    b.add_argument("--sample-rate", type=int, default=44100)
    b.add_argument("--spectrum-size", type=int, default=2048)
    b.add_argument("--paper", default="printer", help="paper preset whose bank to write (paper_ros/material.py)")
    b = bank.add_parser("check", help="load and validate a bank directory, print its contents")
    b.add_argument("bank")

    s = sub.add_parser("demo", help="the main job: a scripted session through the nodes")
    s.add_argument("--out", default="out", help="output directory (default out/)")
    s.add_argument("--scenario", default="crumple_tear",
                   help="scenario name or YAML (default crumple_tear: a session that crumples and tears)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    ensure_ros_environment()
    from paper_ros.io.bag import BagError
    from paper_ros.io.msgdef import MessageDefinitionError
    from paper_ros.io.scenario import ScenarioError

    try:
        return COMMANDS[args.command](args)
    except (ScenarioError, BagError, MessageDefinitionError, FileNotFoundError, ValueError) as exc:
        print(f"paper-ros {args.command}: error: {exc}", file=sys.stderr)
        return 2


def _run(factory) -> int:
    from paper_ros.ros.nodes.base import run_node

    return run_node(factory, [sys.argv[0]])


def cmd_play(args) -> int:
    from paper_ros.ros.nodes.script_node import ScriptNode
    from paper_ros.runtime.paths import scenario_path

    path = str(scenario_path(args.scenario))
    if not args.record:
        return _run(lambda: ScriptNode(scenario=path, rate=args.rate, loop=args.loop,
                                       wait_for_subscribers=args.wait_for_subscribers, stamp_origin="clock"))
    from paper_ros.ros.sessions import record_scenario

    summary = record_scenario(path, args.record, rate=args.rate, lockstep=not args.realtime)
    print(f"played {summary['frames']} frames of {summary['scenario']} into {args.record}")
    return 0


def cmd_record(args) -> int:
    from paper_ros.ros.nodes.recorder_node import RecorderNode

    return _run(lambda: RecorderNode(output=args.output, topics=list(args.topics),
                                     flush_interval=args.flush_interval, compression=args.compression))


def cmd_replay(args) -> int:
    from paper_ros.ros.nodes.replay_node import ReplayNode

    return _run(lambda: ReplayNode(bag=args.bag, topics=list(args.topics), rate=args.rate, loop=args.loop,
                                   wait_for_subscribers=args.wait_for_subscribers))


def cmd_render(args) -> int:
    from tqdm import tqdm

    from paper_ros.io.bag import BagReader
    from paper_ros.ros.rerun_render import render_bag

    total = sum(t.message_count for t in BagReader(args.bag).topics().values())
    with tqdm(total=total, unit="msg", desc=f"render {Path(args.bag).name}", file=sys.stderr) as bar:
        result = render_bag(args.bag, args.output, progress=lambda n: bar.update(n - bar.n))
    for e in result["errors"]:
        print(f"warning: {e}", file=sys.stderr)
    print(f"wrote {args.output}: " + ", ".join(f"{t} x{n}" for t, n in result["drawn"].items()))
    return 0


def cmd_info(args) -> int:
    from paper_ros.io.bag import BagReader

    reader = BagReader(args.bag)
    topics = reader.topics()
    times = [m.log_time for m in reader.messages()]
    size = Path(args.bag).stat().st_size
    print(f"Files:        {args.bag}")
    print(f"Bag size:     {size / 1024:.1f} KiB")
    print("Storage id:   mcap")
    if times:
        print(f"Duration:     {(max(times) - min(times)) / 1e9:.3f} s")
    print(f"Messages:     {sum(t.message_count for t in topics.values())}")
    print(f"Complete:     {'yes' if reader.complete else 'no (no footer: interrupted recording)'}")
    print("Topic information:")
    for t in topics.values():
        print(f"  Topic: {t.topic} | Type: {t.type} | Count: {t.message_count} | Serialization Format: cdr")
    for e in reader.errors:
        print(f"Problem:      {e}")
    return 0


def cmd_recover(args) -> int:
    from paper_ros.io.bag import recover

    if Path(args.output).resolve() == Path(args.bag).resolve():
        raise ValueError("recover: the output must be a new file, not the damaged bag itself")
    n, errors = recover(args.bag, args.output)
    for e in errors:
        print(f"skipped: {e}", file=sys.stderr)
    print(f"recovered {n} messages into {args.output}")
    return 0


def cmd_check(args) -> int:
    from paper_ros.io.scenario import ScenarioError, load_scenario
    from paper_ros.runtime.paths import scenario_path

    bad = 0
    for s in args.scenarios:
        try:
            sc = load_scenario(scenario_path(s))
            print(f"ok: {sc.source}: {len(sc.handles)} handles, {sc.duration:g} s, {sc.frame_count} frames")
        except (ScenarioError, FileNotFoundError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            bad += 1
    return 1 if bad else 0


def cmd_teleop(args) -> int:
    from paper_ros.ros.nodes import teleop_node
    from paper_ros.runtime.paths import scenario_path

    return teleop_node.main([sys.argv[0], "--ros-args", "-p", f"scenario:={scenario_path(args.scenario)}",
                             "-p", f"rate:={float(args.rate)}"])


def cmd_node(args) -> int:
    import importlib

    module = importlib.import_module(NODE_MAINS[args.name])
    return module.main([f"paper-ros-{args.name}"] + list(args.ros_args))


def cmd_simulate(args) -> int:
    import numpy as np

    from paper_ros.ros.sessions import simulate_scenario
    from paper_ros.runtime.paths import scenario_path

    audio = {"wav_path": args.wav} if args.wav else None
    run = simulate_scenario(scenario_path(args.scenario), args.output, topics=args.topics, audio=audio)
    ms = run["step_ms"]
    print(f"{run['scenario']}: {run['frames']} frames, {run['triangles']} triangles at the end, "
          f"{run['singular_points']} singular points, step {np.median(ms):.2f} ms median "
          f"({np.percentile(ms, 95):.2f} ms p95), rejected {run['rejected'] or 'none'} -> {args.output}")
    if "audio" in run:
        a = run["audio"]
        print(f"audio: {a['seconds']:.2f} s in {a['chunks']} chunks, {a['units']} sound units "
              f"({a['dropped_units']} dropped, {a['merged_units']} merged), "
              f"latency {a['latency_chunks_max']:.2f} chunks max"
              + (f" -> {a['wav']}" if a["wav"] else ""))
    return 0


def cmd_bank(args) -> int:
    from paper_ros.io.sound_bank import BankError, build_bank, load_bank, save_bank

    try:
        if args.bank_command == "build":
            from tqdm import tqdm

            with tqdm(unit="file", desc="bank build", file=sys.stderr) as bar:
                def progress(i, n):
                    bar.total = n
                    bar.update(i - bar.n)
                bank = build_bank(args.recordings, args.output, args.sample_rate, args.spectrum_size,
                                  args.material, progress)
        elif args.bank_command == "synth":
            from paper_ros.sound.default_bank import default_bank

            try:
                bank = default_bank(args.sample_rate, args.spectrum_size, args.paper)
            except KeyError as exc:
                print(f"paper-ros bank synth: error: {exc.args[0]}", file=sys.stderr)
                return 2
            save_bank(bank, args.output)
        else:
            bank = load_bank(args.bank)
    except BankError as exc:
        print(f"paper-ros bank {args.bank_command}: error: {exc}", file=sys.stderr)
        return 2
    clips = sum(len(v) for v in bank.crumple.values())
    where = getattr(args, "output", None) or args.bank
    print(f"{where}: {'synthesized' if bank.synthesized else 'recorded'} bank, {bank.sample_rate} Hz, "
          f"M = {bank.spectrum_size}; {len(bank.crumple)} crumpling cells ({clips} clips), "
          f"{len(bank.friction)} friction spectra; {bank.memory_bytes() / 1e6:.2f} MB in memory")
    return 0


def cmd_demo(args) -> int:
    from paper_ros.ros.sessions import demo

    demo(Path(args.out), args.scenario)
    return 0


COMMANDS = {
    "play": cmd_play, "record": cmd_record, "replay": cmd_replay, "render": cmd_render,
    "info": cmd_info, "recover": cmd_recover, "check": cmd_check, "teleop": cmd_teleop, "node": cmd_node,
    "simulate": cmd_simulate, "demo": cmd_demo, "bank": cmd_bank,
}

if __name__ == "__main__":
    sys.exit(main())
