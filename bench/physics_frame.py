"""One frame's physics, repeated: a low-noise A/B of solver changes.

Each scenario is run through the sheet core up to a frame, then that frame's
physics (``Sheet._integrate``: every substep's Newton solve from the same
state and handle targets) is timed ``--repeat`` times in ``--rounds``
rounds; the best round's mean is printed with the Newton iterations (which
do not depend on the machine). The whole-session medians of
bench/sheet_step.py move by ±10 % between runs on this VM; this does not.
Check out the other version and run it again to compare.

    .venv/bin/python bench/physics_frame.py [--frames NAME:FRAME ...] [--repeat 40] [--rounds 5]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.io.scenario import load_scenario  # noqa: E402
from paper_ros.run.timeline import Timeline  # noqa: E402
from paper_ros.sheet.physics.frame_step import integrate  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
DEFAULT = ["twisted_strip:100", "cylinder_second_bend:120", "first_sharp_feature:100", "free_play:200"]


def frame_ms(name: str, frame: int, repeat: int, rounds: int) -> dict:
    path = SCENARIOS / f"{name}.yaml"
    sheet, _ = run_scenario(path, frames=frame)
    sc = load_scenario(path)
    sheet.set_handles(Timeline(sc).at(frame / sc.rate))
    held = sheet.held()
    X0, V0 = sheet.X.copy(), sheet.V.copy()
    stretch_k = sheet.material.stretch_stiffness * sheet.cfg.stretch_scale
    best, out = float("inf"), None
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(repeat):
            out = integrate(sheet.solver, sheet.mesh, sheet.cfg, stretch_k, X0, V0, sheet.cfg.frame_dt,
                            sheet.cfg.substeps, held)
        best = min(best, (time.perf_counter() - t) / repeat * 1e3)
    return {"scenario": name, "frame": frame, "physics_ms": round(best, 3), "newton_iterations": int(out[3]),
            "ok": bool(out[0])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", nargs="*", default=DEFAULT, help="NAME:FRAME pairs (scenario and frame)")
    ap.add_argument("--repeat", type=int, default=40)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    core = pin_to_one_core()
    results = []
    for item in a.frames:
        name, _, frame = item.partition(":")
        if not frame.isdigit():
            ap.error(f"--frames wants NAME:FRAME, got {item!r}")
        results.append(frame_ms(name, int(frame), a.repeat, a.rounds))
        print(f"{name:>24} frame {frame}: {results[-1]['physics_ms']:.3f} ms, "
              f"{results[-1]['newton_iterations']} Newton iterations", file=sys.stderr)
    print(json.dumps({"bench": "physics_frame", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
