"""The paper-ros command: each subcommand does what its help says, errors are clear."""
from __future__ import annotations

import re
import subprocess

import numpy as np

from paper_ros.io.bag import BagReader
from conftest import REPO, bin_path


def run(*args, timeout=120):
    return subprocess.run([bin_path("paper-ros"), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=REPO)


def test_help_lists_every_subcommand():
    out = run("-h").stdout
    for cmd in ("play", "record", "replay", "render", "info", "recover", "check", "teleop", "node", "simulate", "bank",
                "demo"):
        assert cmd in out


def test_check_accepts_good_and_names_the_bad_field(tmp_path):
    assert run("check", "two_corner_lift", "regrip").returncode == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("rate: 60\nhandles:\n  - id: a\n    pattern_point: [0.5, 0.5]\n"
                   "    keyframes: [{t: 0, position: [0, 0, 0]}]\n")
    r = run("check", bad)
    assert r.returncode == 1
    assert f"{bad}: handles[0].pattern_point: expected a point inside the sheet outline" in r.stderr


def test_play_record_info_render_replay(tmp_path):
    bag, rrd = tmp_path / "p.mcap", tmp_path / "p.rrd"
    r = run("play", "regrip", "--record", bag)
    assert r.returncode == 0, r.stderr
    assert "played 61 frames of regrip" in r.stdout
    info = run("info", bag)
    assert info.returncode == 0
    assert "Topic: /paper/handles | Type: paper_msgs/msg/Handles | Count: 61" in info.stdout
    assert "Complete:     yes" in info.stdout
    r = run("render", bag, "-o", rrd)
    assert r.returncode == 0, r.stderr
    assert "/paper/handles x61" in r.stdout and "render p.mcap" in r.stderr  # progress bar on stderr
    v = subprocess.run([bin_path("rerun"), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert v.returncode == 0, v.stderr
    r = run("replay", bag, "--rate", "0")
    assert r.returncode == 0 and "replay finished: 61 messages" in r.stderr


def test_errors_are_one_clear_line(tmp_path):
    r = run("play", tmp_path / "nope.yaml")
    assert r.returncode == 2 and "No such file" in r.stderr and "Traceback" not in r.stderr
    r = run("info", tmp_path / "nope.mcap")
    assert r.returncode == 2 and "no such bag" in r.stderr
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 5)
    r = run("info", junk)
    assert r.returncode == 0 and "Problem:" in r.stdout and "byte offset" in r.stdout


def test_node_subcommand_passes_ros_args(tmp_path):
    bag = tmp_path / "n.mcap"
    run("play", "regrip", "--record", bag)
    r = run("node", "replay", "--ros-args", "-p", f"bag:={bag}", "-p", "rate:=0.0")
    assert r.returncode == 0, r.stderr
    assert "replay finished: 61 messages" in r.stderr


def test_demo_writes_its_outputs(tmp_path):
    r = run("demo", "--out", tmp_path / "out", timeout=900)
    assert r.returncode == 0, r.stderr
    for f in ("demo.mcap", "demo_resim.mcap", "demo.rrd", "demo.wav"):
        assert (tmp_path / "out" / f).stat().st_size > 0
    assert "/paper/mesh and /paper/sound_events byte-identical: yes" in r.stdout and "271 frames" in r.stdout
    from paper_ros.io.wav import read_wav

    fs, x = read_wav(tmp_path / "out" / "demo.wav")
    assert fs == 44100 and len(x) >= 271 * 735 and np.abs(x).max() > 0.01      # the session sounds
    bag = BagReader(tmp_path / "out" / "demo.mcap")
    topics = {t: i.message_count for t, i in bag.topics().items()}
    assert topics["/paper/sound_events"] == 271 and topics["/paper/audio"] == len(x) // 1024
    # One session that crumples and tears: singular points, then tears that split the sheet, all heard.
    singular = int(re.search(r"(\d+) singular points", r.stdout).group(1))
    tears = int(re.search(r"(\d+) tear\(s\)", r.stdout).group(1))
    pieces = int(re.search(r"(\d+) piece\(s\)", r.stdout).group(1))
    assert singular >= 1 and tears >= 1 and pieces >= 2, r.stdout
    from paper_msgs.msg import SoundEvents
    from rclpy.serialization import deserialize_message

    kinds = set()
    for m in bag.messages(["/paper/sound_events"]):
        kinds |= set(deserialize_message(m.data, SoundEvents).kinds)
    assert {SoundEvents.KIND_CRUMPLE, SoundEvents.KIND_TEAR} <= kinds, kinds
    v = subprocess.run([bin_path("rerun"), "rrd", "verify", str(tmp_path / "out" / "demo.rrd")],
                       capture_output=True, text=True)
    assert v.returncode == 0, v.stderr
    # The recording shows the geometric structure (Fig. 2.1), in 3D and in the pattern.
    p = subprocess.run([bin_path("rerun"), "rrd", "print", str(tmp_path / "out" / "demo.rrd")],
                       capture_output=True, text=True)
    for entity in ("/world/sheet", "/world/rulings", "/world/singular", "/world/junctions", "/pattern/regions",
                   "/pattern/rulings", "/pattern/singular", "/world/resonators", "/audio/envelope",
                   "/audio/spectrogram", "/audio/spectrogram_live", "/audio/clip", "/sound/events/crumple"):
        assert entity in p.stdout, entity


def test_simulate_records_a_full_session(tmp_path):
    bag = tmp_path / "s.mcap"
    r = run("simulate", "cylinder_bend", "-o", bag, "--topics", "/paper/handles", "/paper/mesh")
    assert r.returncode == 0, r.stderr
    assert "cylinder_bend: 121 frames" in r.stdout and "0 singular points" in r.stdout
    topics = BagReader(bag).topics()
    assert {t: i.message_count for t, i in topics.items()} == {"/paper/handles": 121, "/paper/mesh": 121}


def test_params_file_configures_a_node(tmp_path):
    bag = tmp_path / "pf.mcap"
    run("play", "regrip", "--record", bag)
    r = run("node", "replay", "--ros-args", "--params-file", REPO / "config" / "paper_ros.yaml",
            "-p", f"bag:={bag}", "-p", "rate:=0.0")
    assert r.returncode == 0, r.stderr
    assert "replay finished: 61 messages" in r.stderr and "at x0" in r.stderr


def test_params_file_lists_every_simulation_parameter():
    import yaml
    from dataclasses import fields

    from paper_ros.sheet.config import SheetConfig

    params = yaml.safe_load((REPO / "config" / "paper_ros.yaml").read_text())["paper_simulation"]["ros__parameters"]
    for f in fields(SheetConfig):
        assert params[f.name] == getattr(SheetConfig, f.name), f.name


def test_params_file_lists_every_sound_parameter():
    import yaml
    from dataclasses import fields

    from paper_ros.sound.config import DETECTION_FIELDS, SoundConfig

    doc = yaml.safe_load((REPO / "config" / "paper_ros.yaml").read_text())
    sim, audio = doc["paper_simulation"]["ros__parameters"], doc["paper_audio"]["ros__parameters"]
    for f in fields(SoundConfig):
        where = sim if f.name in DETECTION_FIELDS else audio
        if f.name == "walls":
            assert f.name not in where            # commented out: an empty list has no ROS type
            continue
        assert where[f.name] == getattr(SoundConfig(), f.name), f.name


def test_bank_commands(tmp_path):
    r = run("bank", "synth", "-o", tmp_path / "b")
    assert r.returncode == 0, r.stderr
    assert "synthesized bank" in r.stdout and "82 crumpling cells" in r.stdout
    r = run("bank", "check", tmp_path / "b")
    assert r.returncode == 0 and "MB in memory" in r.stdout
    r = run("bank", "check", tmp_path / "nothing")
    assert r.returncode == 2 and "not a directory" in r.stderr
    rec = tmp_path / "rec"
    rec.mkdir()
    r = run("bank", "build", rec, "-o", tmp_path / "b2")
    assert r.returncode == 2 and "no .wav recordings" in r.stderr
