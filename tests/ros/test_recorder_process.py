"""The recorder as its own OS process: SIGKILL leaves a readable file up to
its last flush; SIGINT and SIGTERM finish the bag cleanly. These also prove
that nodes in separate processes find each other over loopback."""
from __future__ import annotations

import signal
import subprocess
import time

import pytest
from paper_msgs.msg import Handles
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from conftest import bin_path
from paper_ros.io.bag import BagReader
from paper_ros.ros.topics import HANDLES, STATE_QOS


def _start_recorder(out, flush=0.2):
    return subprocess.Popen([bin_path("paper-ros"), "record", "-o", str(out), "--topics", HANDLES,
                             "--flush-interval", str(flush)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _publish(harness, proc, n, start=0):
    node = getattr(harness, "_pub_node", None)
    if node is None:
        node = harness._pub_node = Node("kill_test_pub", context=harness.context)
        harness.executor.add_node(node)
        harness._pub = node.create_publisher(Handles, HANDLES, STATE_QOS)
    pub = harness._pub
    deadline = time.monotonic() + 20
    while pub.get_subscription_count() < 1:
        assert proc.poll() is None, proc.stdout.read()
        assert time.monotonic() < deadline, "recorder never subscribed"
        harness.spin_once(0.05)
    for k in range(start, start + n):
        pub.publish(Handles(sequence=k))
        harness.spin_once(0.002)


def _sequences(path):
    reader = BagReader(path)
    return [deserialize_message(m.data, Handles).sequence for m in reader.messages()], reader


def test_sigkill_keeps_everything_before_the_last_flush(harness, tmp_path):
    out = tmp_path / "killed.mcap"
    proc = _start_recorder(out, flush=0.2)
    try:
        _publish(harness, proc, 50)
        harness.spin_for(1.0)  # > flush interval: the 50 are on disk
        _publish(harness, proc, 5, start=50)  # these may or may not make it
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        proc.kill()
    seqs, reader = _sequences(out)
    assert not reader.complete
    assert seqs[:50] == list(range(50))  # nothing before the last flush is missing
    assert seqs == list(range(len(seqs))) and len(seqs) <= 55
    # rerun reads it too, rebuilding the summary the kill left out ...
    check = subprocess.run([bin_path("rerun"), "mcap", "check", "--recover", str(out)],
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr
    # ... and `paper-ros recover` rewrites it into a complete bag.
    fixed = tmp_path / "fixed.mcap"
    rec = subprocess.run([bin_path("paper-ros"), "recover", str(out), "-o", str(fixed)],
                         capture_output=True, text=True)
    assert rec.returncode == 0, rec.stderr
    seqs2, reader2 = _sequences(fixed)
    assert seqs2 == seqs and reader2.complete and not reader2.errors
    check = subprocess.run([bin_path("rerun"), "mcap", "check", str(fixed)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_finishes_the_bag(harness, tmp_path, sig):
    out = tmp_path / f"{sig.name}.mcap"
    proc = _start_recorder(out, flush=5.0)  # nothing flushed by the timer: close() must write all
    try:
        _publish(harness, proc, 30)
        harness.spin_for(0.5)
        proc.send_signal(sig)
        log, _ = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 0, log
    seqs, reader = _sequences(out)
    assert reader.complete and not reader.errors
    assert seqs == list(range(30))
    assert "wrote 30 messages" in log


def test_script_in_another_process_reaches_this_one(harness, scenarios_dir):
    got = []
    node = Node("listener", context=harness.context)
    harness.executor.add_node(node)
    node.create_subscription(Handles, HANDLES, got.append, STATE_QOS)
    proc = subprocess.Popen([bin_path("paper-ros"), "play", str(scenarios_dir / "regrip.yaml"), "--rate", "100",
                             "--wait-for-subscribers", "1"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        harness.spin_until(lambda: proc.poll() is not None and len(got) >= 201, 30, "the whole scenario")
    finally:
        proc.kill()
    assert proc.returncode == 0
    assert [m.sequence for m in got] == list(range(201))
