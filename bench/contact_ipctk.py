"""Benchmark: our self-contact geometry against the IPC Toolkit's (ipctk), on our
meshes; JSON on the last line.

Meshes: frames of crumpled thesis scenarios (S_P as the sheet has it), and the
same frames with every triangle split in four (midpoint subdivision) once and
twice, so that the sizes run from ~100 to ~6 000 triangles. Per mesh, the
median of 5 calls:

* ``proximity_ms``: the pairs closer than d̂ = contact_thickness at the frame:
  ours, ``contact.pairs.find_pairs`` with edge–edge pairs on (vertex–face plus
  edge–edge, what the barrier tracks for a step), against
  ``ipctk.NormalCollisions.build`` (its broad phase and distance filter for
  the same d̂), with the pair counts of both;
* ``crossing_check_ms``: is the surface self-intersecting? ours,
  ``proximity.find_crossings`` (floating-point Möller–Trumbore), against
  ``ipctk.has_intersections`` (exact predicates); ``agree`` says whether the
  two answers are the same, ``crossings_exact`` is the count of
  contact/crossings.py;
* ``ccd_ms``: the largest collision-free fraction of the step from the previous
  frame to this one, ``ipctk.compute_collision_free_stepsize`` (Tight
  Inclusion CCD; one call; we have no continuous check of our own to set
  against it).

    .venv/bin/python bench/contact_ipctk.py [--scenarios progressive_crumple crumple_tear]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

import ipctk  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.geometry.topology import edge_triangles  # noqa: E402
from paper_ros.sheet.contact.crossings import count_crossings  # noqa: E402
from paper_ros.sheet.contact.pairs import find_pairs  # noqa: E402
from paper_ros.sheet.contact.proximity import find_crossings  # noqa: E402
from paper_ros.sheet.frame import snapshot  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
REPEATS = 5


class _Mesh:
    """What find_pairs reads of S_P."""

    def __init__(self, P, F, X):
        self.P, self.F = P, F
        self.edges = edge_triangles(F, len(P))[0]
        self.rest_length = np.linalg.norm(P[self.edges[:, 0]] - P[self.edges[:, 1]], axis=1)


def subdivide(P, F, X0, X1):
    """Every triangle split in four at its edges' midpoints (pattern and both states)."""
    edges = edge_triangles(F, len(P))[0]
    n = len(P)
    mid = {(int(a), int(b)): n + k for k, (a, b) in enumerate(edges)}
    m = lambda a, b: mid[(min(a, b), max(a, b))]
    halves = lambda A: np.concatenate([A, 0.5 * (A[edges[:, 0]] + A[edges[:, 1]])])
    G = []
    for a, b, c in F.tolist():
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        G += [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
    return halves(P), np.array(G, np.int64), halves(X0), halves(X1)


def median_ms(fn, repeats: int = REPEATS) -> tuple[float, object]:
    out, ts = None, []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        ts.append((time.perf_counter() - t) * 1e3)
    return float(np.median(ts)), out


def measure(name: str, frame: int, P, F, X0, X1, cfg) -> dict:
    mesh = _Mesh(P, F, X1)
    dhat = cfg.contact_thickness
    both = dataclasses.replace(cfg, edge_contact=True)
    ours_ms, ours = median_ms(lambda: find_pairs(mesh, both, X1, dhat, float(np.max(mesh.rest_length))))
    Pf = np.asfortranarray(np.c_[P, np.zeros(len(P))])
    E32, F32 = np.asfortranarray(mesh.edges, np.int32), np.asfortranarray(F, np.int32)
    cm = ipctk.CollisionMesh(Pf, E32, F32)
    Xf, X0f = np.asfortranarray(X1), np.asfortranarray(X0)

    def ipc_pairs():
        c = ipctk.NormalCollisions()
        c.build(cm, Xf, dhat)
        return c
    ipc_ms, ipc = median_ms(ipc_pairs)
    ours_x_ms, ours_x = median_ms(lambda: find_crossings(np.ascontiguousarray(X1), F, mesh.edges))
    ipc_x_ms, ipc_x = median_ms(lambda: ipctk.has_intersections(cm, Xf))
    ccd_ms, alpha = median_ms(lambda: ipctk.compute_collision_free_stepsize(cm, X0f, Xf), 1)
    exact = count_crossings(X1, F)
    return {"scenario": f"{name}@{frame}", "triangles": int(len(F)),
            "proximity_ms": {"ours": round(ours_ms, 3), "ipctk": round(ipc_ms, 3)},
            "pairs": {"ours": int(len(ours)), "ipctk": int(len(ipc))},
            "crossing_check_ms": {"ours": round(ours_x_ms, 3), "ipctk": round(ipc_x_ms, 3)},
            "crossings_exact": int(exact), "ours_found": int(len(ours_x)),
            "ipctk_intersects": bool(ipc_x), "agree": bool(ipc_x) == bool(exact > 0),
            "ccd_ms": round(ccd_ms, 3), "ccd_step": round(float(alpha), 4)}


def frames_of(name: str, picks: int = 4) -> list:
    """(frame, P, F, X0, X1) at ``picks`` evenly spaced frames of the scenario (X0 the frame before)."""
    states = []

    def on_frame(k, sheet, report):
        f = snapshot(sheet, report)                  # every piece of a torn sheet
        states.append((k, f.P.copy(), f.F.copy(), f.X.copy(), sheet.cfg))
    run_scenario(SCENARIOS / f"{name}.yaml", on_frame=on_frame)
    out = []
    for i in np.linspace(1, len(states) - 1, picks).astype(int):
        k, P, F, X1, cfg = states[i]
        _, P0, F0, X0, _ = states[i - 1]
        if F0.shape == F.shape and np.array_equal(F0, F):     # the same S_P: a step to check
            out.append((k, P, F, X0, X1, cfg))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=["progressive_crumple", "crumple_tear", "free_play"])
    args = ap.parse_args()
    core = pin_to_one_core()
    results = []
    for name in args.scenarios:
        for k, P, F, X0, X1, cfg in frames_of(name):
            fine = (P, F, X0, X1)
            for level in ("", "_x4", "_x16"):
                if level:
                    fine = subdivide(*fine)
                results.append(measure(name + level, k, *fine, cfg))
                print(results[-1], flush=True)
    print(json.dumps({"bench": "contact_ipctk", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
