"""numerics.pin(): the same floating-point code paths on every x86-64 CPU (see paper_ros/numerics.py)."""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

from paper_ros import numerics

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
    out = subprocess.run([sys.executable, "-c", code + "\nimport json; from paper_ros import numerics; "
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
