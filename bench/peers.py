"""Benchmark: paper_ros side by side with the cloth simulators a user would
pick instead — pypbd (XPBD + isometric bending), Newton on Warp's CPU device
(VBD and Style3D) and PyBullet (mass-spring cloth) — on the same scenarios,
sheet, material, frame rates and finger trajectories. JSON on the last line.

    .venv/bin/pip install -r bench/requirements-peers.txt     # or: pip install .[peers]
    .venv/bin/python bench/peers.py [--plot out/peers.png] [--reps 2] [--quick]

Scenarios (config/scenarios): edge_squeeze (two opposite edges 10 % closer
over 1 s), first_sharp_feature (then the orthogonal push), progressive_crumple.
Peers run on regular grids of ≈200 and ≈1600 triangles; ours on its own
adaptive S_G/S_P and, for reference, physics alone on the same grids. Every
simulator's fingers hold the vertices our grip rule picks on its mesh
(paper_ros.sheet.grip), moved with the finger's pose.

Each simulator (a "lane": one simulator and setting) runs in its own process
pinned to one core; lanes run A B C … A B C … ``--reps`` times, so a
drifting machine hits all alike (PyBullet and the iteration sweeps once:
time budget). The ≈1600-triangle runs cover the first two scenarios;
PyBullet runs 200 triangles, its last two scenarios at 60 fps only. Per run: median_ms and p95_ms per frame
after 5 warm-up frames (the step only), c_mean_pct (mean |l − l0|/l0 over
edges and frames), max_edge_error_pct (largest over edges and frames),
sharpness at the end (largest dihedral, fewest edges carrying 90 % of the
bending energy), zig-zag pairs (hinges of one triangle, both bent > 0.05 rad,
opposite signs), peak RSS of the process and what the run added, threads.
For the iterative peers, an error-versus-time sweep over iteration counts.
``speed_ratio`` = peer median_ms ÷ ours, per (scenario, fps), against our
adaptive sheet and against ours on the same grid.

A peer that fails to install, import or run is reported with its error; the
rest still runs.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from physics_step import machine  # noqa: E402

SCENARIOS = ["edge_squeeze", "first_sharp_feature", "progressive_crumple"]
DENSE_SCENARIOS = ["edge_squeeze", "first_sharp_feature"]   # the ≈1600-triangle runs (time budget)
FPS = [60, 30]
SWEEP = ("edge_squeeze", 60, 200)   # where the iteration sweep runs

# (lane label, simulator, setting, module it needs, resolutions, scenarios)
MAIN_LANES = [
    ("paper_ros", "paper_ros", {"adaptive": True}, None, [None], SCENARIOS),
    ("paper_ros grid", "paper_ros", {"adaptive": False}, None, [200, 1600], SCENARIOS),
    ("pypbd", "pypbd", {"iterations": 5, "substeps": 5}, "pypbd", [200, 1600], SCENARIOS),
    ("newton-vbd", "newton", {"solver": "vbd", "iterations": 5, "substeps": 5}, "newton", [200, 1600], SCENARIOS),
    ("newton-style3d", "newton", {"solver": "style3d", "iterations": 10, "substeps": 2}, "newton", [200, 1600],
     SCENARIOS),
    # PyBullet's cloth diverges at paper stiffness at every step we tried (down to 1/24 000 s); these
    # springs (×1e-4) at 1/6000 s are the stiffest it holds, and cost ~0.35 s a frame: 200 triangles,
    # and one pass (SINGLE_PASS): a 40× gap does not need a second pass to hold.
    ("pybullet", "pybullet", {"stiffness_scale": 1e-4, "substeps": 100}, "pybullet", [200], SCENARIOS),
]
SINGLE_PASS = {"pybullet", "pypbd sweep", "newton-vbd sweep", "newton-style3d sweep"}
ONE_FPS = {"pybullet": {"first_sharp_feature", "progressive_crumple"}}   # 60 fps only there (time budget)
SWEEP_LANES = [
    ("pypbd", "pypbd", [{"iterations": i, "substeps": 5} for i in (1, 2, 10, 20)], "pypbd"),
    ("newton-vbd", "newton", [{"solver": "vbd", "iterations": i, "substeps": 5} for i in (1, 2, 10)], "newton"),
    ("newton-style3d", "newton", [{"solver": "style3d", "iterations": i, "substeps": 2} for i in (2, 5, 20)],
     "newton"),
]


def lanes(quick: bool) -> list[tuple[str, str | None, list[dict]]]:
    """(label, module needed, run specs) per lane."""
    out = []
    for label, sim, setting, module, resolutions, scenarios in MAIN_LANES:
        specs = []
        for sc in scenarios[:1] if quick else scenarios:
            for fps in FPS[:1] if quick else FPS:
                if fps != FPS[0] and sc in ONE_FPS.get(label, ()):
                    continue
                for tri in resolutions:
                    if tri == 1600 and (quick or sc not in DENSE_SCENARIOS):
                        continue
                    specs.append({"label": label, "sim": sim, "scenario": sc, "fps": fps, "triangles": tri,
                                  "setting": setting})
        out.append((label, module, specs))
    if not quick:
        sc, fps, tri = SWEEP
        for label, sim, settings, module in SWEEP_LANES:
            out.append((label + " sweep", module, [{"label": label, "sim": sim, "scenario": sc, "fps": fps,
                                                    "triangles": tri, "setting": s, "sweep": True}
                                                   for s in settings]))
    return out


def available(module: str | None) -> str | None:
    """None if ``module`` imports in a child process, else why not."""
    if module is None:
        return None
    r = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True, text=True, timeout=300)
    return None if r.returncode == 0 else (r.stderr.strip().splitlines() or ["import failed"])[-1]


def run_lane(specs: list[dict], timeout: float) -> list[dict]:
    """Run a lane's specs in a child process pinned to one core; one result per spec."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--lane", json.dumps(specs)]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return [{**s, "error": f"lane timed out after {timeout:.0f} s"} for s in specs]
    got = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    if len(got) < len(specs):
        why = (r.stderr.strip().splitlines() or [f"exit {r.returncode}"])[-1]
        got += [{**s, "error": f"lane process died (exit {r.returncode}): {why}"} for s in specs[len(got):]]
    return got


