"""Process environment for ROS 2 from the pip wheels.

Call :func:`ensure_ros_environment` before importing rclpy or
ament_index_python. It never overrides what the user has set.
"""
from __future__ import annotations

import os
import sys


def ensure_ros_environment() -> None:
    """Fill in the environment variables the pip-wheel ROS 2 install needs.

    - AMENT_PREFIX_PATH: the venv is the ROS prefix; ament_index_python raises
      OSError without it.
    - ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST unless the user opts out
      (set it to SUBNET to talk to other machines). Kilted ignores the older
      ROS_LOCALHOST_ONLY.
    - RMW_IMPLEMENTATION: Fast DDS, the only RMW the wheels carry.
    """
    prefix = sys.prefix
    paths = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if prefix not in paths:
        paths.append(prefix)
        os.environ["AMENT_PREFIX_PATH"] = os.pathsep.join(paths)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
