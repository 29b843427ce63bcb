"""Benchmark: audio synthesis speed, event latency, bank memory, event detection cost; JSON on the last line.

* ``realtime_factor``: seconds of audio produced per second of compute, with
  ``resonators`` = 1, 10, 50, 500 crumpling units sounding at once
  (re-triggered as they end) and friction on every frame from the same number
  of resonators (spectra summed, iFFT, overlap-add), mono and stereo.
  Targets: ≥ 250× at 50 and ≥ 20× at 500, mono; stereo within 1.5× of mono
  (thesis ≈ 6×: 1 s of sound in ~200 ms of iFFT, Sec. 4.3.5.4).
* ``latency_chunks``: for every frame with events, the stream time from the
  frame's arrival to the publication of the chunk holding its first sample,
  in chunks (target ≤ 1), as the audio node publishes.
* ``bank_mb``: the default bank in memory (target ≤ 10 MB).
* ``detect``: per-frame cost of the event detection and resonators in the
  simulation node (``detect_ms`` median/p95) on thesis scenarios.

    .venv/bin/python bench/audio.py [--seconds 10] [--repeats 5] [--skip-detection]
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

from paper_ros.sound.config import SoundConfig  # noqa: E402
from paper_ros.sound.default_bank import default_bank  # noqa: E402
from paper_ros.sound.engine import AudioEngine  # noqa: E402
from paper_ros.sound.event_arrays import EventArrays  # noqa: E402
from paper_ros.sound.events import CRUMPLE, FRICTION, Event  # noqa: E402
from paper_ros.sound.resonators import Resonator  # noqa: E402

DT = 1.0 / 60
SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"


def resonators(n: int, rng) -> list:
    out = []
    for i in range(n):
        c = np.array([rng.uniform(0, 0.1), rng.uniform(0, 0.1), rng.uniform(0.005, 0.05)])
        nrm = rng.normal(size=3)
        out.append(Resonator(i, rng.uniform(0.02, 0.2), rng.uniform(0.0, 0.3), c, nrm / np.linalg.norm(nrm),
                             rng.uniform(0.01, 0.06), np.zeros(0, int)))
    return out


def synth(n_live: int, channels: int, seconds: float) -> dict:
    cfg = SoundConfig(channels=channels, max_voices=max(SoundConfig().max_voices, n_live))
    eng = AudioEngine(cfg)
    rng = np.random.default_rng(1)
    pool = resonators(n_live, rng)
    # The engine's work starts at add_frame: the events are built once (they are values the
    # engine never changes) and a unit that ended is re-triggered with the same event.
    # The engine reads a frame as the audio node hands it over, as arrays (a SoundEvents
    # message's layout): one per number of new units, made before the clock starts.
    crumples = [Event(CRUMPLE, 0.002, r.center, np.zeros(0, int), resonators=[r]) for r in pool]
    friction = Event(FRICTION, 0.05, pool[0].center, np.zeros(0, int), resonators=pool)
    frame_of = [EventArrays.from_events(crumples[:k] + [friction]) for k in range(n_live + 1)]
    chunk = cfg.chunk_size
    pending, latency, live = [], [], []
    frames = int(seconds / DT)
    t0 = time.perf_counter()
    for k in range(frames):
        sounding = eng.sounding(eng.known)          # frames follow each other: this one starts where events end
        new = max(n_live - sounding, 0)
        start = eng.add_frame(k, DT, frame_of[new])
        live.append(sounding + new)
        if new:
            pending.append((start, eng.known))
        while eng.available() >= chunk:
            eng.render(chunk)
            while pending and pending[0][0] < eng.rendered:
                latency.append((eng.known - pending.pop(0)[1]) / chunk)
    wall = time.perf_counter() - t0
    audio_s = eng.rendered / cfg.sample_rate
    return {"scenario": f"synthesis_{n_live}_{'stereo' if channels == 2 else 'mono'}", "resonators": n_live,
            "channels": channels, "friction": True, "live_units_mean": float(np.mean(live)),
            "audio_seconds": audio_s, "compute_seconds": wall, "realtime_factor": audio_s / wall,
            "ms_per_frame": wall / frames * 1e3, "latency_chunks": float(max(latency)) if latency else 0.0,
            "dropped_units": eng.stats["dropped_units"]}


def repeated(n_live: int, channels: int, seconds: float, repeats: int) -> dict:
    """``synth`` run ``repeats`` times: the median run, with every run's realtime factor
    (this VM's speed varies by up to 3× from one minute to the next)."""
    runs = sorted((synth(n_live, channels, seconds) for _ in range(repeats)), key=lambda r: r["realtime_factor"])
    out = dict(runs[len(runs) // 2])
    out["realtime_factor_runs"] = [round(r["realtime_factor"], 1) for r in runs]
    return out


def detection(name: str) -> dict:
    from paper_ros.run.core_run import run_scenario
    from paper_ros.sound.frame_events import SoundEventSource
    from paper_ros.run.frame import sound_surface
    from paper_ros.sheet.frame import snapshot

    src = SoundEventSource(SoundConfig())
    ms, counts = [], [0, 0]

    def on_frame(k, sheet, report):
        t = time.perf_counter()
        ev = src.frame(sound_surface(snapshot(sheet, report)))
        ms.append((time.perf_counter() - t) * 1e3)
        counts[0] += len(ev)
        counts[1] += sum(len(e.resonators) for e in ev)
    run_scenario(SCENARIOS / f"{name}.yaml", on_frame=on_frame)
    return {"scenario": f"detect_{name}", "detect_median_ms": float(np.median(ms)),
            "detect_p95_ms": float(np.percentile(ms, 95)), "events": counts[0], "resonators": counts[1],
            "frames": len(ms)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="audio per configuration run (default 10 s)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="runs per configuration; the median run is reported, with the spread (default 5)")
    ap.add_argument("--skip-detection", action="store_true", help="synthesis and bank only")
    args = ap.parse_args()
    if args.repeats < 1 or args.seconds <= 0:
        ap.error("--repeats must be >= 1 and --seconds > 0")
    core = pin_to_one_core()
    t = time.perf_counter()
    bank = default_bank(44100, 2048)
    build_s = time.perf_counter() - t
    for ch in (1, 2):                         # warm up (numba specialisations, FFTW plans, caches)
        synth(5, ch, 1.0)
    results = [repeated(n, ch, args.seconds, args.repeats) for n in (1, 10, 50, 500) for ch in (1, 2)]
    for n in (1, 10, 50, 500):
        mono, stereo = (next(r for r in results if r["resonators"] == n and r["channels"] == c) for c in (1, 2))
        stereo["stereo_cost_vs_mono"] = mono["realtime_factor"] / stereo["realtime_factor"]
    results.append({"scenario": "default_bank", "bank_mb": bank.memory_bytes() / 1e6, "build_seconds": build_s,
                    "clips": sum(len(v) for v in bank.crumple.values()), "spectra": len(bank.friction)})
    if not args.skip_detection:
        results += [detection(n) for n in ("first_sharp_feature", "cylinder_bend", "progressive_crumple")]
    for r in results:
        print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()}, file=sys.stderr)
    print(json.dumps({"bench": "audio", "machine": machine(core), "results": results}))


if __name__ == "__main__":
    main()
