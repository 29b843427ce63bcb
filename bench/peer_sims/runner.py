"""One run of one simulator on one scenario, measured: the child side of
bench/peers.py. Times only the simulator's own step; the figures are taken
between frames."""
from __future__ import annotations

import os
import time
import traceback
from pathlib import Path

import numpy as np

from paper_ros.io.scenario import load_scenario

from .common import HandleStream, Measures, Paper, grid, grid_for

SCENARIOS = Path(__file__).resolve().parents[2] / "config" / "scenarios"
WARM_FRAMES = 5   # frames left out of the timing (JIT, caches, first contacts)


def make(sim: str, scenario, stream, paper, P, F, fps, setting: dict):
    if sim == "paper_ros":
        from .ours import Ours
        return Ours(scenario, stream, paper, P, F, fps, **setting)
    if sim == "pypbd":
        from .pbd import PBD
        return PBD(scenario, stream, paper, P, F, fps, **setting)
    if sim == "newton":
        from .newton_cloth import NewtonCloth
        return NewtonCloth(scenario, stream, paper, P, F, fps, **setting)
    if sim == "pybullet":
        from .bullet import Bullet
        return Bullet(scenario, stream, paper, P, F, fps, **setting)
    raise ValueError(f"unknown simulator {sim!r}")


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def threads() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("Threads:"):
                return int(line.split()[1])
    return 0


def run(spec: dict, frames: int | None = None) -> dict:
    """Run ``spec`` {sim, scenario, fps, triangles (None: the simulator's own
    mesh), setting}; returns its figures, or {"error": ...}."""
    out = {k: spec.get(k) for k in ("sim", "scenario", "fps", "triangles", "setting", "label")}
    try:
        sc = load_scenario(SCENARIOS / f"{spec['scenario']}.yaml")
        paper = Paper.of(sc)
        w, h = np.ptp(sc.sheet.outline, axis=0)
        n = grid_for(spec["triangles"] or 200)
        P, F = grid(w, h, n)
        fps = spec["fps"]
        rss0 = rss_mb()
        if spec["sim"] == "paper_ros" and spec["setting"].get("adaptive", True):
            from paper_ros.sheet.physics.mesh import build_mesh
            P, F = build_mesh(sc.sheet.outline, 40.0, 4000.0)  # only for the handle stream's timeline
        stream = HandleStream(sc, fps, P, F)
        sim = make(spec["sim"], sc, stream, paper, P, F, fps, spec["setting"])
        out["setting_text"] = sim.setting
        n_frames = stream.frames if frames is None else min(frames, stream.frames)
        times, c_means, c_max, peak, thr = [], [], 0.0, rss_mb(), threads()
        measures = None
        for k in range(n_frames):
            t0 = time.perf_counter()
            sim.step(k, 1.0 / fps)
            times.append((time.perf_counter() - t0) * 1e3)
            X = sim.positions()
            if not np.all(np.isfinite(X)):
                raise FloatingPointError(f"non-finite positions at frame {k}")
            Pm, Fm = sim.mesh()
            if measures is None or measures.F is not Fm:
                measures = Measures(Pm, Fm, paper)
            cm, cx = measures.strain(X)
            c_means.append(cm)
            c_max = max(c_max, cx)
            peak, thr = max(peak, rss_mb()), max(thr, threads())
        t = np.array(times[WARM_FRAMES:] or times)
        X = sim.positions()
        Pm, Fm = sim.mesh()
        out.update({
            "frames": n_frames, "mesh_triangles": int(len(Fm)), "vertices": int(len(Pm)),
            "median_ms": round(float(np.median(t)), 3), "p95_ms": round(float(np.percentile(t, 95)), 3),
            "c_mean_pct": round(100 * float(np.mean(c_means)), 4),
            "c_mean_end_pct": round(100 * c_means[-1], 4), "max_edge_error_pct": round(100 * c_max, 3),
            **measures.sharpness(X),
            "failed_frames": int(sim.failed), "peak_rss_mb": round(peak, 1), "rss_added_mb": round(peak - rss0, 1),
            "threads": thr,
            "shape": {"P": np.round(Pm, 6).tolist(), "F": Fm.tolist(), "X": np.round(X, 6).tolist()},
        })
        sim.close()
    except Exception as exc:  # a peer that fails is reported, the rest still runs
        out["error"] = f"{type(exc).__name__}: {exc}"
        out["traceback"] = traceback.format_exc(limit=4)
    return out
