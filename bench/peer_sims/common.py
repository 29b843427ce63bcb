"""What every simulator of bench/peers.py shares: the regular grids, the
scenario's handle stream turned into held vertices and targets (gripped by
our own rule, paper_ros.sheet.grip), the material, and the figures measured
on any triangle mesh.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.io.scenario import Scenario
from paper_ros.sheet.physics.bending import dihedrals
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.grip import Grip, grip_at, grip_targets
from paper_ros.material import material
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.run.timeline import Timeline

ZIGZAG_ANGLE = 0.05   # rad: both hinges of a pair must bend at least this much to count
IMPERFECTION = 1e-4   # m, the dome the peers start with
CONCENTRATION = 0.9   # share of the total bending energy a crease carries


@dataclass(frozen=True)
class Paper:
    """The common material: the scenario's paper grade, full stiffness."""

    grammage: float       # kg/m²
    thickness: float      # m
    youngs: float         # Pa
    poisson: float

    @classmethod
    def of(cls, scenario: Scenario) -> "Paper":
        m = material(scenario.sheet.paper)
        return cls(m.grammage, m.thickness, m.youngs_modulus, m.poisson)

    @property
    def mu(self) -> float:        # membrane Lamé μ per unit area (N/m)
        return self.youngs * self.thickness / (2 * (1 + self.poisson))

    @property
    def lam(self) -> float:       # membrane (plane-stress) Lamé λ per unit area (N/m)
        return self.youngs * self.thickness * self.poisson / (1 - self.poisson ** 2)

    @property
    def bending(self) -> float:   # k_b = E t³ / 12(1 − ν²) (N·m)
        return self.youngs * self.thickness ** 3 / (12 * (1 - self.poisson ** 2))


def grid(width: float, height: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A regular n × n grid of quads split along alternating diagonals (2n² triangles, no preferred direction)."""
    xs, ys = np.linspace(0, width, n + 1), np.linspace(0, height, n + 1)
    P = np.array([[x, y] for y in ys for x in xs])
    F = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 1, a + n + 2
            F += [[a, b, d], [a, d, c]] if (i + j) % 2 == 0 else [[a, b, c], [b, d, c]]
    return P, np.array(F, np.int64)


def grid_for(triangles: int) -> int:
    """The n of the regular grid closest to ``triangles`` triangles."""
    return max(1, int(round(np.sqrt(triangles / 2))))


class HandleStream:
    """The scenario's fingers at ``fps``: the vertices they hold on a mesh and
    where those vertices are at each frame boundary."""

    def __init__(self, scenario: Scenario, fps: float, P: np.ndarray, F: np.ndarray):
        self.scenario, self.fps = scenario, fps
        self.timeline = Timeline(scenario)
        self.frames = int(round(scenario.duration * fps))
        topo = PhysicalMesh.build(P, F, 0.08, 1.0).topo
        radius = SheetConfig.from_dict(dict(scenario.sheet.params)).grip_radius   # the scenario's fingers
        first = self.timeline.at(0.0)
        ids = [h.id for h in first]
        for k in range(self.frames + 1):
            now = self.timeline.at(k / fps)
            if [h.id for h in now] != ids or not all(h.grip for h in now):
                raise ValueError(f"{scenario.name}: fingers appear, release or re-grip; the peers hold "
                                 "a fixed set of vertices")
        self.grips: list[Grip] = [grip_at(P, topo, h.pattern_point, radius) for h in first]
        self.held, _ = self.targets(0)

    def initial_positions(self, P: np.ndarray) -> np.ndarray:
        """The peers' start: flat at the fingers' height, with a 0.1 mm dome
        (IMPERFECTION) so that a compressed sheet can buckle out of plane, as
        ours does without one (its S_G lifts the first curved region)."""
        _, X0 = self.targets(0)
        lo, hi = P.min(axis=0), P.max(axis=0)
        s = (P - lo) / np.maximum(hi - lo, 1e-12)
        dome = IMPERFECTION * np.sin(np.pi * s[:, 0]) * np.sin(np.pi * s[:, 1])
        return np.c_[P, float(np.mean(X0[:, 2])) + dome]

    def targets(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Held vertices and their positions at the start of frame k (time k/fps)."""
        hs = self.timeline.at(k / self.fps)
        return grip_targets(self.grips, np.array([h.position for h in hs]), np.array([h.orientation for h in hs]))


class Simulator:
    """One simulator on one mesh. Subclasses set ``name`` and ``setting`` and
    build in __init__(scenario, stream, paper, P, F, fps, **setting)."""

    name = "?"
    setting = ""
    failed = 0   # frames the simulator itself reported as failed

    def step(self, k: int, dt: float) -> None:
        """Advance frame k (length dt): the fingers go from their poses at
        (k − 1)/fps to those at k/fps (frame 0 holds still)."""
        raise NotImplementedError

    def positions(self) -> np.ndarray:
        """(V, 3) vertex positions, z up, metres."""
        raise NotImplementedError

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(P, F) of the mesh positions() belongs to (ours changes it)."""
        return self.P, self.F

    def close(self) -> None:
        """Free what the simulator holds outside Python."""


class Measures:
    """Isometry, sharpness and zig-zag of a mesh (P, F) at positions X."""

    def __init__(self, P: np.ndarray, F: np.ndarray, paper: Paper):
        self.P, self.F = P, F
        self.pm = PhysicalMesh.build(P, F, paper.grammage, paper.bending)
        self.pairs = _hinge_pairs(self.pm.hinges, F)

    def strain(self, X: np.ndarray) -> tuple[float, float]:
        """(mean |l − l0|/l0, largest |l − l0|/l0) over the edges."""
        e = np.abs(self.pm.edge_strain(X))
        return float(e.mean()), float(e.max())

    def sharpness(self, X: np.ndarray) -> dict:
        """Largest |dihedral|, the fewest edges carrying 90 % of the bending
        energy Σ k_h θ² (a crease is a few edges, a smear is many), and the
        mesh-scale zig-zag: pairs of hinges of one triangle, both bent more
        than ZIGZAG_ANGLE, whose dihedrals have opposite signs."""
        th = dihedrals(X, self.pm.hinges)
        energy = np.sort(self.pm.kh * th ** 2)[::-1]
        total = float(energy.sum())
        carrying = int(np.searchsorted(np.cumsum(energy), CONCENTRATION * total) + 1) if total > 0 else 0
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        bent = (np.abs(th[a]) > ZIGZAG_ANGLE) & (np.abs(th[b]) > ZIGZAG_ANGLE)
        alternating = bent & (np.sign(th[a]) != np.sign(th[b]))
        return {"max_dihedral_rad": float(np.max(np.abs(th))) if len(th) else 0.0,
                "edges_90pct_bending": carrying, "hinges": int(len(th)),
                "edges_90pct_share": round(carrying / max(len(th), 1), 4),
                "zigzag_pairs": int(alternating.sum()), "bent_pairs": int(bent.sum())}


def _hinge_pairs(hinges: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Pairs of hinge indices whose edges are two sides of one triangle."""
    key = {}
    for h, (a, b, _, _) in enumerate(hinges):
        key[(min(a, b), max(a, b))] = h
    pairs = []
    for tri in F:
        hs = [key.get((min(tri[i], tri[(i + 1) % 3]), max(tri[i], tri[(i + 1) % 3]))) for i in range(3)]
        hs = [h for h in hs if h is not None]
        pairs += [(hs[i], hs[j]) for i in range(len(hs)) for j in range(i + 1, len(hs))]
    return np.array(pairs, np.int64).reshape(-1, 2)
