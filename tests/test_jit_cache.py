"""numba's cache directory follows the source version (paper_ros/jit_cache.py)."""
from __future__ import annotations

import os
import subprocess
import sys
import time

from conftest import REPO
from paper_ros import jit_cache


def test_the_digest_changes_with_any_source_file(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sheet").mkdir(parents=True)
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "sheet" / "b.py").write_text("def f():\n    return 1\n")
    before = jit_cache.digest(pkg)
    assert jit_cache.digest(pkg) == before                       # stable
    (pkg / "sheet" / "b.py").write_text("def f():\n    return 2\n")   # a callee's file edited
    assert jit_cache.digest(pkg) != before


def test_this_process_uses_the_cache_of_its_source_version():
    assert os.environ["NUMBA_CACHE_DIR"].endswith(jit_cache.digest())


def test_a_users_own_cache_dir_wins_and_old_versions_are_pruned(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "mine")}
    out = subprocess.run([sys.executable, "-c", "import paper_ros, os; print(os.environ['NUMBA_CACHE_DIR'])"],
                         cwd=REPO, env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == str(tmp_path / "mine")
    base = tmp_path / "base"
    for k in range(jit_cache.KEEP + 3):
        (base / f"v{k}").mkdir(parents=True)
        t = time.time() - 1000 + k
        os.utime(base / f"v{k}", (t, t))
    jit_cache._prune(base, base / "v0")                          # v0 is this version's: kept though oldest
    left = sorted(d.name for d in base.iterdir())
    assert "v0" in left and len(left) == jit_cache.KEEP + 1
    assert all(f"v{k}" in left for k in range(3, jit_cache.KEEP + 3))   # the newest KEEP
