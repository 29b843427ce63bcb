"""Topic names and QoS of the paper_ros graph."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

HANDLES = "/paper/handles"
MESH = "/paper/mesh"
MARKERS = "/paper/markers"
SOUND_EVENTS = "/paper/sound_events"
AUDIO = "/paper/audio"
#: diagnostic_msgs/DiagnosticArray from every node: the ROS topic rqt_robot_monitor and the
#: aggregator read. Outside /paper/, so the default recording stays the session's own streams.
DIAGNOSTICS = "/diagnostics"

# Every /paper/* topic is recorded by default.
DEFAULT_RECORD_PREFIX = "/paper/"

#: Reliable, keep-last queue for the state streams (handles, mesh, events).
STATE_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)

#: Sensor-data QoS for audio, the convention of the ROS 2 audio packages.
AUDIO_QOS = qos_profile_sensor_data
