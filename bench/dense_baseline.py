"""Benchmark: our hybrid sheet against the same solver on fixed dense meshes (Table 2.2).

The first-sharp-feature and progressive-crumple scenarios run through the
sheet core with the geometric layer at the thesis' densities, then with
physics alone on fixed meshes of rising density: scale s multiplies the
interior density (85 000·s /m²) and the boundary one by √s (300·√s /m), so
s = 1, 2, 4, … give ≈1 700, 3 400, 7 000, … triangles.

Sharpness. The largest dihedral angle of one edge falls as a fixed mesh gets
finer (the same fold spreads over more edges), so it cannot say when two
meshes look equally sharp. What does is the crease's bend radius: a hinge
that turns by θ between two triangles whose centroids are (h₁ + h₂)/3 apart
(h the triangles' heights over the edge) bends with radius (h₁ + h₂)/(3θ).
``bend_radius_mm`` is the smallest over the hinges bent more than
CREASE_RAD at the end; ours is a crease of S_P, a dense mesh's its tightest
fold. The fixed mesh is as sharp as ours at the first scale whose radius is
no larger than ours; ``speed_ratio`` there is the thesis' comparison (it
measured 147×). Where no scale run gets there, log–log lines through the
last two scales (radius and ms against triangles) give the triangle count
where it would and the ratio there, marked ``extrapolated``.

    .venv/bin/python bench/dense_baseline.py [--scenarios NAME ...] [--scales 1 2 4 8] [--frames N]

Both sides use the same Newton solver. Pinned to one core. The dense runs
take minutes; progress goes to stderr, JSON to the last line of stdout.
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
RHO_BOUND, RHO_INT = 300.0, 85000.0    # /m and /m²: the fixed mesh at scale 1 (≈1 700 triangles)
CREASE_RAD = 0.25                      # rad: a hinge bent more is part of a crease


def dense(scale: float) -> dict:
    """Sheet overrides of physics alone on a fixed mesh at density ``scale``."""
    return {"geometric": False, "rho_bound": RHO_BOUND * scale ** 0.5, "rho_int": RHO_INT * scale}


def bend_radius_mm(X: np.ndarray, hinges: np.ndarray) -> float:
    """Smallest bend radius (h₁ + h₂)/(3θ) over the hinges bent more than CREASE_RAD (mm; inf: none)."""
    theta = np.abs(dihedrals(X, hinges))
    keep = theta > CREASE_RAD
    if not keep.any():
        return float("inf")
    a, b, c, d = (X[hinges[keep, i]] for i in range(4))
    e = b - a
    le = np.linalg.norm(e, axis=1)
    h1 = np.linalg.norm(np.cross(e, c - a), axis=1) / le
    h2 = np.linalg.norm(np.cross(e, d - a), axis=1) / le
    return float(np.min((h1 + h2) / (3.0 * theta[keep])) * 1e3)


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
            "bend_radius_mm": bend_radius_mm(sheet.X, sheet.mesh.hinges),
            "sharpness_end_rad": sharp[-1], "sharpness_max_rad": max(sharp), "frames": len(reports),
            "failed_frames": sum(1 for r in reports if not r.ok)}


def equal_sharpness(ours: dict, curve: list[dict]) -> dict:
    """The first dense run as sharp as ours (bend radius no larger), or the log–log
    extrapolation through the last two runs (radius and ms against triangles)."""
    for r in curve:
        if r["bend_radius_mm"] <= ours["bend_radius_mm"]:
            return {"dense_triangles": r["triangles"], "dense_median_ms": r["median_ms"],
                    "dense_bend_radius_mm": r["bend_radius_mm"], "extrapolated": False}
    a, b = curve[-2], curve[-1]
    ln = np.log(b["triangles"] / a["triangles"])
    slope_r = np.log(b["bend_radius_mm"] / a["bend_radius_mm"]) / ln
    slope_t = np.log(b["median_ms"] / a["median_ms"]) / ln
    if not slope_r < 0:
        return {"dense_triangles": None, "dense_median_ms": None, "dense_bend_radius_mm": None,
                "extrapolated": True}
    n = b["triangles"] * (ours["bend_radius_mm"] / b["bend_radius_mm"]) ** (1.0 / slope_r)
    return {"dense_triangles": int(round(n)), "dense_median_ms": b["median_ms"] * (n / b["triangles"]) ** slope_t,
            "dense_bend_radius_mm": ours["bend_radius_mm"], "extrapolated": True}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=["first_sharp_feature", "progressive_crumple"])
    ap.add_argument("--scales", nargs="*", type=float, default=[1, 2, 4, 8],
                    help="fixed-mesh densities, × (300 /m boundary, 85 000 /m² interior) for the interior")
    ap.add_argument("--frames", type=int, default=None, help="limit the frames per scenario")
    args = ap.parse_args()
    if len(args.scales) < 2 or any(s <= 0 for s in args.scales):
        ap.error("--scales needs at least two positive densities")
    core = pin_to_one_core()
    Sheet.warm_up()
    run_scenario(SCENARIOS / "cylinder_bend.yaml", frames=20)
    results = []
    for name in args.scenarios:
        ours = timed(name, args.frames)
        print(f"{name}: ours {ours['triangles']} tris {ours['median_ms']:.2f} ms, bend radius "
              f"{ours['bend_radius_mm']:.2f} mm", file=sys.stderr, flush=True)
        curve = []
        for scale in sorted(args.scales):
            d = timed(name, args.frames, **dense(scale))
            curve.append(d)
            results.append({"scenario": name, "run": f"dense ×{scale:g}", "triangles": d["triangles"],
                            "median_ms": round(d["median_ms"], 3), "ratio": round(d["median_ms"] / ours["median_ms"], 2),
                            "bend_radius_mm": round(d["bend_radius_mm"], 3),
                            "sharpness_rad": round(d["sharpness_end_rad"], 4),
                            "sharpness_max_rad": round(d["sharpness_max_rad"], 4),
                            "frames": d["frames"], "failed_frames": d["failed_frames"]})
            print(f"  dense ×{scale:g}: {d['triangles']} tris {d['median_ms']:.1f} ms, bend radius "
                  f"{d['bend_radius_mm']:.2f} mm, sharpest {d['sharpness_end_rad']:.3f} rad",
                  file=sys.stderr, flush=True)
        eq = equal_sharpness(ours, curve)
        ratio = None if eq["dense_median_ms"] is None else round(eq["dense_median_ms"] / ours["median_ms"], 1)
        results.append({"scenario": name, "run": "hybrid (ours)", "triangles": ours["triangles"],
                        "median_ms": round(ours["median_ms"], 3), "bend_radius_mm": round(ours["bend_radius_mm"], 3),
                        "sharpness_rad": round(ours["sharpness_end_rad"], 4),
                        "sharpness_max_rad": round(ours["sharpness_max_rad"], 4),
                        "frames": ours["frames"], "failed_frames": ours["failed_frames"],
                        "equal_sharpness_triangles": eq["dense_triangles"],
                        "equal_sharpness_dense_ms": None if eq["dense_median_ms"] is None
                        else round(eq["dense_median_ms"], 1),
                        "extrapolated": eq["extrapolated"], "speed_ratio": ratio})
        print(f"  equal sharpness: {eq['dense_triangles']} tris, speed_ratio {ratio}"
              f"{' (extrapolated)' if eq['extrapolated'] else ''}", file=sys.stderr, flush=True)
    print(json.dumps({"bench": "dense_baseline", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
