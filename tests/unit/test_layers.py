"""The layers of docs/architecture.md hold: import-linter's contracts (.importlinter)
over the package as it is, and a contract that fails when a layer imports upward."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from conftest import REPO

LINT = Path(sys.prefix) / "bin" / "lint-imports"


def lint(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(LINT), "--config", str(root / ".importlinter")], cwd=root, capture_output=True,
                          text=True, env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"})


def test_every_layer_contract_is_kept():
    r = lint(REPO)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 kept, 0 broken" in r.stdout


def test_a_core_module_that_imports_rclpy_or_an_upper_layer_breaks_its_contract(tmp_path):
    shutil.copytree(REPO / "paper_ros", tmp_path / "paper_ros", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / ".importlinter", tmp_path / ".importlinter")
    with open(tmp_path / "paper_ros" / "sheet" / "physics" / "mesh.py", "a") as f:
        f.write("\nfrom paper_ros.sheet.geometric import structure  # noqa: E402,F401\n")
    with open(tmp_path / "paper_ros" / "sound" / "bank.py", "a") as f:
        f.write("\nimport rclpy  # noqa: E402,F401\n")
    r = lint(tmp_path)
    assert r.returncode != 0
    assert "The sheet's stages import only downward BROKEN" in r.stdout
    assert "Only ros/ imports ROS BROKEN" in r.stdout
    assert "Layers import only downward KEPT" in r.stdout
