"""Parameters of the sound core (Ch. 4), SI units, thesis defaults.

Detection fields (``grid_spacing`` … ``a_max``) are ROS parameters of the
simulation node, which finds the events and their resonators; the others are
ROS parameters of the audio node, which synthesizes them. Same names.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

from paper_ros.material import check_paper
from paper_ros.runtime.params import typed_from_dict

#: Fields the simulation node uses (event detection, Sec. 4.3.2).
DETECTION_FIELDS = ("sound", "grid_spacing", "crumple_threshold", "friction_min_speed", "a_max")


@dataclass
class SoundConfig:
    # --- event detection and resonators (Sec. 4.3.2), simulation node
    sound: bool = True                 # publish /paper/sound_events
    grid_spacing: float = 0.005        # m, pattern grid projected on the surface for H (Fig. 4.10)
    crumple_threshold: float = 5.0     # 1/m, ε on |H_t − H_{t−1}| at a sign change
    friction_min_speed: float = 0.002  # m/s, slower contact components are silent
    a_max: float = 0.5                 # rad, a ruling sharper than this is a ridge vibrations do not cross
    # --- synthesis (Sec. 4.3.3–4.4), audio node
    sample_rate: int = 44100
    chunk_size: int = 1024             # samples per channel per AudioChunk
    spectrum_size: int = 2048          # M, friction iFFT frame; hop M/2
    channels: int = 1                  # 1 mono, 2 stereo (two ears ear_distance apart)
    sample_format: str = "F32LE"       # or S16LE
    bank: str = ""                     # sound-bank directory; empty: the synthesized default bank of ``paper``
    paper: str = "printer"             # paper preset (paper_ros.material) of the default bank: the sheet's
    crumple_gain: float = 1.0
    friction_gain: float = 1.0
    tear_gain: float = 1.0
    master_gain: float = 0.5
    max_voices: int = 1024             # crumple units sounding at once (and friction resonators a frame);
                                       # over it the quietest are dropped (the demo peaks at 145)
    max_unit_gain: float = 8.0         # a unit's gain from its event amplitude saturates here
    limiter: bool = True               # peak limiter on the mix (threshold 0.9, 50 ms release)
    tear_alpha: float = 100.0          # α of the r^α crackle (Sec. 4.4.1)
    tear_ref_speed: float = 0.1        # m/s at which the tear noise has gain 1 and pitch 1
    # --- spatialization (Sec. 4.3.4)
    listener: list = field(default_factory=lambda: [0.05, -0.45, 0.30])   # m, listener (head centre)
    listener_right: list = field(default_factory=lambda: [1.0, 0.0, 0.0])  # unit vector to the right ear
    ear_distance: float = 0.18         # m, stereo only
    table_reflection: bool = True      # image dipole in the table plane
    table_height: float = 0.0          # m
    walls: list = field(default_factory=list)  # flat [px, py, pz, nx, ny, nz, ...]: more mirror planes
    speed_of_sound: float = 343.0      # m/s
    reference_size: float = 0.05       # m, a resonator of this size at reference_distance has gain 1
    reference_distance: float = 1.0    # m (the bank was recorded at 1 m, Sec. 4.3.5)
    seed: int = 0

    @classmethod
    def from_dict(cls, values: dict) -> "SoundConfig":
        cfg = typed_from_dict(cls, values, "sound")
        cfg.validate()
        return cfg

    def validate(self) -> None:
        for k in ("grid_spacing", "speed_of_sound", "reference_size", "reference_distance", "tear_ref_speed",
                  "tear_alpha"):
            if not getattr(self, k) > 0:
                raise ValueError(f"sound parameter {k!r} must be > 0, got {getattr(self, k)!r}")
        for k in ("crumple_threshold", "friction_min_speed", "a_max", "crumple_gain", "friction_gain", "max_unit_gain",
                  "tear_gain", "master_gain", "ear_distance"):
            if getattr(self, k) < 0:
                raise ValueError(f"sound parameter {k!r} must be >= 0, got {getattr(self, k)!r}")
        if not 8000 <= self.sample_rate <= 192000:
            raise ValueError(f"sound parameter 'sample_rate' must be in 8000..192000, got {self.sample_rate}")
        if self.chunk_size < 1 or self.max_voices < 1:
            raise ValueError("sound parameters chunk_size and max_voices must be >= 1")
        if self.spectrum_size < 16 or self.spectrum_size % 2:
            raise ValueError(f"sound parameter 'spectrum_size' must be even and >= 16, got {self.spectrum_size}")
        if self.channels not in (1, 2):
            raise ValueError(f"sound parameter 'channels' must be 1 or 2, got {self.channels}")
        if self.sample_format not in ("F32LE", "S16LE"):
            raise ValueError(f"sound parameter 'sample_format' must be F32LE or S16LE, got {self.sample_format!r}")
        for k in ("listener", "listener_right"):
            if len(getattr(self, k)) != 3:
                raise ValueError(f"sound parameter {k!r} must be 3 numbers, got {getattr(self, k)!r}")
        check_paper(self.paper, "sound")
        if len(self.walls) % 6:
            raise ValueError("sound parameter 'walls' must hold 6 numbers per wall (point, normal)")

    def detection(self) -> dict:
        return {k: getattr(self, k) for k in DETECTION_FIELDS}


def field_names() -> list[str]:
    return [f.name for f in fields(SoundConfig)]


def synthesis_fields() -> list[str]:
    """The fields the audio node reads (all but the detection ones)."""
    return [n for n in field_names() if n not in DETECTION_FIELDS]
