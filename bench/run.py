"""Run benchmarks and keep each one's JSON (its last line) in bench/results/NAME.json.

    .venv/bin/python bench/run.py sheet_step physics_step audio     # or: all
    .venv/bin/python bench/run.py sheet_step -- --scenarios free_play   # arguments after -- go to the bench

Each bench's own output streams through as it runs. A bench that fails, or
whose last line is not JSON, leaves its stored result as it was and makes
this command exit non-zero. scripts/bench_report.py turns the stored results
into docs/benchmarks.md.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
RESULTS = BENCH / "results"
# what ``all`` runs: the benches that need no extra packages (peers.py needs .[peers])
ALL = ["sheet_step", "physics_step", "physics_frame", "rebuild", "dense_baseline", "audio", "timeline",
       "bag_io", "contact_hessian", "contact_ipctk", "ros_latency", "realtime", "torn_lips"]


def run(name: str, extra: list[str]) -> bool:
    script = BENCH / f"{name}.py"
    if not script.is_file():
        print(f"bench/run.py: no bench named {name!r} (bench/{name}.py)", file=sys.stderr)
        return False
    print(f"== bench/{name}.py {' '.join(extra)}", flush=True)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, str(script), *extra], stdout=subprocess.PIPE, text=True)
    last = ""
    for line in proc.stdout:
        sys.stdout.write(line)
        if line.strip():
            last = line
    if proc.wait() != 0:
        print(f"bench/run.py: bench/{name}.py failed (exit {proc.returncode}); {name}.json kept as it was",
              file=sys.stderr)
        return False
    try:
        doc = json.loads(last)
    except json.JSONDecodeError:
        print(f"bench/run.py: bench/{name}.py's last line is not JSON; {name}.json kept as it was", file=sys.stderr)
        return False
    doc["command"] = " ".join([".venv/bin/python", f"bench/{name}.py", *extra])
    doc["seconds"] = round(time.perf_counter() - t0, 1)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"{name}.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"== bench/{name}.py: {doc['seconds']} s, results in bench/results/{name}.json", flush=True)
    return True


def main(argv: list[str]) -> int:
    names, extra = (argv[:argv.index("--")], argv[argv.index("--") + 1:]) if "--" in argv else (argv, [])
    if not names:
        print(__doc__)
        return 2
    if names == ["all"]:
        names = ALL
    ok = [run(n, extra) for n in names]
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
