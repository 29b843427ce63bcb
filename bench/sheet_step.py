"""Benchmark: the whole sheet step (physics + S_G) per 1/60 s frame, JSON on the last line.

For each thesis scenario in config/scenarios, run through the sheet core
(paper_ros.run.core_run, no ROS): median and p95 of the whole step, the median
of each stage — physics integration, collisions, remeshing (junctions,
edge flips, compression and singular points, S_P rebuild), cone fitting,
isometry; Table 2.5's columns — plus triangles (mean over frames),
singular_points (at the end), Newton iterations, c_mean_pct and n_comp_pct
(Table 2.4: mean compression max(0, (l̄ − l)/l̄) over the edges, share of
edges compressed over 1 %, both averaged over the frames), strain_mean_pct
(mean |l − l̄|/l̄: stretch counted too); for the tearing scenarios the tearing
stage, tears, pieces and tear length per second. ``crossings``: the sheet's
self-intersections at the end of each frame (triangle pairs sharing no vertex
that intersect, counted with exact predicates: sheet/contact/crossings.py),
summed over the frames, and ``crossing_frames``, the frames with any
(target 0). Target: whole step ≤ 3 ms median.

    .venv/bin/python bench/sheet_step.py [--scenarios NAME ...] [--seeds S ...] [--skip-crossings] [--tearing]
                                         [--param KEY=VALUE ...]

``--param`` sets a sheet parameter on every scenario (the value read as YAML:
``--param tear_ref_length=0`` measures the tear test with the ring-size
scaling off).

With --tearing, every scenario runs with ``tearing: true``, and the tearing
figures (tears, pieces, ``first_tear``: the frame and candidate kind of the
first start) say which crumpling sessions tear although nothing pulls them.

With --seeds, each scenario runs once per seed (one result each, with its
"seed"): where the sheet buckles the sessions are chaotic, and one seed's
figures are one trajectory's (free_play's remeshed frames range 45–143 over
five seeds).

The process pins itself to one core (the last one it may use). The JSON's
"phase_probe" is cylinder_bend's median step run before and after the
others: this VM's speed swings up to 2× between stretches of minutes
, so compare two benchmarks only where their
probes agree, and distrust one whose before and after differ.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import yaml
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario, sheet_for  # noqa: E402
from paper_ros.io.scenario import load_scenario  # noqa: E402
from paper_ros.sheet.contact.crossings import count_crossings  # noqa: E402
from paper_ros.sheet.frame import snapshot  # noqa: E402
from paper_ros.sheet.config import SheetConfig  # noqa: E402
from paper_ros.sheet.sheet import Sheet  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"
DEFAULT = ["first_sharp_feature", "cylinder_bend", "cylinder_second_bend", "singular_unload", "twisted_strip",
           "newspaper", "free_play", "progressive_crumple", "tear_equidistant", "tear_unequal",
           "tear_junction", "crumple_tear"]
PROBE = "cylinder_bend"    # phase_probe: its median step before and after the runs (module docstring)
STAGES = {"physics_ms": ("physics_ms",), "collisions_ms": ("collisions_ms",), "tearing_ms": ("tearing_ms",),
          "remeshing_ms": ("junctions_ms", "remeshing_ms"), "cone_fitting_ms": ("cone_fitting_ms",),
          "isometry_ms": ("isometry_ms",)}


def run(name: str, seed: int | None = None, crossings: bool = True, **overrides) -> dict:
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    if seed is not None:
        sc = dataclasses.replace(sc, seed=seed)
    sheet = sheet_for(sc, **overrides)
    total, stages, tris, iters, failed, crossed = [], {k: [] for k in STAGES}, [], [], [], []

    def on_frame(k, s, r):
        if not r.ok:            # a rolled-back frame is counted and reported, not fatal
            failed.append((k, r.reason))
        if crossings:           # after the timed step: the whole surface, every piece
            f = snapshot(s, r)
            crossed.append(count_crossings(f.X, f.F))
        tris.append(len(s.mesh.F))
        iters.append(r.newton_iterations)
        for key, parts in STAGES.items():
            stages[key].append(sum(r.stages_ms.get(p, 0.0) for p in parts))

    # Time each step from the outside (set_handles included), frame by frame.
    timeline_step = sheet.step

    def timed_step(*a, **kw):
        t0 = time.perf_counter()
        r = timeline_step(*a, **kw)
        total.append((time.perf_counter() - t0) * 1e3)
        return r

    sheet.step = timed_step
    sheet, reports = run_scenario(sc, sheet=sheet, on_frame=on_frame)
    c = np.array([r.c_mean for r in reports])
    n = np.array([r.n_comp for r in reports])
    a = np.array([r.strain_mean for r in reports])
    return {
        "scenario": name, "seed": sc.seed, "frames": len(reports), "triangles": round(float(np.mean(tris)), 1),
        "median_ms": round(float(np.median(total)), 3), "p95_ms": round(float(np.percentile(total, 95)), 3),
        "stages": {k: round(float(np.median(v)), 3) for k, v in stages.items()},
        "stages_mean": {k: round(float(np.mean(v)), 3) for k, v in stages.items()},
        "remeshed_frames": int(sum(1 for r in reports if r.geometry and r.geometry.remeshed)),
        "newton_iterations_mean": round(float(np.mean(iters)), 2),
        "failed_frames": len(failed), **({"first_failure": f"frame {failed[0][0]}: {failed[0][1]}"} if failed else {}),
        "singular_points": int(len(sheet.singular_vertices())),
        **_tearing_figures(sheet, reports, sc.rate),
        "c_mean_pct": round(100 * float(c.mean()), 3), "n_comp_pct": round(100 * float(n.mean()), 3),
        "strain_mean_pct": round(100 * float(a.mean()), 3),
        **({"crossings": int(sum(crossed)), "crossing_frames": int(sum(1 for x in crossed if x))} if crossings else {}),
    }


def _tearing_figures(sheet, reports, rate: float) -> dict:
    """Tear length per second of simulated time, tears and pieces at the end (tearing scenarios)."""
    if sheet.tearing is None:
        return {}
    torn = sum(a.length for r in reports for a in r.tear_advances)
    first = next((f"frame {k} {a.test.kind}" for k, r in enumerate(reports) for a in r.tear_advances
                  if a.test is not None and a.test.kind != "tip"), None)
    return {"tears": len(sheet.tearing.tears), "pieces": int(len(set(sheet.piece_ids().tolist()))),
            "first_tear": first,
            "torn_m": round(torn, 4), "tear_m_per_s": round(torn / (len(reports) / rate), 4)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=DEFAULT)
    ap.add_argument("--seeds", nargs="*", type=int, default=None,
                    help="run each scenario once per seed (default: the scenario's own seed); the "
                         "sessions are chaotic where the sheet buckles, so one seed's figures are one trajectory's")
    ap.add_argument("--skip-crossings", action="store_true", help="do not count self-intersections (faster)")
    ap.add_argument("--tearing", action="store_true", help="every scenario with tearing on (does it tear unpulled?)")
    ap.add_argument("--param", nargs="*", default=[], metavar="KEY=VALUE",
                    help="sheet parameters set on every scenario (values read as YAML)")
    args = ap.parse_args()
    overrides = {"tearing": True} if args.tearing else {}
    for item in args.param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            ap.error(f"--param takes KEY=VALUE, got {item!r}")
        overrides[key] = yaml.safe_load(value)
    try:
        SheetConfig.from_dict(overrides)
    except (TypeError, ValueError) as e:
        ap.error(str(e))
    core = pin_to_one_core()
    Sheet.warm_up()
    run_scenario(SCENARIOS / "cylinder_bend.yaml", frames=30)     # warm the geometric layer's paths too
    probe = {"scenario": PROBE, "before_ms": run(PROBE)["median_ms"]}
    results = [run(n, s, not args.skip_crossings, **overrides) for n in args.scenarios for s in (args.seeds or [None])]
    probe["after_ms"] = run(PROBE)["median_ms"]
    for r in results:
        print(f"{r['scenario']:>22} seed {r['seed']}: {r['triangles']:6.1f} tris  median {r['median_ms']:7.3f} ms  "
              f"p95 {r['p95_ms']:8.3f} ms  {r['stages']}  S {r['singular_points']:2d}  "
              f"c_mean {r['c_mean_pct']} %  n_comp {r['n_comp_pct']} %  |strain| {r['strain_mean_pct']} %  "
              f"remeshed {r['remeshed_frames']}/{r['frames']}"
              + (f"  crossings {r['crossings']} in {r['crossing_frames']} frames" if "crossings" in r else "")
              + (f"  FAILED {r['failed_frames']} frames" if r['failed_frames'] else ""))
    print(f"phase probe: {PROBE} median {probe['before_ms']:.3f} ms before the runs, {probe['after_ms']:.3f} after")
    print(json.dumps({"bench": "sheet_step", "machine": machine(core), "phase_probe": probe, "results": results}))


if __name__ == "__main__":
    main()
