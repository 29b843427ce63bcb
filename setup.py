"""ament_python package paper_ros (pip-installable and colcon-buildable)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "paper_ros"

NODES = {
    "script": "paper_ros.ros.nodes.script_node:main",
    "teleop": "paper_ros.ros.nodes.teleop_node:main",
    "recorder": "paper_ros.ros.nodes.recorder_node:main",
    "replay": "paper_ros.ros.nodes.replay_node:main",
    "simulation": "paper_ros.ros.nodes.simulation_node:main",
    "viewer": "paper_ros.ros.nodes.viewer_node:main",
    "audio": "paper_ros.ros.nodes.audio_node:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["tests", "tests.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
        ("share/" + PACKAGE + "/config/scenarios", glob("config/scenarios/*.yaml")),
        ("share/" + PACKAGE + "/bags", glob("bags/*.mcap")),
    ],
    install_requires=["setuptools"],
    # Live audio output (needs the system's PortAudio, e.g. Debian libportaudio2).
    extras_require={"playback": ["sounddevice==0.5.6"],
                    "peers": ["pypbd==2.2.2", "newton==1.8.0", "warp-lang==1.20.1", "pybullet==3.2.7",
                              "matplotlib==3.11.2"]},
    zip_safe=False,
    maintainer="paper_ros maintainers",
    maintainer_email="maintainers@paper-ros.dev",
    description="Virtual paper for ROS 2: crumpling, tearing and sound in real time.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": ["paper-ros = paper_ros.ros.cli:main"]
        + [f"paper-ros-{name} = {target}" for name, target in NODES.items()],
    },
)
