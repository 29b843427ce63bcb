"""Parameters of the sheet core, in SI units, with the thesis' defaults.

Every field is also a ROS parameter of the simulation node (same name).
Geometric defaults come from Table 2.6 and the text of Ch. 2; physics
defaults are ours (the thesis used ArcSim's solver [NSO12] with its own).

Note on ``rho_int``: Table 2.6 lists 6 vertices/cm², but the thesis' meshes
(Table 2.5: 87–156 triangles for sheets of L_paper = 10 cm) imply about a
tenth of that; 6/cm² would give ~1100 triangles on a 10 cm sheet. The default
here is 0.6/cm² (6000 /m²), which reproduces the thesis' mesh sizes; set
it to 60 000 for the table's literal value.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from paper_ros.material import PRESETS, check_paper
from paper_ros.runtime.params import typed_from_dict

PAPER_VALUE = -1.0    # a σ or ε_c set to this (the default) takes the paper preset's value


@dataclass
class SheetConfig:
    # Sampling of S_P (Sec. 2.3.2)
    rho_bound: float = 120.0          # boundary vertices per metre (1.2 /cm)
    rho_int: float = 6000.0           # interior vertices per m² (0.6 /cm², see module note)
    # Geometric thresholds (Table 2.6)
    theta0: float = 0.01              # rad, planar-region limit
    theta_low: float = 0.001          # rad, junction hysteresis low (theta0 / 10)
    theta_high: float = 0.01          # rad, junction hysteresis high (theta0)
    l_paper: float = 0.10             # m, largest length on the sheet
    eps_blaschke_frac: float = 0.005  # ε_Blaschke as a fraction of l_paper
    eps_c: float = PAPER_VALUE        # limit compression (Table 2.6: 0.1 %); < 0: the paper's (material.py)
    sigma: float = PAPER_VALUE        # m, spread of new singular points (0.1 cm); < 0: the paper's
    theta_rest: float = math.pi / 8   # Θ_rest, Eq. 2.1
    damage: float = 10.0              # D, Eq. 2.2
    # Geometric layer S_G (Ch. 2); off: physics alone on a fixed mesh
    geometric: bool = True
    rho_coarse: float = 30.0          # S_G boundary vertices per metre at start (12 on a 10 cm square, Sec. 2.6.1)
    max_remesh: int = 4               # new regions per frame at most (treat_compression loop)
    ruling_compression: float = 0.005  # a ruling S_P shortens by more gives way (released or a singular point)
    align_tolerance: float = 0.2      # ruling endpoints move when off by more than this × 1/rho_bound
    isometry_iterations: int = 8      # two-phase projection rounds per frame (0: off)
    isometry_weight: float = 1e-2     # μ, pull towards the input positions (minimal displacement)
    debug_invariants: bool = False    # check every S_G invariant each frame (raises on violation)
    # Physics (Sec. 2.3.1)
    paper: str = "printer"
    stretch_scale: float = 0.1        # multiplies the material's k_s (medium stiffness is enough)
    bend_scale: float = 1.0           # multiplies the material's k_b
    gravity: float = -9.81            # m/s², along world z
    damping: float = 2.0              # 1/s, mass-proportional velocity damping
    frame_dt: float = 1.0 / 60.0      # s per frame
    substeps: int = 1                 # implicit Euler steps per frame
    newton_iterations: int = 40       # at most, per step
    newton_tolerance: float = 1e-6    # m, largest vertex update to stop
    exact_hessian: bool = False       # Newton tries the exact stretching Hessian first, the projected one if
                                      # it is not positive definite (false: always the projected one)
    exact_tail: float = 0.0           # m: ... and so it does (exact_hessian off) once a Newton step moved no
                                      # vertex this far, ending the projected one's slow tail (0: never)
    newton_chord_every: int = 8       # a fresh Hessian factor every this many iterations once the steps are
    newton_chord_below: float = 2e-5  # m, full and under this; the chord ones between reuse it (1: off)
    max_substep_halvings: int = 3     # guard: retries with 2x, 4x, ... substeps
    energy_jump: float = 1e3          # guard: reject a step whose energy grows by this factor (+1 µJ)
    max_mean_strain: float = 0.25     # guard: reject a step whose mean |edge strain| exceeds this (handles
                                      # pulled further apart than the sheet reaches; paper tears near 0.02)
    grip_radius: float = 0.015        # m, tangent-plane control vertices lie within this of the handle
                                      # (0: a pinch, the finger holds its point only)
    # Contact
    table: bool = True
    table_height: float = 0.0         # m
    friction: float = 0.4             # Coulomb μ against the table
    contact_thickness: float = 5e-4   # m, d̂ of the barriers: gap kept from the table and between layers
    contact_stiffness: float = 2e3    # N/m, κ of the table and self-contact barriers
    self_collision: bool = True
    edge_contact: bool = False        # edge–edge pairs in the self-contact barrier too
    collision_check: bool = True      # no step takes a vertex through a triangle or an edge through an edge
                                      # (continuous check of every Newton step and of the handles' moves;
                                      # not applied while tearing is on)
    # Tearing (Ch. 3, Sec. 3.3); with the geometric layer on it is coupled with crumpling
    mode: str = "sheet"               # "sheet": the simulated sheet; "two_hand": the procedural tear of Sec. 3.2
    two_hand_c: float = 0.02          # m/rad, C of Eq. 3.1 in the two-hand mode
    tearing: bool = False
    tear_c: float = 4.0               # N, C: the paper's general resistance, E_f = C·T_fibers·d_p
    tear_ref_length: float = 0.009    # m, E_r is read at this ring size (tear_forces: nodal forces grow with
                                      # the triangles; 0: as the mesh gives them)
    tear_damage: float = 0.5          # D ∈ [0, 1], d_p at a tear's tip: how much easier a tear goes on
    tear_speed: float = 0.004         # m/N, V: the tip advances V·E_r per frame ...
    tear_max_step: float = 0.004      # m ... at most this much
    tear_force_radius: float = 0.04   # m, a running tear's θ and direction: the pulls of the sheet within this
                                      # of its tip (tear_forces.pull_forces; 0: its own triangles')
    tear_snap: float = 0.1            # a tear step passes through a vertex closer than this × the edge length
    eps_a: float = 0.1                # rad, an outline corner sharper than π + ε_a inward is a candidate
    tear_gap: float = 1e-4            # m, width of a tear's notch in the pattern (geometric layer on)
    max_tears: int = 4                # tears propagating at once (one idle for tearing.IDLE_FRAMES does not count)
    fiber_pixel: float = 2.5e-4       # m, resolution of T_fibers and of the detailed paths
    fiber_scale: float = 0.002        # m, feature size of the fibre noise
    fiber_blend: float = 0.5          # p of Eq. 3.2: stress field against fibres
    fiber_contrast: float = 0.5       # T_fibers spans [1 − contrast, 1] in E_f (1: the full [0, 1])
    fiber_band: float = 0.001         # m, width of the Gaussian stress field G_t
    fiber_lip_tolerance: float = 1.5e-4   # m, the drawn mesh's torn lips follow the detailed path within this
                                          # (torn_lips.py; 0: they are S_P's own, the coarse steps)
    # Randomness
    seed: int = 0

    def __post_init__(self) -> None:
        self.take_paper_values()

    def take_paper_values(self) -> None:
        """σ and ε_c left at PAPER_VALUE take the paper preset's (material.py)."""
        m = PRESETS.get(self.paper)
        if m is not None:
            if self.sigma < 0:
                self.sigma = m.sigma
            if self.eps_c < 0:
                self.eps_c = m.eps_c

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "SheetConfig":
        """Build from a mapping; unknown keys, wrong types and bad ranges raise ValueError naming the key.
        σ and ε_c not in it (or < 0) are those of its ``paper``."""
        cfg = typed_from_dict(cls, {"sigma": PAPER_VALUE, "eps_c": PAPER_VALUE, **values}, "sheet")
        cfg.take_paper_values()
        cfg.validate()
        return cfg

    def validate(self) -> None:
        check_paper(self.paper, "sheet")

        positive = ("rho_bound", "rho_int", "l_paper", "frame_dt", "newton_tolerance", "stretch_scale",
                    "bend_scale", "contact_thickness", "contact_stiffness", "theta0", "max_mean_strain")
        for k in positive:
            if not getattr(self, k) > 0:
                raise ValueError(f"sheet parameter {k!r} must be > 0, got {getattr(self, k)!r}")
        for k in ("grip_radius", "exact_tail", "newton_chord_below", "tear_force_radius", "tear_ref_length",
                  "damping", "friction", "sigma", "damage", "theta_rest", "eps_c", "theta_low", "theta_high", "rho_coarse",
                  "align_tolerance", "isometry_weight", "ruling_compression"):
            if getattr(self, k) < 0:
                raise ValueError(f"sheet parameter {k!r} must be >= 0, got {getattr(self, k)!r}")
        if self.max_remesh < 0 or self.isometry_iterations < 0:
            raise ValueError("sheet parameters max_remesh and isometry_iterations must be >= 0")
        if (self.substeps < 1 or self.newton_iterations < 1 or self.newton_chord_every < 1
                or self.max_substep_halvings < 0):
            raise ValueError("sheet parameters substeps, newton_iterations and newton_chord_every must be >= 1, "
                             "max_substep_halvings >= 0")
        for k in ("tear_c", "tear_speed", "tear_max_step", "fiber_pixel", "fiber_scale", "fiber_band"):
            if not getattr(self, k) > 0:
                raise ValueError(f"sheet parameter {k!r} must be > 0, got {getattr(self, k)!r}")
        if not 0.0 < self.tear_snap < 0.5:
            raise ValueError(f"sheet parameter 'tear_snap' must be in (0, 0.5), got {self.tear_snap!r}")
        for k in ("tear_damage", "fiber_blend", "fiber_contrast"):
            if not 0.0 <= getattr(self, k) <= 1.0:
                raise ValueError(f"sheet parameter {k!r} must be in [0, 1], got {getattr(self, k)!r}")
        if self.max_tears < 1 or self.eps_a < 0:
            raise ValueError("sheet parameters: max_tears must be >= 1 and eps_a >= 0")
        if self.mode not in ("sheet", "two_hand"):
            raise ValueError(f"sheet parameter 'mode' must be 'sheet' or 'two_hand', got {self.mode!r}")
        if not self.two_hand_c > 0:
            raise ValueError("sheet parameter 'two_hand_c' must be > 0")
        if not 0.0 <= self.fiber_lip_tolerance <= 1e-3:
            raise ValueError("sheet parameter 'fiber_lip_tolerance' must be in [0, 0.001] m, "
                             f"got {self.fiber_lip_tolerance!r}")
        if not 0.0 < self.tear_gap <= 1e-3:
            raise ValueError(f"sheet parameter 'tear_gap' must be in (0, 0.001] m, got {self.tear_gap!r}")
        if self.theta_low > self.theta_high:
            raise ValueError("sheet parameters: theta_low must not exceed theta_high")
