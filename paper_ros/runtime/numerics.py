"""The same floating-point code paths on every x86-64 machine (determinism across CPUs).

Same seed, same handle stream ⇒ same output — also on another machine of the
same kind. The sessions are chaotic where the sheet buckles (a remeshing
threshold, a buckling branch), so a last-bit difference in one sum grows
into another sheet within a few hundred frames. Three libraries pick their
code by the CPU they find at import:

- NumPy's SIMD dispatch: with AVX-512 it takes other float64 kernels (exp,
  log, trigonometry, reductions) than with AVX2;
- OpenBLAS (NumPy's and SciPy's): a kernel per CPU family (SkylakeX,
  Haswell, Zen), each summing dot products in its own order;
- numba: LLVM code for the host CPU.

``pin()`` asks all three for the AVX2 (x86-64-v3) level, which every x86-64
machine of this workplace has: NumPy's AVX-512 targets off, OpenBLAS's
Haswell kernels, numba's haswell target. It only sets variables the user has
not set (``os.environ.setdefault``), and it must run before numpy, scipy or
numba are imported: ``paper_ros/__init__.py`` calls it first thing, so any
``import paper_ros…`` does, and ``status()`` tells whether it came in time.
Without it, bags recorded on an Intel Xeon diverge on an AMD EPYC (AVX2
only) in 7 of the 12 fixture sessions, and
OpenBLAS's kernel choice alone is enough to move one of them.
Other architectures are left alone.

On every machine OpenBLAS runs one thread (``EVERYWHERE``): with more, it
splits a large enough product or factorisation (the isometric projection's
dense Cholesky of a 139-vertex S_P already) over the cores it may use and
sums in another order: crumple_tear pinned to one core and on two cores
agree bit for bit up to frame 165, then take other branches. One thread is
also the faster choice at S_P's sizes, where a thread hand-off costs more
than the work it shares.
"""
from __future__ import annotations

import os
import platform
import sys

X86_64_LEVEL = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Haswell",
    "NUMBA_CPU_NAME": "haswell",
    "NUMBA_CPU_FEATURES": "",     # haswell's own features; unset, numba would add the host's (AVX-512)
}
EVERYWHERE = {"OPENBLAS_NUM_THREADS": "1"}   # the same summation order on any number of cores
_LATE: list[str] = []     # libraries already imported when pin() ran


def _targets() -> dict[str, str]:
    level = X86_64_LEVEL if platform.machine().lower() in ("x86_64", "amd64") else {}
    return {**level, **EVERYWHERE}


def pin() -> None:
    """Set the variables of X86_64_LEVEL (x86-64 only) and EVERYWHERE that are not set yet."""
    targets = _targets()
    if not targets:
        return
    _LATE[:] = [m for m in ("numpy", "scipy", "numba") if m in sys.modules]
    for key, value in targets.items():
        os.environ.setdefault(key, value)


def status() -> dict[str, object]:
    """What is in force: each variable's value and the libraries imported before pin() ran
    (their choice was made already; the pin does not hold for them in this process)."""
    return {"machine": platform.machine(), "env": {k: os.environ.get(k) for k in _targets()},
            "imported_too_early": list(_LATE), "pinned": bool(_targets()) and not _LATE
            and all(os.environ.get(k) == v for k, v in _targets().items())}
