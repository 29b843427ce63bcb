"""Paper material presets (SI units).

Stretch stiffness k_s = E·t (N/m) and bending stiffness
k_b = E·t³ / (12 (1 − ν²)) (N·m) follow from Young's modulus E, thickness t and
Poisson ratio ν of a thin isotropic plate. Values are typical machine-direction
figures for each paper grade; the thesis' validation uses 80 g/m² printer
paper (E ≈ 4 GPa, t ≈ 0.1 mm).

Each grade also sets how it crumples (Ch. 2):

* σ, the spread of a new singular point around its edge (Sec. 2.4.3). The
  thesis measured it (Sec. 2.6.1, Fig. 2.20): 0.1 cm for 70–80 g/m² printer
  paper, 1 cm for 90 g/m² writing paper. Tracing paper is a dense, even
  sheet like printer paper (0.1 cm); newspaper's coarse, short recycled
  fibres and a banknote's long cotton fibres place the first buckle less
  predictably (0.5 cm, between the two measured grades).
* ε_c, the compression an edge admits before S_G gives way (Sec. 2.4.1;
  Fig. 2.25: larger values for stiff, thick paper, from 0.2 % to 1 %).
  Printer paper keeps Table 2.6's 0.1 %; the others scale it as a plate's
  buckling strain does, π²t²/(12L²) at a given span L: by (t/t_printer)².
  Thin grades (tracing, newspaper) come out under the thesis' smallest
  example, which is what makes them crinkle more readily.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """A paper grade.

    Attributes: name; grammage (kg/m²); thickness t (m); youngs_modulus E (Pa);
    poisson ν (–); sigma σ (m), the spread of new singular points.
    """

    name: str
    grammage: float
    thickness: float
    youngs_modulus: float
    poisson: float
    sigma: float

    @property
    def eps_c(self) -> float:
        """ε_c: Table 2.6's 0.1 % for printer paper, × (t/t_printer)² (a plate's buckling strain), ≤ 1 %."""
        return min(EPS_C_PRINTER * (self.thickness / PRINTER_THICKNESS) ** 2, 0.01)

    @property
    def plate_wave_constant(self) -> float:
        """√(D/ρh) (m²/s): bending waves of this paper have ω = √(D/ρh)·k²."""
        return (self.bending_stiffness / self.grammage) ** 0.5

    @property
    def density(self) -> float:
        """Volume density (kg/m³)."""
        return self.grammage / self.thickness

    @property
    def stretch_stiffness(self) -> float:
        """k_s = E t (N/m)."""
        return self.youngs_modulus * self.thickness

    @property
    def bending_stiffness(self) -> float:
        """k_b = E t³ / (12 (1 − ν²)) (N·m)."""
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson**2))


EPS_C_PRINTER = 0.001                                        # Table 2.6
PRINTER_THICKNESS = 1.0e-4

PRESETS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("printer", 0.080, 1.0e-4, 4.0e9, 0.3, 0.001),
        Material("printer70", 0.070, 0.9e-4, 3.8e9, 0.3, 0.001),
        Material("writing", 0.090, 1.1e-4, 4.5e9, 0.3, 0.01),
        Material("tracing", 0.060, 0.6e-4, 5.0e9, 0.3, 0.001),
        Material("banknote", 0.090, 1.1e-4, 3.0e9, 0.3, 0.005),
        Material("newspaper", 0.045, 0.7e-4, 2.5e9, 0.3, 0.005),
    )
}


def material(name: str) -> Material:
    """The preset called ``name``; KeyError lists the known presets."""
    try:
        return PRESETS[name]
    except KeyError:
        raise KeyError(f"unknown paper {name!r}; known: {', '.join(sorted(PRESETS))}") from None


def check_paper(name: str, what: str) -> None:
    """ValueError naming the ``what`` parameter 'paper' when ``name`` is not a preset."""
    if name not in PRESETS:
        raise ValueError(f"{what} parameter 'paper': unknown {name!r}; known: {', '.join(sorted(PRESETS))}")
