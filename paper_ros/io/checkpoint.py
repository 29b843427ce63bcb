"""Checkpoints of the simulated sheet: the whole core state (S_G, S_P,
velocities, plasticity, tears, the seeded generator, the frame count), so a
simulation node killed mid-session resumes exactly where its last checkpoint
left it.

The file is a pickle written atomically (a temporary file, fsync, rename): a
kill during a write leaves the previous checkpoint whole. A pickle runs code
when it is loaded: resume only from checkpoints your own node wrote.
"""
from __future__ import annotations

import os
import pickle
from pathlib import Path

MAGIC = "paper_ros checkpoint 1"


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: missing, unreadable, or not of this sheet."""


def save(path: str | os.PathLike, sheet) -> int:
    """Write ``sheet`` to ``path`` atomically; returns the bytes written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = pickle.dumps({"magic": MAGIC, "sheet": sheet}, protocol=pickle.HIGHEST_PROTOCOL)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return len(data)


def load(path: str | os.PathLike, outline=None):
    """The sheet saved in ``path``; with ``outline``, it must be the sheet of that outline."""
    import numpy as np
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no checkpoint there")
    try:
        with open(path, "rb") as f:
            doc = pickle.load(f)
    except Exception as exc:  # noqa: BLE001 — truncated or foreign files raise anything
        raise CheckpointError(f"{path}: unreadable checkpoint ({type(exc).__name__}: {exc})") from exc
    if not isinstance(doc, dict) or doc.get("magic") != MAGIC:
        raise CheckpointError(f"{path}: not a paper_ros checkpoint")
    sheet = doc["sheet"]
    if outline is not None:
        got, want = np.asarray(sheet.outline), np.asarray(outline)
        if got.shape != want.shape or not np.allclose(got, want):
            raise CheckpointError(f"{path}: the checkpoint is of another sheet (outline differs)")
    return sheet
