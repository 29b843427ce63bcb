"""Both package manifests parse with catkin_pkg; set-up is idempotent and quick."""
from __future__ import annotations

import subprocess

from catkin_pkg.package import parse_package

from conftest import REPO


def test_manifests_parse_and_declare_their_build_types():
    ros = parse_package(str(REPO / "package.xml"))
    msgs = parse_package(str(REPO / "msg_defs" / "package.xml"))
    assert ros.name == "paper_ros" and ros.package_format == 3
    assert ros.get_build_type() == "ament_python"
    assert {"rclpy", "paper_msgs", "visualization_msgs"} <= {d.name for d in ros.exec_depends}
    assert msgs.name == "paper_msgs" and msgs.get_build_type() == "ament_cmake"
    assert "rosidl_interface_packages" in [g.name for g in msgs.member_of_groups]
    for p in (ros, msgs):
        p.validate()  # raises on bad maintainer e-mails and the like


def test_second_setup_rebuilds_nothing():
    r = subprocess.run(["bash", str(REPO / "scripts" / "setup.sh")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines() == [f"[setup] ready: {REPO / '.venv'}"]
