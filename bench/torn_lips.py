"""Benchmark: the drawn mesh's torn lips (sheet/tearing/torn_lips.py); JSON on the last line.

Per tearing scenario, at its last frame:

* ``path_to_outline_mm``: the largest distance of a detailed path's point to
  the drawn mesh's boundary (S_P's own lips in ``sp_path_to_outline_mm``);
* ``outline_to_path_mm``: the largest distance to the nearest path of a drawn
  boundary vertex off the first outline and within 3 mm of a path;
* ``drawn_triangles`` against S_P's ``triangles``;

and over every frame with a tear, the cost of the lips' layout when it is
made again (S_P or a tear changed: ``layout_ms`` median and p95) and when it
is only placed (``placed_ms``).

    .venv/bin/python bench/torn_lips.py [--scenarios tear_unequal ...]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import paper_ros  # noqa: F401  (first: it pins the numerics before numpy loads, numerics.py)
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT))
from physics_step import machine, pin_to_one_core  # noqa: E402

from paper_ros.run.core_run import run_scenario  # noqa: E402
from paper_ros.sheet.frame import lips_layout_of, snapshot, tear_tracks  # noqa: E402
from tests.tear_paths import lip_deviation  # noqa: E402

SCENARIOS = ("tear_equidistant", "tear_unequal", "tear_junction", "crumple_tear", "two_hand_tear")


def measure(name: str) -> dict:
    layout_ms, placed_ms = [], []

    def on_frame(k, sheet, report):
        if sheet.tearing is None or not sheet.tearing.tears:
            return
        tracks = tear_tracks(sheet)
        t = time.perf_counter()
        layout = lips_layout_of(sheet, tracks)
        layout_ms.append((time.perf_counter() - t) * 1e3)
        if layout is not None:
            t = time.perf_counter()
            layout.mesh(sheet.X)
            placed_ms.append((time.perf_counter() - t) * 1e3)

    sheet, reports = run_scenario(ROOT / "config" / "scenarios" / f"{name}.yaml", on_frame=on_frame)
    frame = snapshot(sheet, reports[-1])
    outline = getattr(sheet, "first_outline", getattr(sheet, "outline", None))
    details = [t.detail for t in frame.tears]
    drawn = frame.drawn()
    to_outline, to_path = lip_deviation(drawn.P, drawn.F, details, outline)
    sp = lip_deviation(frame.P, frame.F, details, outline)
    return {"scenario": name, "tears": len(frame.tears), "triangles": int(len(frame.F)),
            "drawn_triangles": int(len(drawn.F)), "path_to_outline_mm": round(to_outline * 1e3, 3),
            "outline_to_path_mm": round(to_path * 1e3, 3), "sp_path_to_outline_mm": round(sp[0] * 1e3, 3),
            "tear_frames": len(layout_ms), "layout_median_ms": float(np.median(layout_ms)),
            "layout_p95_ms": float(np.percentile(layout_ms, 95)),
            "placed_median_ms": float(np.median(placed_ms)) if placed_ms else 0.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", nargs="*", default=list(SCENARIOS))
    args = ap.parse_args()
    core = pin_to_one_core()
    results = []
    for name in args.scenarios:
        r = measure(name)
        print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()}, file=sys.stderr)
        results.append(r)
    print(json.dumps({"bench": "torn_lips", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