def lane_main(specs: list[dict]) -> None:
    """Child side: pin, warm up, run each spec, one JSON line each."""
    core = max(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {core})
    from peer_sims.runner import run
    run({**specs[0], "scenario": "edge_squeeze", "triangles": specs[0]["triangles"] and 200}, frames=8)  # JIT
    for spec in specs:
        print(json.dumps({**spec, **run(spec)}), flush=True)


def key(r: dict) -> tuple:
    return (r["label"], json.dumps(r["setting"], sort_keys=True), r["scenario"], r["fps"], r["triangles"])


def merge(reps: list[list[dict]]) -> list[dict]:
    """One record per run: figures of the first rep, timings as the median over reps."""
    by = {}
    for rep in reps:
        for r in rep:
            by.setdefault(key(r), []).append(r)
    out = []
    for rs in by.values():
        ok = [r for r in rs if "error" not in r]
        base = dict(ok[0] if ok else rs[0])
        if ok:
            base["median_ms_reps"] = [r["median_ms"] for r in ok]
            base["median_ms"] = round(float(np.median(base["median_ms_reps"])), 3)
            base["p95_ms"] = round(float(np.median([r["p95_ms"] for r in ok])), 3)
        out.append(base)
    return out


def ratios(results: list[dict]) -> list[dict]:
    """speed_ratio = peer ms ÷ ours, per (scenario, fps, resolution): against our adaptive sheet and ours on the grid."""
    ok = [r for r in results if "error" not in r and not r.get("sweep")]
    ours = {(r["scenario"], r["fps"]): r for r in ok if r["label"] == "paper_ros"}
    grid = {(r["scenario"], r["fps"], r["triangles"]): r for r in ok if r["label"] == "paper_ros grid"}
    out = []
    for r in ok:
        if r["sim"] == "paper_ros":
            continue
        a, g = ours.get((r["scenario"], r["fps"])), grid.get((r["scenario"], r["fps"], r["triangles"]))
        out.append({"peer": r["label"], "scenario": r["scenario"], "fps": r["fps"], "triangles": r["triangles"],
                    "speed_ratio": round(r["median_ms"] / a["median_ms"], 2) if a else None,
                    "speed_ratio_same_grid": round(r["median_ms"] / g["median_ms"], 2) if g else None,
                    "c_mean_ratio": round(r["c_mean_pct"] / a["c_mean_pct"], 2) if a and a["c_mean_pct"] else None})
    return out


