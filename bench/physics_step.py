"""Benchmark: the physics stage (S_P) per 1/60 s frame, JSON on the last line.

Physics alone (geometric=False: a fixed S_P, the layer issue 3 benchmarks; the
whole hybrid step is bench/sheet_step.py). Scenario "two_edge_compression":
a 10 cm printer-paper sheet held along two
opposite edges (a handle on every boundary vertex of each), which come 10 %
closer over 1.5 s and are held 0.5 s; gravity and the table on. Run at the
thesis' mesh scale (~150 triangles, default densities) and on a dense mesh
(~1700 triangles). Figures per run: median and p95 ms per frame (physics +
collisions), the physics stage alone, Newton iterations per frame, mean
edge compression max(0, (l̄−l)/l̄) (c_mean_pct, Table 2.4), mean |l−l̄|/l̄
(strain_mean_pct) and share of edges compressed > 1 % (n_comp_pct) at the
end, out-of-plane rise of the middle.

    .venv/bin/python bench/physics_step.py [--frames N]

The process pins itself to one core (the last one it may use).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.handles import HandleState
from paper_ros.sheet.sheet import Sheet

W = 0.10


def edge_handles(sheet: Sheet, closer: float) -> list[HandleState]:
    P = sheet.mesh.P
    out = []
    for v in np.nonzero((P[:, 0] < 1e-9) | (P[:, 0] > W - 1e-9))[0]:
        side = 1.0 if P[v, 0] < W / 2 else -1.0
        out.append(HandleState(f"e{v}", P[v].copy(), np.array([P[v, 0] + side * closer, P[v, 1], 0.0005])))
    return out


def run(name: str, cfg: SheetConfig, frames: int) -> dict:
    sheet = Sheet.rectangle(W, W, cfg)
    sheet.X[:, 2] += 1e-4 * np.sin(np.pi * sheet.mesh.P[:, 0] / W)  # a real sheet's imperfection
    ramp = int(frames * 0.75)
    # Warm-up: numba compiles (or loads its cache) on the first steps of a fresh sheet.
    warm = Sheet.rectangle(W, W, cfg)
    warm.set_handles(edge_handles(warm, 0.0))
    for _ in range(3):
        warm.step()
    total, physics, iters = [], [], []
    for k in range(frames):
        sheet.set_handles(edge_handles(sheet, 0.05 * W * min(k / ramp, 1.0)))
        t0 = time.perf_counter()
        r = sheet.step()
        total.append((time.perf_counter() - t0) * 1e3)
        physics.append(r.stages_ms["physics_ms"])
        iters.append(r.newton_iterations)
        if not r.ok:
            raise RuntimeError(f"{name}: frame {k} failed: {r.reason}")
    strain = sheet.mesh.edge_strain(sheet.X)
    mid = np.abs(sheet.mesh.P[:, 0] - W / 2) < 0.2 * W
    return {
        "scenario": name, "triangles": int(len(sheet.mesh.F)), "vertices": int(len(sheet.X)), "frames": frames,
        "median_ms": round(float(np.median(total)), 3), "p95_ms": round(float(np.percentile(total, 95)), 3),
        "stages": {"physics_ms": round(float(np.median(physics)), 3),
                   "collisions_ms": round(float(np.median(np.array(total) - np.array(physics))), 3)},
        "newton_iterations_mean": round(float(np.mean(iters)), 2),
        "c_mean_pct": round(100 * float(np.mean(np.maximum(-strain, 0.0))), 4),
        "strain_mean_pct": round(100 * float(np.mean(np.abs(strain))), 4),
        "n_comp_pct": round(100 * float(np.mean(strain < -0.01)), 3),
        "rise_mm": round(1000 * float(np.max(sheet.X[mid, 2]) - 0.0005), 2),
    }


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo): machines of one kind differ, and so do their figures."""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine(core: int) -> dict:
    """The "machine" record of the benchmark convention (design.md)."""
    from paper_ros.runtime import numerics
    return {"cpu": platform.processor() or platform.machine(), "cpu_model": cpu_model(), "cores": os.cpu_count(),
            "python": platform.python_version(), "threads": 1, "pinned_core": core,
            "numerics_pinned": numerics.status()["pinned"]}


def pin_to_one_core() -> int:
    """Run on one core, as the target states (the figure is per core)."""
    core = max(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {core})
    return core


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=120)
    args = ap.parse_args()
    core = pin_to_one_core()
    results = [
        run("two_edge_compression_thesis_scale", SheetConfig(geometric=False), args.frames),
        run("two_edge_compression_dense", SheetConfig(geometric=False, rho_bound=300.0, rho_int=85000.0),
            args.frames),
    ]
    for r in results:
        print(f"{r['scenario']:>36}: {r['triangles']:5d} triangles  median {r['median_ms']:8.3f} ms  "
              f"p95 {r['p95_ms']:8.3f} ms  physics {r['stages']['physics_ms']:.3f} ms  "
              f"Newton {r['newton_iterations_mean']}  c_mean {r['c_mean_pct']} %")
    print(json.dumps({"bench": "physics_step", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
