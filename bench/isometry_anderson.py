"""Experiment: how far the isometric projection gets in N rounds, plain and with
Anderson acceleration (Peng et al. 2018) of its local–global fixed point.

Runs a scenario through the sheet core and, every ``--every`` frames, projects
the state as the geometric layer would (handle-held vertices fixed) with
``--rounds`` rounds each way, printing c_mean % (Table 2.4's measure) before
and after. The plain rounds are IsometricProjection.project; the accelerated
ones mix the last ``--window`` rounds' outputs by the least-squares
combination of their residuals and keep the mix only where it lowers the
projection's objective Σ_e (|x_b − x_a| − l̄_e)² + μ|x − x⁰|² below the plain
round's (else the plain round, history reset). Nothing of this is used by
the simulation; it measures a lead. JSON on the last line.

    .venv/bin/python bench/isometry_anderson.py [--scenario progressive_crumple] [--rounds 4 8 20]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.sheet.geometric.isometry import IsometricProjection, _scatter_targets  # noqa: E402
from paper_ros.sheet.sheet import length_measures  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"


def objective(iso: IsometricProjection, X: np.ndarray, X0: np.ndarray, free: np.ndarray) -> float:
    d = X[iso.edges[:, 1]] - X[iso.edges[:, 0]]
    return float(np.sum((np.linalg.norm(d, axis=1) - iso.rest) ** 2) + iso.mu * np.sum((X[free] - X0[free]) ** 2))


def project_anderson(iso: IsometricProjection, X: np.ndarray, fixed: np.ndarray, rounds: int,
                     window: int) -> np.ndarray:
    X0 = np.ascontiguousarray(X, float)
    X = X0.copy()
    fac = iso._factor(fixed)
    free = np.nonzero(~fixed)[0]
    acc = np.empty_like(X)
    _scatter_targets(np.where(fixed[:, None], X, 0.0), iso.edges, np.zeros(0), acc)
    rhs0 = iso.mu * X0[free] - acc[free]

    def plain(x):                         # one local–global round from free positions x
        X[free] = x
        _scatter_targets(X, iso.edges, iso.rest, acc)
        return fac.solve(acc[free] + rhs0)

    x, xs, gs = X[free].copy(), [], []
    for _ in range(rounds):
        g = plain(x)
        xs, gs = (xs + [x.ravel()])[-(window + 1):], (gs + [g.ravel()])[-(window + 1):]
        mix = g
        if len(xs) > 1:
            R = np.array(gs) - np.array(xs)
            gamma = np.linalg.lstsq(np.diff(R, axis=0).T, R[-1], rcond=None)[0]
            mix = (gs[-1] - np.diff(np.array(gs), axis=0).T @ gamma).reshape(g.shape)
        X[free] = mix
        e_mix = objective(iso, X, X0, free)
        X[free] = g
        if e_mix <= objective(iso, X, X0, free):
            x = mix
        else:
            x, xs, gs = g, [], []
    X[free] = x
    return X


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="progressive_crumple")
    ap.add_argument("--rounds", type=int, nargs="+", default=[4, 8, 20])
    ap.add_argument("--every", type=int, default=40)
    ap.add_argument("--window", type=int, default=5)
    a = ap.parse_args()
    core = pin_to_one_core()
    rows = []

    def c_mean(mesh, X) -> float:
        return round(100 * length_measures(mesh.edge_strain(X))[0], 3)

    def on_frame(k, s, r):
        if k % a.every != a.every // 2:
            return
        m, fixed = s.mesh, s.held_mask()
        iso = IsometricProjection(m.edges, m.rest_length, len(m.P), s.cfg.isometry_weight)
        row = {"frame": k, "c_mean_pct": c_mean(m, s.X)}
        for n in a.rounds:
            row[f"plain_{n}"] = c_mean(m, iso.project(s.X, fixed, n, tol=0.0))
            row[f"anderson_{n}"] = c_mean(m, project_anderson(iso, s.X, fixed, n, a.window))
        rows.append(row)
        print(row, file=sys.stderr, flush=True)

    run_scenario(SCENARIOS / f"{a.scenario}.yaml", on_frame=on_frame)
    print(json.dumps({"bench": "isometry_anderson", "machine": machine(core), "scenario": a.scenario,
                      "window": a.window, "rows": rows}))


if __name__ == "__main__":
    main()
