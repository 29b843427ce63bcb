"""Simulation node: /paper/handles in; /paper/mesh, /paper/markers and /paper/sound_events out.

Steps the sheet core (paper_ros.sheet) once per frame: at ``rate`` Hz with
the newest handle poses (timer mode; skipped handle messages are counted),
or exactly once per handle message (``lockstep``, for the harness and
deterministic replays). In timer mode the newest message wins: the handle
subscription keeps one sample (best effort, KEEP_LAST 1), so a flood of handle messages
(a 1 kHz teleop device into a 60 Hz sheet) never builds a backlog; the
superseded ones are counted (``skipped``: the gaps in Handles.sequence plus
messages replaced before a step), and the age of the
applied message when its mesh goes out (now − its header stamp, meaningful
for wall-clock stamps) is kept for the last 1000 frames (``handle_age_ms``,
p50/p99 in the diagnostics). The MarkerArray (for RViz and Foxglove; /paper/mesh
carries the same and more) is built only while someone subscribes, at most
``markers_rate`` times per simulated second (0: every frame). Every field of SheetConfig is a ROS parameter of the
same name (SI units); see paper_ros/sheet/config.py for meanings and
defaults. The sheet: ``width`` × ``height`` (m) rectangle, or a scenario
file's sheet (``scenario``).

Input checks (each rejection logged with its reason, throttled): non-finite
values, positions beyond ``workspace_bound`` (m) of the origin, handle jumps
faster than ``max_handle_speed`` (m/s), duplicate ids, grips outside the
sheet, a frame_id other than ``frame_id``, stamps older than the last
accepted. A rejected message changes nothing; the node keeps stepping.

Restart: with ``checkpoint`` set (a file path) the node saves the whole
sheet there every ``checkpoint_interval`` s (0: every frame) and when it
stops; started again with ``resume: checkpoint`` it continues from that
state (its frame count too), with ``resume: clean`` (the default) from a new
sheet. A checkpoint that is missing or not of this sheet is logged and
reported (ERROR) and the node starts clean. See paper_ros/io/checkpoint.py.

Health (ros/diagnostics.py): a DiagnosticStatus on /diagnostics every
``diagnostics_period`` s and at once when a step is rolled back (ERROR, with
the solver's reason: a NaN, an energy jump, a failed Newton solve), WARN
while handle messages are being rejected or the handles are held short of
taking the sheet through itself (collision_check); values are the frame, the
counters (rejections by cause, skipped messages, rolled-back steps) and the
sheet's size.

Sound (Ch. 4): each frame's crumpling, friction and tear events with their
resonators go out on /paper/sound_events — every frame, empty when nothing
sounds, so the audio node's stream follows simulation time. The detection
fields of SoundConfig (``sound``, ``grid_spacing``, ``crumple_threshold``,
``friction_min_speed``, ``a_max``) are ROS parameters of this node.
"""
from __future__ import annotations

from collections import deque
from dataclasses import fields

import numpy as np
from builtin_interfaces.msg import Time
from paper_msgs.msg import Handles, PaperMesh, SoundEvents
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from paper_ros.geometry import outline as outline_mod
from paper_ros.io.checkpoint import CheckpointError, load, save
from paper_ros.io.scenario import load_scenario
from paper_ros.ros.conversions import handles_from_msg, sound_events_to_msg
from paper_ros.ros.diagnostics import ERROR, OK, WARN, StatusPublisher, counters
from paper_ros.ros.mesh_msgs import markers_cdr, mesh_message
from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.topics import HANDLES, MARKERS, MESH, SOUND_EVENTS, STATE_QOS
from paper_ros.run.core_run import make_sheet
from paper_ros.run.frame import FrameBuilder
from paper_ros.run.warm_up import warm_up_session
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.sheet import HandleError, Sheet
from paper_ros.sound.config import DETECTION_FIELDS, SoundConfig


class SimulationNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_simulation", context=context, **params)
        scenario = self.param("scenario", "", "take the sheet (outline, paper, parameters, creases) from this scenario")
        sc = None
        if scenario:

            sc = load_scenario(scenario)
        # The scenario's sheet settings are the defaults; ROS parameters set explicitly win.
        base = {"paper": sc.sheet.paper, "seed": sc.seed, **sc.sheet.params} if sc else {}
        values = {}
        for f in fields(SheetConfig):
            values[f.name] = self.param(f.name, base.get(f.name, getattr(SheetConfig, f.name)), "sheet core parameter")
        width = float(self.param("width", 0.10, "sheet width (m) when no scenario"))
        height = float(self.param("height", 0.10, "sheet height (m) when no scenario"))
        self.lockstep = self.param("lockstep", False, "one step per handle message")
        rate = float(self.param("rate", 0.0, "steps per second in timer mode (0: 1/frame_dt)"))
        self.frame_id = self.param("frame_id", "world", "world frame")
        markers_rate = float(self.param("markers_rate", 0.0, "MarkerArrays per simulated second (0: every frame); "
                                        "none while nobody subscribes"))
        self.workspace = float(self.param("workspace_bound", 2.0, "largest |position| accepted (m)"))
        self.max_speed = float(self.param("max_handle_speed", 20.0, "largest handle speed accepted (m/s)"))
        diag_period = float(self.param("diagnostics_period", 1.0, "seconds between /diagnostics reports"))
        if not diag_period > 0:
            raise ValueError(f"simulation node: diagnostics_period must be > 0, got {diag_period}")
        outline = sc.sheet.outline if sc else outline_mod.rectangle(width, height)
        self.cfg = SheetConfig.from_dict(values)
        if not markers_rate >= 0:
            raise ValueError(f"simulation node: markers_rate must be >= 0, got {markers_rate}")
        self.markers_every = max(1, round(1.0 / (markers_rate * self.cfg.frame_dt))) if markers_rate > 0 else 1
        self.markers_published = 0
        sound = {k: self.param(k, getattr(SoundConfig, k), "sound event detection (Sec. 4.3.2)")
                 for k in DETECTION_FIELDS}
        self.sound_cfg = SoundConfig.from_dict(sound)
        self.sound = self.sound_cfg.sound
        if self.lockstep:
            Sheet.warm_up()  # JIT before the first frame (seconds only on a fresh install)
        else:                # live: every kernel a session meets loaded now, not mid-session
            self.get_logger().info(f"kernels loaded in {warm_up_session():.1f} s")
        self.checkpoint = self.param("checkpoint", "", "save the sheet here (empty: never)")
        self.checkpoint_interval = float(self.param("checkpoint_interval", 1.0, "s between checkpoints (0: every frame)"))
        resume = self.param("resume", "clean", "'clean' (a new sheet) or 'checkpoint' (the saved one)")
        if resume not in ("clean", "checkpoint"):
            raise ValueError(f"simulation node: resume must be 'clean' or 'checkpoint', got {resume!r}")
        if self.checkpoint_interval < 0:
            raise ValueError(f"simulation node: checkpoint_interval must be >= 0, got {self.checkpoint_interval}")
        if resume == "checkpoint" and not self.checkpoint:
            raise ValueError("simulation node: resume: checkpoint needs the 'checkpoint' path")
        self.sheet, self.resume_error = None, ""
        if resume == "checkpoint":
            try:
                self.sheet = load(self.checkpoint, outline)
                self.get_logger().info(f"resumed from {self.checkpoint} at frame {self.sheet.frame}")
            except CheckpointError as exc:
                self.resume_error = str(exc)
                self.get_logger().error(f"cannot resume, starting with a clean sheet: {exc}")
        if self.sheet is None:
            self.sheet = make_sheet(outline, self.cfg)
            for a, b, angle in (sc.sheet.creases if sc else []):
                self.sheet.add_crease(a, b, angle)
        self.frames = FrameBuilder(self.sheet, self.sound_cfg)
        self._saved_at = -1.0
        self.mesh_pub = self.create_publisher(PaperMesh, MESH, STATE_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, MARKERS, STATE_QOS)
        self.sound_pub = self.create_publisher(SoundEvents, SOUND_EVENTS, STATE_QOS)
        self.sound_events = 0     # events published so far
        # Timer mode keeps only the newest pose (best effort, depth 1: a pose superseded is worth nothing): a flood of
        # handle messages is dropped in DDS, not queued; the drops show as sequence gaps.
        handle_qos = STATE_QOS if self.lockstep else QoSProfile(
            depth=1, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
        self._handle_sub = self.create_subscription(Handles, HANDLES, self._on_handles, handle_qos)
        self._last_seq = None
        self.received = 0         # handle messages taken off the wire
        self.processed = 0        # handle messages applied or rejected (timer mode: not the skipped ones)
        self.rejected: dict[str, int] = {}
        self.skipped = 0          # timer mode: handle messages superseded before a step (sequence gaps too)
        self.published = 0
        self._pending: Handles | None = None
        self.handle_age_ms: deque = deque(maxlen=1000)
        self._last_stamp_ns = -1
        self._last_pos: dict[str, np.ndarray] = {}
        self.last_report = None
        self.steps_failed = 0     # steps rolled back to the last good state
        self.held_moves = 0       # steps whose handles stopped short of taking the sheet through itself
        self.last_fault = ""
        self._marks = (0, 0, 0)   # (steps_failed, rejections, held_moves) at the last diagnostics report
        self.done = False
        self.status = StatusPublisher(self, "paper_ros: simulation", self._status, diag_period)
        self.get_logger().info(f"sheet: {len(self.sheet.X)} vertices, {len(self.sheet.mesh.F)} triangles, "
                               f"paper {self.cfg.paper}" + (" (lockstep)" if self.lockstep else ""))
        if not self.lockstep:
            self.create_timer(1.0 / (rate or 1.0 / self.cfg.frame_dt), self._tick)

    # consumer / producer counters for the harness
    def message_count(self, topic: str) -> int:
        return self.received if topic == HANDLES else 0

    def published_count(self, topic: str) -> int:
        if topic == SOUND_EVENTS:
            return self.published if self.sound else 0
        if topic == MARKERS:
            return self.markers_published
        return self.published if topic == MESH else 0

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.log_rejection(reason, f"rejected handle message ({reason}): {detail}")

    def _check(self, msg: Handles) -> bool:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if msg.header.frame_id and msg.header.frame_id != self.frame_id:
            self._reject("frame", f"frame_id {msg.header.frame_id!r}, expected {self.frame_id!r}")
            return False
        if stamp < self._last_stamp_ns:
            self._reject("stale", f"stamp {stamp} ns older than the last accepted {self._last_stamp_ns} ns")
            return False
        dt = max((stamp - self._last_stamp_ns) * 1e-9, self.cfg.frame_dt) if self._last_stamp_ns >= 0 else None
        for h in msg.handles:
            p = h.target.position
            pos = np.array([p.x, p.y, p.z])
            if not np.all(np.isfinite(pos)):
                self._reject("non-finite", f"handle {h.id!r}")
                return False
            if np.max(np.abs(pos)) > self.workspace:
                self._reject("workspace", f"handle {h.id!r} at {np.round(pos, 3).tolist()} m")
                return False
            last = self._last_pos.get(h.id)
            if dt is not None and last is not None and h.grip and \
                    np.linalg.norm(pos - last) / dt > self.max_speed:
                self._reject("speed", f"handle {h.id!r} jumped {np.linalg.norm(pos - last):.3f} m in {dt:.4f} s")
                return False
        return True

    def _apply(self, msg: Handles) -> bool:
        self.processed += 1
        if not self._check(msg):
            return False
        try:
            handles = handles_from_msg(msg)
            self.sheet.set_handles(handles)
        except HandleError as exc:
            self._reject("handle", str(exc))
            return False
        self._last_stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        for h in handles:
            self._last_pos[h.id] = h.position.copy()
        return True

    def _on_handles(self, msg: Handles) -> None:
        self.received += 1
        if not self.lockstep and self._last_seq is not None and msg.sequence > self._last_seq + 1:
            self.skipped += msg.sequence - self._last_seq - 1      # superseded in the reader's history
        self._last_seq = msg.sequence
        if self.lockstep:
            self._apply(msg)
            self._step()
        else:
            if self._pending is not None:
                self.skipped += 1
            self._pending = msg

    def _take_newest(self) -> None:
        """Take what the reader holds now, whether or not the executor got to it: when a step
        runs late the executor serves the timer first, and the pose would wait a frame or more."""
        with self._handle_sub.handle:
            while (got := self._handle_sub.handle.take_message(Handles, False)) is not None:
                self._on_handles(got[0])

    def _tick(self) -> None:
        self._take_newest()
        msg = None
        if self._pending is not None:
            msg, self._pending = self._pending, None
            if not self._apply(msg):
                msg = None
        self._step()
        if msg is not None:
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            self.handle_age_ms.append((self.get_clock().now().nanoseconds - stamp) * 1e-6)

    def _step(self) -> None:
        report = self.sheet.step()
        self.last_report = report
        if report.held_moves:
            self.held_moves += report.held_moves
            self.get_logger().warning(f"frame {report.frame}: the handles would take the sheet through "
                                      "itself; held short of it", throttle_duration_sec=1.0)
        if not report.ok:
            self.steps_failed += 1
            self.last_fault = f"frame {report.frame}: {report.reason}"
            self.get_logger().error(f"frame {report.frame}: step rejected, kept the last good state: "
                                    f"{report.reason}", throttle_duration_sec=1.0)
            self.status.now()
        ns = round(report.frame * self.cfg.frame_dt * 1e9)
        stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        frame = self.frames.frame(report)
        self.mesh_pub.publish(mesh_message(frame.sheet, stamp, self.frame_id))
        if report.frame % self.markers_every == 0 and self.marker_pub.get_subscription_count() > 0:
            self.marker_pub.publish(markers_cdr(frame.sheet, stamp, self.frame_id))
            self.markers_published += 1
        self._maybe_checkpoint()
        if frame.sound_error:
            self.get_logger().error(f"frame {report.frame}: sound events skipped: {frame.sound_error}",
                                    throttle_duration_sec=1.0)
        if self.sound:
            self.sound_pub.publish(sound_events_to_msg(frame.events, report.frame, self.cfg.frame_dt, stamp,
                                                       self.frame_id))
            self.sound_events += len(frame.events)
        self.published += 1

    def _maybe_checkpoint(self, force: bool = False) -> None:
        if not self.checkpoint:
            return
        now = self.get_clock().now().nanoseconds * 1e-9
        if not force and self._saved_at >= 0 and now - self._saved_at < self.checkpoint_interval:
            return
        try:
            save(self.checkpoint, self.sheet)
            self._saved_at = now
        except OSError as exc:
            self.get_logger().error(f"checkpoint to {self.checkpoint} failed: {exc}", throttle_duration_sec=5.0)

    def finish(self) -> None:
        self._maybe_checkpoint(force=True)

    def _status(self):
        rejected = sum(self.rejected.values())
        failed_new, rejected_new = self.steps_failed - self._marks[0], rejected - self._marks[1]
        held_new = self.held_moves - self._marks[2]
        self._marks = (self.steps_failed, rejected, self.held_moves)
        if self.resume_error:
            level, text = ERROR, f"could not resume, started clean: {self.resume_error}"
            self.resume_error = ""
        elif failed_new:
            level, text = ERROR, f"{failed_new} step(s) rolled back to the last good state; last: {self.last_fault}"
        elif rejected_new:
            level, text = WARN, f"{rejected_new} handle message(s) rejected"
        elif held_new:
            level, text = WARN, f"{held_new} step(s) held the handles short of taking the sheet through itself"
        else:
            level, text = OK, "stepping"
        r, sheet = self.last_report, self.sheet
        values = {"frame": r.frame if r else -1, "steps_failed": self.steps_failed, "last_fault": self.last_fault,
                  "held_moves": self.held_moves,
                  "handle_messages": self.received, "skipped": self.skipped, "published": self.published,
                  "vertices": len(sheet.X), "triangles": len(sheet.mesh.F),
                  "newton_iterations": r.newton_iterations if r else 0, **counters("rejected", self.rejected)}
        if self.handle_age_ms:
            age = np.asarray(self.handle_age_ms)
            values.update({"handle_age_ms/p50": round(float(np.median(age)), 2),
                           "handle_age_ms/p99": round(float(np.percentile(age, 99)), 2)})
        return level, text, values



def main(args=None) -> int:
    return run_node(SimulationNode, args)
