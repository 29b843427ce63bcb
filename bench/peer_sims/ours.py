"""paper_ros itself: the hybrid sheet (S_G + S_P, its own adaptive mesh) or,
for reference, physics alone on the peers' fixed grid."""
from __future__ import annotations

import numpy as np

from paper_ros.run.core_run import sheet_for
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.sheet import Sheet

from .common import Simulator


class Ours(Simulator):
    name = "paper_ros"

    def __init__(self, scenario, stream, paper, P, F, fps, adaptive: bool = True):
        self.stream, self.adaptive = stream, adaptive
        self.setting = "hybrid S_G+S_P" if adaptive else "S_P only, fixed grid"
        if adaptive:
            self.sheet = sheet_for(scenario, frame_dt=1.0 / fps)
        else:
            values = {"paper": scenario.sheet.paper, "seed": scenario.seed, **scenario.sheet.params,
                      "frame_dt": 1.0 / fps, "geometric": False}
            self.sheet = Sheet(scenario.sheet.outline, SheetConfig.from_dict(values), pattern_mesh=(P, F))
        self.failed = 0

    def step(self, k: int, dt: float) -> None:
        # Our sheet takes the fingers themselves (tangent-plane control is its own, Sec. 2.3.1).
        self.sheet.set_handles(self.stream.timeline.at(k / self.stream.fps))
        r = self.sheet.step()
        self.failed += not r.ok

    def positions(self) -> np.ndarray:
        return self.sheet.X

    def mesh(self):
        return self.sheet.mesh.P, self.sheet.mesh.F
