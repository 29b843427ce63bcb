"""Keyboard teleoperation of the handles, without any terminal or ROS code.

:class:`TeleopState` holds the handles and applies one key at a time;
the teleop node feeds it keys from the terminal and publishes the result.
Movement is in the world frame; rotations turn the finger's tangent plane
about the world axes.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from paper_ros.sheet.handles import HandleState

KEYMAP = """\
paper_ros teleop: move the finger handles of the sheet
---------------------------------------------------
  select handle : 1..9  (Tab: next)
  move          : w/s  +y/-y     a/d  -x/+x     r/f  +z/-z
  rotate        : i/k  pitch     j/l  yaw       u/o  roll
  grip/release  : g   (toggles the selected handle)
  step size     : +/-  (x1.25 / /1.25 for moves and turns)
  help          : h        quit: q or Ctrl-C
"""

_MOVES = {"w": (1, +1), "s": (1, -1), "a": (0, -1), "d": (0, +1), "r": (2, +1), "f": (2, -1)}
_TURNS = {"u": (0, +1), "o": (0, -1), "i": (1, +1), "k": (1, -1), "j": (2, +1), "l": (2, -1)}


class TeleopState:
    """Handles under keyboard control.

    handles: initial states (ids and pattern points are kept); step: metres
    per move key; turn: radians per rotate key.
    """

    def __init__(self, handles: list[HandleState], step: float = 0.005, turn: float = 0.1):
        if not handles:
            raise ValueError("teleop needs at least one handle")
        self.handles = [h.copy() for h in handles]
        self.selected = 0
        self.step = float(step)
        self.turn = float(turn)
        self.quit = False

    @property
    def current(self) -> HandleState:
        return self.handles[self.selected]

    def apply(self, key: str) -> str | None:
        """Apply one key; returns a one-line status when something changed."""
        h = self.current
        if key in _MOVES:
            axis, sign = _MOVES[key]
            h.position[axis] += sign * self.step
            return f"{h.id}: position {np.round(h.position, 4).tolist()}"
        if key in _TURNS:
            axis, sign = _TURNS[key]
            rotvec = np.zeros(3)
            rotvec[axis] = sign * self.turn
            h.orientation = (Rotation.from_rotvec(rotvec) * Rotation.from_quat(h.orientation)).as_quat()
            return f"{h.id}: orientation {np.round(h.orientation, 3).tolist()}"
        if key.isdigit() and key != "0":
            i = int(key) - 1
            if i < len(self.handles):
                self.selected = i
                return f"selected {self.current.id}"
            return None
        if key == "\t":
            self.selected = (self.selected + 1) % len(self.handles)
            return f"selected {self.current.id}"
        if key == "g":
            h.grip = not h.grip
            return f"{h.id}: {'grip' if h.grip else 'release'}"
        if key in "+=":
            self.step *= 1.25
            self.turn *= 1.25
            return f"step {self.step * 1000:.2f} mm, turn {self.turn:.3f} rad"
        if key in "-_":
            self.step /= 1.25
            self.turn /= 1.25
            return f"step {self.step * 1000:.2f} mm, turn {self.turn:.3f} rad"
        if key == "h":
            return KEYMAP
        if key in ("q", "\x03", "\x04"):
            self.quit = True
            return "quit"
        return None
