"""The live warm-up (run/warm_up.py): after it, a coupled crumple-and-tear session
finds its kernels loaded, instead of loading them the first time it crumples or tears.
Run in a fresh process: in the test process earlier tests have loaded them already."""
from __future__ import annotations

import subprocess
import sys

from conftest import REPO

PROBE = """
import numba.core.dispatcher as d
from paper_ros.run.core_run import run_scenario
from paper_ros.run.frame import sound_surface, tear_advances
from paper_ros.run.warm_up import warm_up_session
from paper_ros.sheet.frame import snapshot
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.frame_events import SoundEventSource

loads, late = d.Dispatcher._compile_for_args, []
def counted(self, *a, **k):
    late.append(self.py_func.__name__)
    return loads(self, *a, **k)
{warm}
d.Dispatcher._compile_for_args = counted
src = SoundEventSource(SoundConfig())
def on_frame(k, sheet, report):
    snap = snapshot(sheet, report)
    src.frame(sound_surface(snap), tear_advances(snap))
run_scenario("config/scenarios/crumple_tear.yaml", frames=150, on_frame=on_frame)
print(len(late))
"""


def late_loads(warm: bool) -> int:
    code = PROBE.replace("{warm}", "warm_up_session()" if warm else "")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    return int(out.stdout.strip().splitlines()[-1])


def test_after_the_warm_up_a_crumple_and_tear_session_loads_few_kernels():
    cold, warm = late_loads(False), late_loads(True)
    assert cold >= 30                      # without it the session loads them as it goes
    assert warm <= 12                      # 8 here: kernels of paths the warm-up scenario does not reach
