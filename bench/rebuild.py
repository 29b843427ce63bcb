"""S_P's rebuild from S_G, repeated: a low-noise A/B of the remeshing pipeline.

Each scenario is run once through the sheet core, keeping every frame's S_G,
S_P and state (single-piece frames). Then the rebuild that a remeshed frame
makes (Sheet.apply_layout's parts) is timed on each kept frame, in
``--rounds`` rounds; the best round's mean per frame is printed for each part:

* ``build_physical_ms``: S_P from S_G (boundary samples, lattice, the
  constrained triangulation), with the curved faces already known, as after
  the frame's retriangulation;
* ``transfer_ms``: the previous frame's S_P state carried to this frame's
  new S_P (exact matches, Catmull–Rom along the boundary, barycentric inside);
* ``mesh_ms``: PhysicalMesh.build (topology, rest shapes, masses, hinges);
* ``solver_ms``: the implicit solver for it (the sparse system's pattern).

The whole-session medians of bench/sheet_step.py move by ±10 % or more between
runs on this VM; these move much less. Check out the other
version and run it again to compare.

    .venv/bin/python bench/rebuild.py [--scenarios NAME ...] [--rounds 5]
"""
from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.sheet.physics.frame_step import solver_params  # noqa: E402
from paper_ros.sheet.physics.integrator import ImplicitEuler  # noqa: E402
from paper_ros.sheet.geometric.physical_builder import build_physical, transfer  # noqa: E402
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
DEFAULT = ["free_play", "tear_junction", "progressive_crumple", "crumple_tear"]
PARTS = ("build_physical_ms", "transfer_ms", "mesh_ms", "solver_ms")


def kept_frames(name: str) -> tuple[list, object]:
    """(per frame: S_G copy, S_P, X, V; single-piece frames only) and the sheet at the end."""
    frames = []

    def on_frame(k, sheet, report):
        if sheet.parts is None and sheet.layer is not None:
            frames.append((copy.deepcopy(sheet.layer.sg), sheet.mesh, sheet.X.copy(), sheet.V.copy()))

    sheet, _ = run_scenario(SCENARIOS / f"{name}.yaml", on_frame=on_frame)
    return frames, sheet


def one_round(frames: list, sheet) -> dict:
    """Mean ms per frame of each rebuild part over the kept frames."""
    cfg, mat = sheet.cfg, sheet.material
    params = solver_params(sheet.cfg, sheet.material)
    sgs = [copy.deepcopy(f[0]) for f in frames]
    for sg in sgs:
        sg.curved_faces()                       # known after the frame's retriangulation
    total = dict.fromkeys(PARTS, 0.0)
    prev = frames[0]
    for sg, (_, mesh, X, V) in zip(sgs, frames):
        t0 = time.perf_counter()
        layout = build_physical(sg, cfg.rho_bound, cfg.rho_int)
        t1 = time.perf_counter()
        transfer(prev[1].P, prev[1].F, prev[2], prev[3], layout.P, prev[1].topo.boundary_loops[0])
        t2 = time.perf_counter()
        new = PhysicalMesh.build(layout.P, layout.F, mat.grammage, mat.bending_stiffness * cfg.bend_scale)
        t3 = time.perf_counter()
        ImplicitEuler(new, params)
        t4 = time.perf_counter()
        for key, dt in zip(PARTS, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            total[key] += dt
        prev = (None, mesh, X, V)
    return {k: v / len(frames) * 1e3 for k, v in total.items()}


def rebuild_ms(name: str, rounds: int) -> dict:
    frames, sheet = kept_frames(name)
    if not frames:
        raise SystemExit(f"{name}: no single-piece frame with a geometric layer to rebuild")
    best = None
    for _ in range(rounds):
        r = one_round(frames, sheet)
        best = r if best is None else {k: min(best[k], r[k]) for k in PARTS}
    out = {"scenario": name, "frames": len(frames)}
    out.update({k: round(v, 4) for k, v in best.items()})
    out["rebuild_ms"] = round(sum(best.values()), 4)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="*", default=DEFAULT)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error("--rounds must be at least 1")
    core = pin_to_one_core()
    unknown = [n for n in a.scenarios if not (SCENARIOS / f"{n}.yaml").exists()]
    if unknown:
        ap.error(f"unknown scenario(s): {', '.join(unknown)} (see {SCENARIOS})")
    rebuild_ms(a.scenarios[0], 1)               # warm-up: numba loads or compiles its kernels
    results = []
    for i, name in enumerate(a.scenarios, 1):
        r = rebuild_ms(name, a.rounds)
        results.append(r)
        print(f"[{i}/{len(a.scenarios)}] {name:22s} {r['frames']:4d} frames  rebuild {r['rebuild_ms']:.3f} ms  ("
              + ", ".join(f"{k[:-3]} {r[k]:.3f}" for k in PARTS) + ")", flush=True)
    print(json.dumps({"bench": "rebuild", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
