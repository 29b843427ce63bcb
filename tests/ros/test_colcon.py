"""msg_defs/ and the package build unchanged with colcon against a ROS prefix.

The venv plays the installed ROS 2 underlay here; on a normal install it is
/opt/ros/<distro>. The build must not touch the source tree."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import REPO, bin_path


def test_colcon_builds_both_packages(tmp_path):
    venv = Path(sys.prefix)
    env = dict(os.environ, PATH=f"{venv / 'bin'}:{os.environ['PATH']}", CMAKE_PREFIX_PATH=str(venv),
               AMENT_PREFIX_PATH=str(venv), COLCON_HOME=str(tmp_path / "colcon_home"))
    before = sorted(p.name for p in REPO.iterdir())
    r = subprocess.run(
        [bin_path("colcon"), "--log-base", str(tmp_path / "log"), "build",
         "--base-paths", str(REPO), str(REPO / "msg_defs"),
         "--build-base", str(tmp_path / "build"), "--install-base", str(tmp_path / "install"),
         "--cmake-args", f"-DPython3_EXECUTABLE={sys.executable}", "-DBUILD_TESTING=OFF"],
        capture_output=True, text=True, env=env, timeout=900, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "Finished <<< paper_msgs" in r.stdout and "Finished <<< paper_ros" in r.stdout
    install = tmp_path / "install"
    site = install / "paper_msgs" / "lib" / "python3.11" / "site-packages"
    assert (site / "paper_msgs" / "msg" / "_paper_mesh.py").is_file()
    assert (install / "paper_msgs" / "share" / "paper_msgs" / "msg" / "PaperMesh.msg").is_file()
    for exe in ("paper-ros", "paper-ros-script", "paper-ros-recorder", "paper-ros-replay", "paper-ros-teleop"):
        assert (install / "paper_ros" / "lib" / "paper_ros" / exe).is_file(), exe  # where `ros2 run` looks
    assert (install / "paper_ros" / "share" / "paper_ros" / "config" / "scenarios" / "regrip.yaml").is_file()
    assert (install / "paper_ros" / "share" / "ament_index" / "resource_index" / "packages" / "paper_ros").is_file()
    # The colcon-built message package works: import it from the install space and serialise.
    code = ("import paper_msgs; from paper_msgs.msg import PaperMesh; "
            "from rclpy.serialization import serialize_message as s; "
            "print(paper_msgs.__file__); print(len(s(PaperMesh(vertices=[1.0, 2.0, 3.0]))))")
    env2 = dict(env, PYTHONPATH=str(site), LD_LIBRARY_PATH=f"{install / 'paper_msgs' / 'lib'}:"
                f"{os.environ.get('LD_LIBRARY_PATH', '')}",
                AMENT_PREFIX_PATH=f"{install / 'paper_msgs'}:{venv}")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env2, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    where, size = out.stdout.split()
    assert where.startswith(str(site)) and int(size) > 0
    assert sorted(p.name for p in REPO.iterdir()) == before  # nothing written into the source tree
