"""Keyboard teleop: key logic, and the real node driven through a pseudo-terminal."""
from __future__ import annotations

import os
import select
import subprocess
import termios
import time

import numpy as np
from paper_msgs.msg import Handles
from rclpy.node import Node
from scipy.spatial.transform import Rotation

from conftest import bin_path
from paper_ros.ros.topics import HANDLES, STATE_QOS
from paper_ros.sheet.handles import HandleState
from paper_ros.run.teleop_keys import KEYMAP, TeleopState


def _state():
    return TeleopState([HandleState("a", np.zeros(2), np.zeros(3)),
                        HandleState("b", np.array([0.1, 0.0]), np.array([0.1, 0.0, 0.0]))], step=0.01, turn=0.2)


def test_keys_move_rotate_select_grip_and_scale():
    s = _state()
    for k in "wwd":
        s.apply(k)
    assert np.allclose(s.handles[0].position, [0.01, 0.02, 0.0])
    s.apply("2")
    s.apply("r")
    s.apply("f")
    s.apply("f")
    assert np.allclose(s.handles[1].position, [0.1, 0.0, -0.01]) and np.allclose(s.handles[0].position[2], 0)
    s.apply("j")  # +yaw about world z
    assert np.isclose(Rotation.from_quat(s.handles[1].orientation).as_euler("xyz")[2], 0.2)
    assert s.apply("g") == "b: release" and s.handles[1].grip is False
    s.apply("+")
    assert np.isclose(s.step, 0.0125)
    s.apply("\t")
    assert s.current.id == "a"
    assert s.apply("9") is None and s.current.id == "a"  # no 9th handle
    assert s.apply("z") is None
    assert s.apply("h") == KEYMAP
    s.apply("q")
    assert s.quit


def _read_until(fd, text, timeout=20.0):
    buf = b""
    end = time.monotonic() + timeout
    while text.encode() not in buf:
        assert time.monotonic() < end, f"no {text!r} in teleop output: {buf.decode(errors='replace')}"
        r, _, _ = select.select([fd], [], [], 0.1)
        if r:
            try:
                buf += os.read(fd, 4096)
            except OSError:
                break
    return buf.decode(errors="replace")


def test_teleop_node_through_a_pty(harness, scenarios_dir):
    got = []
    node = Node("teleop_listener", context=harness.context)
    harness.executor.add_node(node)
    node.create_subscription(Handles, HANDLES, got.append, STATE_QOS)

    master, slave = os.openpty()
    before = termios.tcgetattr(slave)
    proc = subprocess.Popen([bin_path("paper-ros"), "teleop", "--scenario", str(scenarios_dir / "two_corner_lift.yaml"),
                             "--rate", "20"], stdin=slave, stdout=slave, stderr=slave, close_fds=True)
    try:
        out = _read_until(master, "selected left")
        assert "select handle" in out and "grip/release" in out  # the key map is printed on start
        harness.spin_until(lambda: len(got) > 0, 20, "teleop messages")
        assert not termios.tcgetattr(slave)[3] & termios.ICANON  # cbreak while running
        for key in "2ddd":
            os.write(master, key.encode())
            time.sleep(0.05)
        os.write(master, b"r")
        os.write(master, b"g")
        _read_until(master, "right: release")

        def right_moved():
            if not got:
                return False
            h = {x.id: x for x in got[-1].handles}["right"]
            return not h.grip and abs(h.target.position.x - 0.115) < 1e-9

        harness.spin_until(right_moved, 10, "the moved handle")
        last = {x.id: x for x in got[-1].handles}
        assert np.isclose(last["right"].target.position.z, 0.005)
        assert last["left"].target.position.x == 0.0 and last["left"].grip
        os.write(master, b"q")
        assert proc.wait(10) == 0
        assert termios.tcgetattr(slave)[3] == before[3]  # terminal mode restored
    finally:
        proc.kill()
        os.close(master)
        os.close(slave)