def table(results: list[dict]) -> str:
    rows = [f"{'simulator':<16} {'scenario':<20} {'fps':>3} {'tris':>5} {'median':>8} {'p95':>8} {'c_mean%':>8} "
            f"{'maxerr%':>8} {'maxθ':>5} {'90%E':>5} {'zigzag':>7} {'RSS+':>6}"]
    for r in sorted(results, key=lambda r: (r.get("sweep", False), r["scenario"], -r["fps"], r["label"],
                                            r["triangles"] or 0)):
        name = r["label"] + (f" it{r['setting'].get('iterations')}" if r.get("sweep") else "")
        if "error" in r:
            rows.append(f"{name:<16} {r['scenario']:<20} {r['fps']:>3} {r['triangles'] or '-':>5}  ERROR {r['error']}")
            continue
        rows.append(f"{name:<16} {r['scenario']:<20} {r['fps']:>3} {r['mesh_triangles']:>5} {r['median_ms']:>8.2f} "
                    f"{r['p95_ms']:>8.2f} {r['c_mean_pct']:>8.3f} {r['max_edge_error_pct']:>8.2f} "
                    f"{r['max_dihedral_rad']:>5.2f} {r['edges_90pct_bending']:>5} "
                    f"{r['zigzag_pairs']:>3}/{r['bent_pairs']:<3} {r['rss_added_mb']:>6.0f}")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=2, help="interleaved passes over all lanes (default 2)")
    ap.add_argument("--quick", action="store_true", help="edge_squeeze at 60 fps on 200 triangles only, no sweep")
    ap.add_argument("--plot", type=Path, help="write the error-vs-time plot here (and *_shapes.png beside it)")
    ap.add_argument("--lane-timeout", type=float, default=900.0)
    ap.add_argument("--lane", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.lane:
        return lane_main(json.loads(args.lane))
    t_start = time.time()
    plan = lanes(args.quick)
    missing = {m: available(m) for m in {m for _, m, _ in plan if m}}
    for m, why in missing.items():
        if why:
            print(f"peer {m} unavailable: {why} (pip install -r bench/requirements-peers.txt)", file=sys.stderr)
    reps = []
    for rep in range(args.reps):
        results = []
        for label, module, specs in plan:
            if module and missing.get(module):
                results += [{**s, "error": f"not installed: {missing[module]}"} for s in specs]
                continue
            if rep > 0 and label in SINGLE_PASS:
                continue
            t0 = time.time()
            got = run_lane(specs, args.lane_timeout)
            print(f"[rep {rep + 1}/{args.reps}] {label:<22} {len(specs):>2} runs  {time.time() - t0:6.1f} s  "
                  f"({time.time() - t_start:6.0f} s so far)", file=sys.stderr, flush=True)
            results += got
        reps.append(results)
    results = merge(reps)
    shapes = {key_str(r): r.pop("shape") for r in results if "shape" in r}
    for r in results:
        r.pop("traceback", None)
    for rep in reps:
        for r in rep:
            r.pop("shape", None)
    print(table(results), file=sys.stderr)
    if args.plot:
        from peer_sims.plot import plot
        plot(results, shapes, args.plot)
        print(f"wrote {args.plot} and {args.plot.with_name(args.plot.stem + '_shapes.png')}", file=sys.stderr)
    print(json.dumps({"bench": "peers", "machine": {**machine(max(os.sched_getaffinity(0))), "threads": "see runs"},
                      "date": time.strftime("%Y-%m-%d"), "reps": args.reps,
                      "wall_s": round(time.time() - t_start, 1),
                      "peers_missing": {m: w for m, w in missing.items() if w},
                      "speed_ratios": ratios(results), "results": results}))


def key_str(r: dict) -> str:
    return f"{r['label']}|{r['scenario']}|{r['fps']}|{r['triangles']}|{json.dumps(r['setting'], sort_keys=True)}"


if __name__ == "__main__":
    main()
