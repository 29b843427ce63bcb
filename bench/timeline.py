"""Benchmark: sampling a scenario's handle poses (Timeline.at), JSON on the last line.

What the script node (and core_run) pays per frame before any simulation: for
each shipped scenario, the median and p95 µs of one frame's ``Timeline.at``
over all its frames (repeated ``--repeat`` times), the handles, and how many
of them turn (a segment with a rotation: the slerp path). With
``--scipy`` the same frames through scipy's PchipInterpolator and Slerp
objects, for the A/B (same poses, bit for bit:
tests/unit/run/test_timeline_fast.py).

    .venv/bin/python bench/timeline.py [--repeat N] [--scipy]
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

from paper_ros.io.scenario import load_scenario  # noqa: E402
from paper_ros.run.timeline import HandleTrack, Timeline  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"


def _scipy_sampling(track: HandleTrack) -> None:
    """Route the track through scipy's interpolator objects (the A/B's other side)."""
    if track._pchip is not None:
        pchip = track._pchip
        track._position = lambda t, _p=pchip, _tr=track: (
            np.asarray(_p(t), dtype=float) if _tr.spec.interpolation == "cubic" else HandleTrack._position(_tr, t))
    if track._slerp is not None and track.spec.interpolation != "step":
        slerp = track._slerp
        track._orientation = lambda t, _s=slerp: _s([t]).as_quat()[0]


def run(path: Path, repeat: int, scipy: bool) -> dict:
    sc = load_scenario(path)
    tl = Timeline(sc)
    if scipy:
        for tr in tl.tracks:
            _scipy_sampling(tr)
    times = [k / sc.rate for k in range(sc.frame_count)]
    per_frame = []
    for _ in range(repeat):
        for t in times:
            t0 = time.perf_counter()
            tl.at(t)
            per_frame.append((time.perf_counter() - t0) * 1e6)
    turning = sum(1 for tr in tl.tracks if any(h is None for h in tr._held))
    return {"scenario": sc.name, "handles": len(tl.tracks), "turning_handles": turning, "frames": len(times),
            "median_us": round(float(np.median(per_frame)), 1), "p95_us": round(float(np.percentile(per_frame, 95)), 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="passes over each scenario's frames")
    ap.add_argument("--scipy", action="store_true", help="scipy's interpolator objects instead (the A/B)")
    args = ap.parse_args()
    core = pin_to_one_core()
    results = [run(p, args.repeat, args.scipy) for p in sorted(SCENARIOS.glob("*.yaml"))]
    for r in results:
        print(f"{r['scenario']:>22}: {r['handles']:2d} handles ({r['turning_handles']} turning)  "
              f"median {r['median_us']:8.1f} us  p95 {r['p95_us']:8.1f} us")
    print(json.dumps({"bench": "timeline", "sampler": "scipy" if args.scipy else "timeline",
                      "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
