"""What one frame of the sheet reports: ``StepReport`` for the whole frame,
``PhysicsResult`` for its physics stage (what the stages after it read)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class StepReport:
    frame: int
    ok: bool
    substeps: int
    newton_iterations: int
    energy: float
    c_mean: float            # Table 2.4: mean compression max(0, (l̄ − l)/l̄) over the edges
    n_comp: float            # Table 2.4: share of edges compressed by more than 1 %
    table_contacts: np.ndarray
    self_contacts: np.ndarray
    stages_ms: dict = field(default_factory=dict)
    reason: str = ""
    converged: bool = True   # False: Newton hit its iteration cap on some substep (step still accepted)
    geometry: object = None  # GeometryReport of the S_G step (None with the geometric layer off)
    tear_advances: list = field(default_factory=list)   # tearing.Advance of each tip that moved
    strain_mean: float = 0.0 # mean |l − l̄|/l̄ over the edges: stretch counted too (stricter than c_mean)
    held_moves: int = 0      # implicit steps whose handles stopped short of a crossing (collision_check)


@dataclass
class PhysicsResult:
    """What the physics stage of a frame left for the stages after it."""
    ok: bool
    substeps: int
    iterations: int
    energy: float
    reason: str
    converged: bool
    self_contacts: np.ndarray
    stages_ms: dict
    held_moves: int = 0


def length_measures(strain: np.ndarray) -> tuple[float, float, float]:
    """(c_mean, n_comp, strain_mean) of per-edge strains (l − l̄)/l̄. c_mean and
    n_comp are Table 2.4's: E_length = (l̄ − l)/l̄ is the compression, and a
    stretched edge counts as no compression (not as negative compression, which
    would let stretch cancel it); strain_mean counts stretch as error too."""
    if not len(strain):
        return 0.0, 0.0, 0.0
    return (float(np.mean(np.maximum(-strain, 0.0))), float(np.mean(strain < -0.01)),
            float(np.mean(np.abs(strain))))
