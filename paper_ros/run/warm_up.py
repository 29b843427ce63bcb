"""Load every kernel a live session uses before its first frame is due.

numba loads a kernel from its on-disk cache on the kernel's first call,
10–20 ms each. Sheet.warm_up's two steps of a tiny sheet reach about half of
them; the rest (crumpling's remeshing, tearing, sound event analysis) would
load in the middle of a live session, the first time a sheet crumples or
tears, and hold that frame up. ``warm_up_session`` plays the first
WARM_FRAMES frames of WARM_SCENARIO (a coupled crumple-and-tear) through the
sheet and the sound event analysis: after it, crumple_tear, tear_junction
and free_play load 8 more kernels instead of 39. A fresh sheet and event
source of its own: nothing of it reaches the session's state.
"""
from __future__ import annotations

import time

from paper_ros.run.core_run import run_scenario
from paper_ros.run.frame import sound_surface, tear_advances
from paper_ros.runtime.paths import scenario_path
from paper_ros.sheet.frame import snapshot
from paper_ros.sheet.sheet import Sheet
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.frame_events import SoundEventSource

WARM_SCENARIO = "tear_junction"
WARM_FRAMES = 60


def warm_up_session() -> float:
    """Sheet.warm_up, then WARM_FRAMES frames of WARM_SCENARIO with their sound events.
    Returns the seconds it took."""
    t0 = time.perf_counter()
    Sheet.warm_up()
    source = SoundEventSource(SoundConfig())

    def on_frame(k, sheet, report) -> None:
        snap = snapshot(sheet, report)
        source.frame(sound_surface(snap), tear_advances(snap))

    run_scenario(scenario_path(WARM_SCENARIO), frames=WARM_FRAMES, on_frame=on_frame)
    return time.perf_counter() - t0
