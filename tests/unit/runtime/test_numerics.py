"""numerics.pin(): the same floating-point code paths on every x86-64 CPU (see paper_ros/runtime/numerics.py)."""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

from paper_ros.runtime import numerics

X86 = platform.machine().lower() in ("x86_64", "amd64")


@pytest.mark.skipif(not X86, reason="the pin is for x86-64")
def test_the_test_process_is_pinned():
    """conftest imports paper_ros before anything loads numpy: the pin is in force here."""
    s = numerics.status()
    assert s["pinned"], s
    from numba.core import config
    from numpy._core._multiarray_umath import __cpu_features__
    assert config.CPU_NAME == "haswell" and config.CPU_FEATURES == ""
    # NumPy's AVX-512 targets are off even where the CPU has them
    assert not __cpu_features__.get("X86_V4", False) and not __cpu_features__.get("AVX512_ICL", False)


def _status_in_child(code: str, env: dict | None = None) -> dict:
    out = subprocess.run([sys.executable, "-c", code + "\nimport json; from paper_ros.runtime import numerics; "
                          "print(json.dumps(numerics.status()))"], capture_output=True, text=True, check=True,
                         env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not X86, reason="the pin is for x86-64")
def test_importing_numpy_first_is_reported_and_a_users_setting_wins():
    env = {k: v for k, v in os.environ.items() if k not in numerics.X86_64_LEVEL}
    late = _status_in_child("import numpy", env)
    assert late["imported_too_early"] == ["numpy"] and not late["pinned"]
    env["OPENBLAS_CORETYPE"] = "Zen"
    mine = _status_in_child("import paper_ros", env)
    assert mine["env"]["OPENBLAS_CORETYPE"] == "Zen" and not mine["pinned"]
    assert mine["env"]["NUMBA_CPU_NAME"] == "haswell"


_BLAS_BITS = """
import os, sys, hashlib
if sys.argv[1] == "one":
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
import paper_ros, numpy as np
from scipy.linalg import cho_factor
rng = np.random.default_rng(0)
A = rng.standard_normal((400, 400))
c, _ = cho_factor(A @ A.T + 400 * np.eye(400))
print(hashlib.sha256(np.ascontiguousarray(c).tobytes() + (A @ A).tobytes()).hexdigest())
"""


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) < 2,
                    reason="needs two cores to compare with one")
def test_blas_sums_the_same_on_one_core_and_on_all():
    """OpenBLAS threads a 400×400 Cholesky and product over the cores it may use, in another
    summation order; the pin keeps it to one thread, so a bench pinned to a core and a test
    run on all of them compute the same bits."""
    env = {k: v for k, v in os.environ.items() if k not in numerics.EVERYWHERE}

    def bits(cores: str) -> str:
        return subprocess.run([sys.executable, "-c", _BLAS_BITS, cores], capture_output=True, text=True,
                              check=True, env=env).stdout.strip()
    assert bits("all") == bits("one")
    assert _status_in_child("import paper_ros", env)["env"]["OPENBLAS_NUM_THREADS"] == "1"
