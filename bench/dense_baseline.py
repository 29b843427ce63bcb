"""Benchmark: our hybrid sheet against the same solver on a fixed dense mesh (Table 2.2).

The first-sharp-feature and progressive-crumple scenarios run twice through
the sheet core: with the geometric layer at the thesis' densities, and with
physics alone on a fixed mesh dense enough for creases of comparable
sharpness (≈1700 triangles; rho_bound 300/m, rho_int 85 000/m²). Per
scenario: median ms per frame of each, ``speed_ratio`` (dense ÷ ours; the
thesis measured 147×) and the sharpness each reaches — the largest dihedral
angle of any edge at the end (rad), and at the frame where it is largest.

    .venv/bin/python bench/dense_baseline.py [--scenarios NAME ...] [--frames N]

Both sides use the same Newton solver.

Pinned to one core. The dense runs take minutes.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario, sheet_for  # noqa: E402
from paper_ros.io.scenario import load_scenario  # noqa: E402
from paper_ros.sheet.physics.bending import dihedrals  # noqa: E402
from paper_ros.sheet.sheet import Sheet  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
DENSE = {"geometric": False, "rho_bound": 300.0, "rho_int": 85000.0}


def timed(name: str, frames: int | None, **overrides) -> dict:
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    sheet = sheet_for(sc, **overrides)
    inner = sheet.step
    times, sharp = [], []

    def step(*a, **kw):
        t0 = time.perf_counter()
        r = inner(*a, **kw)
        times.append((time.perf_counter() - t0) * 1e3)
        return r

    sheet.step = step

    def on_frame(k, s, r):
        sharp.append(float(np.max(np.abs(dihedrals(s.X, s.mesh.hinges)))))

    sheet, reports = run_scenario(sc, frames=frames, sheet=sheet, on_frame=on_frame)
    return {"median_ms": float(np.median(times)), "triangles": int(len(sheet.mesh.F)),
            "sharpness_end_rad": sharp[-1], "sharpness_max_rad": max(sharp), "frames": len(reports),
            "failed_frames": sum(1 for r in reports if not r.ok)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=["first_sharp_feature", "progressive_crumple"])
    ap.add_argument("--frames", type=int, default=None, help="limit the frames per scenario")
    args = ap.parse_args()
    core = pin_to_one_core()
    Sheet.warm_up()
    run_scenario(SCENARIOS / "cylinder_bend.yaml", frames=20)
    results = []
    for name in args.scenarios:
        ours = timed(name, args.frames)
        dense = timed(name, args.frames, **DENSE)
        r = {"scenario": name, "triangles": ours["triangles"], "dense_triangles": dense["triangles"],
             "median_ms": round(ours["median_ms"], 3), "dense_median_ms": round(dense["median_ms"], 3),
             "speed_ratio": round(dense["median_ms"] / ours["median_ms"], 2),
             "sharpness_rad": round(ours["sharpness_end_rad"], 4),
             "dense_sharpness_rad": round(dense["sharpness_end_rad"], 4),
             "sharpness_max_rad": round(ours["sharpness_max_rad"], 4),
             "dense_sharpness_max_rad": round(dense["sharpness_max_rad"], 4),
             "frames": ours["frames"], "failed_frames": ours["failed_frames"],
             "dense_failed_frames": dense["failed_frames"]}
        results.append(r)
        print(f"{name:>22}: ours {r['triangles']} tris {r['median_ms']:.2f} ms, sharpest {r['sharpness_rad']} rad | "
              f"dense {r['dense_triangles']} tris {r['dense_median_ms']:.1f} ms, sharpest "
              f"{r['dense_sharpness_rad']} rad | speed_ratio {r['speed_ratio']}")
    print(json.dumps({"bench": "dense_baseline", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
