"""Where numba keeps its compiled kernels: one directory per version of our source.

numba's on-disk cache (``cache=True``) checks only the source file of the
function it compiled. A kernel that calls a kernel of another module (the
assembly calls bending's dihedral gradient, the solver the stretching
Hessian, ...) has that callee compiled into it, and an edit of the callee's
file does not invalidate it: the old code keeps running until the caller's
file changes too (a bending fix then does not take effect).

``use()`` points ``NUMBA_CACHE_DIR`` at ``<cache>/paper_ros/numba/<digest>``,
the digest a hash of every ``.py`` file of the package, so any edit starts a
fresh cache (one compile, then cached again) and a checkout of an older
version finds its own. It must run before numba is imported
(``paper_ros/__init__.py``); a ``NUMBA_CACHE_DIR`` the user set wins. Old
digests beyond the newest ``KEEP`` are removed.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

KEEP = 4                 # cache directories (source versions) kept side by side
PACKAGE = Path(__file__).resolve().parents[1]       # paper_ros/ (this file is in runtime/)


def digest(root: Path = PACKAGE) -> str:
    """Hash of the package's Python sources (paths and contents), 16 hex digits."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def base_dir() -> Path:
    """``$XDG_CACHE_HOME`` (or ``~/.cache``) ``/paper_ros/numba``."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "paper_ros" / "numba"


def use() -> str | None:
    """Set NUMBA_CACHE_DIR for this source version (unless set); returns the directory in force."""
    if "NUMBA_CACHE_DIR" in os.environ:
        return os.environ["NUMBA_CACHE_DIR"]
    try:
        base = base_dir()
        here = base / digest()
        here.mkdir(parents=True, exist_ok=True)
        os.utime(here)                                 # newest first when pruning
        _prune(base, here)
    except (OSError, RuntimeError):                    # no home or no writable cache: numba's default (__pycache__)
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(here)
    return str(here)


def _prune(base: Path, keep: Path) -> None:
    dirs = sorted((d for d in base.iterdir() if d.is_dir()), key=lambda d: d.stat().st_mtime, reverse=True)
    for d in dirs[KEEP:]:
        if d != keep:
            shutil.rmtree(d, ignore_errors=True)
