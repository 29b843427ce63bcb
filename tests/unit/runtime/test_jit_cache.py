"""numba's cache directory follows the source version (paper_ros/runtime/jit_cache.py)."""
from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from conftest import REPO
from paper_ros.runtime import jit_cache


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


SOLVE = r"""
import hashlib
import paper_ros
import numpy as np
from paper_ros.linalg.sparse_ldl import SparseSystem

side = 9                                            # a grid of vertices, each coupled to its 8 neighbours
nv = side * side
pairs = [(a, b) for a in range(nv) for b in range(nv)
         if abs(a // side - b // side) <= 1 and abs(a % side - b % side) <= 1]
rows = np.array([3 * a + i for a, b in pairs for i in range(3) for j in range(3)])
cols = np.array([3 * b + j for a, b in pairs for i in range(3) for j in range(3)])
rng = np.random.default_rng(0)
sym = {}
vals = np.array([sym.setdefault((min(r, c), max(r, c)), rng.normal()) for r, c in zip(rows, cols)])
diag, fixed, rhs = np.full(3 * nv, 60.0), np.zeros(3 * nv, bool), rng.normal(size=3 * nv)
fixed[:3] = True
idx, val = np.array([[4, 20, 21, 30]]), rng.normal(size=(1, 4, 3))
out = []
system = SparseSystem(rows, cols, nv)
out.append(system.solve(system.values_from_coo(vals), diag, fixed, rhs))
out.append(system.apply_low_rank(rhs, idx, val, 1))
print(hashlib.sha1(np.concatenate(out).tobytes()).hexdigest())
"""


SESSION = r"""
import hashlib, sys
import paper_ros
import numpy as np
from paper_ros.run.core_run import run_scenario
h = hashlib.sha1()
for name in ("crumple_tear", "progressive_crumple", "tear_unequal"):
    sheet, _ = run_scenario(f"config/scenarios/{name}.yaml", frames=40)
    h.update(np.ascontiguousarray(sheet.X).tobytes())
print(h.hexdigest())
"""


@pytest.fixture(scope="module")
def clean_cache_runs(tmp_path_factory) -> list[list[str]]:
    """SOLVE's and SESSION's hashes from two processes sharing a cache directory that
    starts empty: the first compiles every kernel, the second loads them. (One compile
    for both tests: it is the slowest thing in the suite.)"""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path_factory.mktemp("jit") / "cache")}
    script = SOLVE + "\n" + SESSION
    return [subprocess.run([sys.executable, "-c", script], cwd=REPO, env=env, capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]


def test_freshly_compiled_solvers_give_the_bits_of_the_cached_ones(clean_cache_runs):
    """A clean machine compiles every kernel on its first run and loads them after: both
    must compute the same bits, or a session's first run differs from its replays (with
    fastmath on the sparse LDLᵀ's triangular solves they do not)."""
    first, second = (run[0] for run in clean_cache_runs)
    assert len(first) == 40 and first == second


def test_a_first_run_on_a_clean_cache_is_the_session_its_replays_are(clean_cache_runs):
    """The whole step (physics, geometric layer, tearing) compiled afresh and loaded from
    the cache: the same sheets, bit for bit, 40 frames into three sessions."""
    first, second = (run[1] for run in clean_cache_runs)
    assert len(first) == 40 and first == second


def test_no_compiled_function_calls_itself():
    """numba's cache breaks recursive functions: a process that loaded a caller of one
    from the cache segfaults (pattern2d.pairwise_sum was one). So no @njit function
    in paper_ros may call itself; explicit stacks serve instead."""
    import ast

    recursive = []
    for path in sorted((REPO / "paper_ros").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and any("jit" in ast.unparse(d) for d in node.decorator_list):
                called = {c.func.id for c in ast.walk(node) if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)}
                if node.name in called:
                    recursive.append(f"{path.relative_to(REPO)}:{node.lineno} {node.name}")
    assert not recursive, recursive
