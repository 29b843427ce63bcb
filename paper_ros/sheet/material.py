"""Paper material presets (SI units).

Stretch stiffness k_s = E·t (N/m) and bending stiffness
k_b = E·t³ / (12 (1 − ν²)) (N·m) follow from Young's modulus E, thickness t and
Poisson ratio ν of a thin isotropic plate. Values are typical machine-direction
figures for each paper grade; the thesis' validation uses 80 g/m² printer
paper (E ≈ 4 GPa, t ≈ 0.1 mm).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """A paper grade.

    Attributes: name; grammage (kg/m²); thickness t (m); youngs_modulus E (Pa);
    poisson ν (–).
    """

    name: str
    grammage: float
    thickness: float
    youngs_modulus: float
    poisson: float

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


PRESETS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("printer", 0.080, 1.0e-4, 4.0e9, 0.3),
        Material("printer70", 0.070, 0.9e-4, 3.8e9, 0.3),
        Material("writing", 0.090, 1.1e-4, 4.5e9, 0.3),
        Material("tracing", 0.060, 0.6e-4, 5.0e9, 0.3),
        Material("banknote", 0.090, 1.1e-4, 3.0e9, 0.3),
        Material("newspaper", 0.045, 0.7e-4, 2.5e9, 0.3),
    )
}


def material(name: str) -> Material:
    """The preset called ``name``; KeyError lists the known presets."""
    try:
        return PRESETS[name]
    except KeyError:
        raise KeyError(f"unknown paper {name!r}; known: {', '.join(sorted(PRESETS))}") from None
