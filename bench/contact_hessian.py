"""A/B: the self-contact Hessian as per-vertex blocks vs whole (rank-one terms by Woodbury).

For each scenario and seed, the whole session twice through the sheet core
(paper_ros.run.core_run, no ROS), ``ImplicitEuler.RANK_ONE_CONTACT`` off then
on: Newton iterations a frame (mean), median physics ms, c_mean and
strain_mean (%, means over frames), singular points and tears at the end,
rolled-back frames. One JSON object per run, then the per-scenario means
on the last line. Iterations and c_mean do not depend on
the machine's speed; the ms do.

    .venv/bin/python bench/contact_hessian.py [--scenarios NAME ...] [--seeds S ...]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.io.scenario import load_scenario  # noqa: E402
from paper_ros.sheet.physics.integrator import ImplicitEuler  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
DEFAULT = ["tear_unequal", "free_play", "progressive_crumple", "crumple_tear", "cylinder_second_bend",
           "tear_junction"]
FIGURES = ("newton_iterations_mean", "physics_ms", "c_mean_pct", "strain_mean_pct", "singular_points")


def run(name: str, seed: int, whole: bool) -> dict:
    ImplicitEuler.RANK_ONE_CONTACT = whole
    sc = dataclasses.replace(load_scenario(SCENARIOS / f"{name}.yaml"), seed=seed)
    sheet, reports = run_scenario(sc)
    return {"scenario": name, "seed": seed, "contact_hessian": "whole" if whole else "blocks",
            "newton_iterations_mean": round(float(np.mean([r.newton_iterations for r in reports])), 2),
            "physics_ms": round(float(np.median([r.stages_ms["physics_ms"] for r in reports])), 3),
            "c_mean_pct": round(100 * float(np.mean([r.c_mean for r in reports])), 3),
            "strain_mean_pct": round(100 * float(np.mean([r.strain_mean for r in reports])), 3),
            "singular_points": int(len(sheet.singular_vertices())),
            "tears": len(sheet.tearing.tears) if sheet.tearing else 0,
            "failed_frames": sum(1 for r in reports if not r.ok)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=DEFAULT)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3])
    args = ap.parse_args()
    core = pin_to_one_core()
    results = []
    total = len(args.scenarios) * len(args.seeds) * 2
    for name in args.scenarios:
        for seed in args.seeds:
            for whole in (False, True):
                r = run(name, seed, whole)
                results.append(r)
                print(json.dumps(r), flush=True)
                print(f"[{len(results)}/{total}] {name} seed {seed} {r['contact_hessian']}", file=sys.stderr)
    summary = {}
    for name in args.scenarios:
        summary[name] = {}
        for kind in ("blocks", "whole"):
            rows = [r for r in results if r["scenario"] == name and r["contact_hessian"] == kind]
            summary[name][kind] = {k: round(float(np.mean([r[k] for r in rows])), 3) for k in FIGURES}
    print(json.dumps({"benchmark": "contact_hessian", "machine": machine(core), "seeds": args.seeds,
                      "means": summary}))


if __name__ == "__main__":
    main()
