"""Paper presets: each grade sets the mechanics, σ and ε_c of its sheet and the default bank of its sound."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.material import PRESETS, material
from paper_ros.sheet.config import SheetConfig
from paper_ros.sound.analysis import spectral_centroid
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.default_bank import default_bank
from paper_ros.sound.engine import render_frames
from paper_ros.sound.events import CRUMPLE, Event
from paper_ros.sound.resonators import Resonator

FS, M = 44100, 2048


def test_thesis_values_of_sigma_and_eps_c():
    assert material("printer").sigma == 0.001 and material("printer70").sigma == 0.001   # Sec. 2.6.1, Fig. 2.20
    assert material("writing").sigma == 0.01
    assert material("printer").eps_c == 0.001                                            # Table 2.6
    # thicker paper admits more compression before it buckles (Fig. 2.25), thinner less
    eps = {name: m.eps_c for name, m in PRESETS.items()}
    assert eps["writing"] > eps["printer"] > eps["printer70"] > eps["newspaper"] > eps["tracing"]
    assert all(1e-4 <= e <= 1e-2 for e in eps.values())


def test_the_sheet_takes_sigma_and_eps_c_from_its_paper_unless_given():
    writing = SheetConfig.from_dict({"paper": "writing"})
    assert (writing.sigma, writing.eps_c) == (0.01, material("writing").eps_c)
    assert SheetConfig(paper="newspaper").sigma == material("newspaper").sigma
    given = SheetConfig.from_dict({"paper": "writing", "sigma": 0.002, "eps_c": 0.004})
    assert (given.sigma, given.eps_c) == (0.002, 0.004)
    assert SheetConfig().sigma == 0.001 and SheetConfig().eps_c == 0.001
    with pytest.raises(ValueError, match="paper"):
        SheetConfig.from_dict({"paper": "papyrus"})


def test_each_paper_has_its_own_bank_and_the_sound_config_chooses_it():
    banks = {name: default_bank(FS, M, name) for name in PRESETS}
    assert all(b.synthesized and name in b.material for name, b in banks.items())
    cell = (10.0, 10.0)
    spectra = {name: b.friction[cell] for name, b in banks.items()}
    assert len({s.tobytes() for s in spectra.values()}) == len(PRESETS)
    with pytest.raises(KeyError, match="known"):
        default_bank(FS, M, "papyrus")
    with pytest.raises(ValueError, match="paper"):
        SoundConfig.from_dict({"paper": "papyrus"})


def _clip_centroid(paper: str) -> float:
    """Spectral centroid (Hz) of the sound of one crumpling unit on a 10 × 10 cm resonator."""
    r = Resonator(0, 0.1, 0.1, np.array([0.05, 0.05, 0.02]), np.array([0.0, 0.0, 1.0]), 0.05, np.zeros(0, int))
    e = Event(CRUMPLE, 0.002, r.center, np.zeros(0, int), resonators=[r])
    y = render_frames([(0, 1 / 60, [e])], SoundConfig(paper=paper, limiter=False, table_reflection=False))[:, 0]
    return spectral_centroid(np.abs(np.fft.rfft(y.astype(float))) ** 2, FS)


def test_a_thinner_softer_paper_sounds_lower_for_the_same_resonator():
    # newspaper (2.5 GPa, 70 µm, 45 g/m²) has κ = √(D/ρh) 0.62 × printer paper's: lower modes, earlier roll-off
    assert material("newspaper").plate_wave_constant < material("printer").plate_wave_constant
    cell = (10.0, 10.0)
    news, printer = default_bank(FS, M, "newspaper"), default_bank(FS, M, "printer")
    assert spectral_centroid(news.friction[cell], FS) < 0.8 * spectral_centroid(printer.friction[cell], FS)
    assert _clip_centroid("newspaper") < 0.8 * _clip_centroid("printer")
    # and a stiffer, thicker one sounds higher
    assert _clip_centroid("writing") > _clip_centroid("printer")
