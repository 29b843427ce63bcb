"""Sound banks on disk: a directory with ``bank.yaml`` and the files it lists.

    bank.yaml
      format: paper_ros.sound_bank
      version: 1
      sample_rate: 44100
      spectrum_size: 2048          # M; spectra hold M/2+1 bins, 0 … fs/2
      synthesized: false           # true only for paper_ros' synthesized bank
      material: printer paper 80 g/m²
      description: ...
      crumple:                     # l_r, l_c in cm; (0, 0) = constrained "clac"
        - {l_r: 0, l_c: 0, files: [crumple/clac_0.wav, ...]}
        - {l_r: 10, l_c: 20, files: [crumple/lr10_lc20_0.wav, ...]}
      friction:                    # one power spectrum per cell, .npy float
        - {l_r: 0, l_c: 0, file: friction/lr0_lc0.npy}

Clips are mono WAV at the bank's sample rate (16/32-bit PCM or float).
``load_bank`` checks everything and raises BankError naming the file and
the problem. ``build_bank`` turns a folder of the user's recordings into a
bank (see its doc for the file names it understands).
"""
from __future__ import annotations

import re
from math import gcd
from pathlib import Path

import numpy as np
import yaml
from scipy.io import wavfile
from scipy.signal import resample_poly

from paper_ros.sound.bank import CONSTRAINED, SoundBank

FORMAT, VERSION = "paper_ros.sound_bank", 1
MANIFEST = "bank.yaml"


class BankError(ValueError):
    """A sound bank that cannot be used; the message names the file and the problem."""


def save_bank(bank: SoundBank, directory: str | Path) -> Path:
    """Write ``bank`` as a bank directory; returns the manifest path."""
    d = Path(directory)
    (d / "crumple").mkdir(parents=True, exist_ok=True)
    (d / "friction").mkdir(parents=True, exist_ok=True)
    crumple, friction = [], []
    for (lr, lc), clips in sorted(bank.crumple.items()):
        names = []
        for i, clip in enumerate(clips):
            name = f"crumple/{_cell(lr, lc)}_{i}.wav"
            wavfile.write(d / name, bank.sample_rate, np.asarray(clip, np.int16))
            names.append(name)
        crumple.append({"l_r": lr, "l_c": lc, "files": names})
    for (lr, lc), spec in sorted(bank.friction.items()):
        name = f"friction/{_cell(lr, lc)}.npy"
        np.save(d / name, np.asarray(spec, np.float64))
        friction.append({"l_r": lr, "l_c": lc, "file": name})
    manifest = {"format": FORMAT, "version": VERSION, "sample_rate": bank.sample_rate,
                "spectrum_size": bank.spectrum_size, "synthesized": bank.synthesized,
                "material": bank.material, "description": bank.description,
                "crumple": crumple, "friction": friction}
    path = d / MANIFEST
    path.write_text(yaml.safe_dump(manifest, sort_keys=False, allow_unicode=True))
    return path


def _cell(lr: float, lc: float) -> str:
    return f"lr{lr:g}_lc{lc:g}".replace(".", "p")


def load_bank(directory: str | Path, sample_rate: int | None = None) -> SoundBank:
    """Read and validate a bank directory. ``sample_rate``: what the caller needs (checked)."""
    d = Path(directory)
    path = d / MANIFEST
    if not d.is_dir():
        raise BankError(f"sound bank {d}: not a directory")
    if not path.is_file():
        raise BankError(f"sound bank {d}: no {MANIFEST} manifest")
    try:
        m = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise BankError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(m, dict):
        raise BankError(f"{path}: expected a mapping at the top level")
    if m.get("format") != FORMAT:
        raise BankError(f"{path}: format is {m.get('format')!r}, expected {FORMAT!r}")
    if m.get("version") != VERSION:
        raise BankError(f"{path}: version {m.get('version')!r} not supported (this build reads {VERSION})")
    fs, M = m.get("sample_rate"), m.get("spectrum_size")
    if not isinstance(fs, int) or fs <= 0:
        raise BankError(f"{path}: sample_rate must be a positive integer, got {fs!r}")
    if sample_rate is not None and fs != sample_rate:
        raise BankError(f"{path}: bank sample rate {fs} Hz, but the audio runs at {sample_rate} Hz")
    if not isinstance(M, int) or M < 16 or M % 2:
        raise BankError(f"{path}: spectrum_size must be an even integer >= 16, got {M!r}")
    unknown = set(m) - {"format", "version", "sample_rate", "spectrum_size", "synthesized", "material",
                        "description", "crumple", "friction"}
    if unknown:
        raise BankError(f"{path}: unknown key {sorted(unknown)[0]!r}")
    crumple = {}
    for i, e in enumerate(_entries(m, "crumple", path)):
        key = _key(e, f"{path}: crumple[{i}]")
        files = e.get("files")
        if not isinstance(files, list) or not files or not all(isinstance(f, str) and f for f in files):
            raise BankError(f"{path}: crumple[{i}] needs a non-empty 'files' list of file names")
        crumple[key] = [_read_clip(d / f, fs) for f in files]
    friction = {}
    for i, e in enumerate(_entries(m, "friction", path)):
        key = _key(e, f"{path}: friction[{i}]")
        f = e.get("file")
        if not isinstance(f, str) or not f:
            raise BankError(f"{path}: friction[{i}] needs a 'file' name")
        friction[key] = _read_spectrum(d / f, M // 2 + 1)
    bank = SoundBank(fs, M, crumple, friction, synthesized=bool(m.get("synthesized", False)),
                     description=str(m.get("description", "")), material=str(m.get("material", "")))
    try:
        bank.check()
    except ValueError as exc:
        raise BankError(f"{path}: {exc}") from None
    return bank


def _entries(m: dict, name: str, path: Path) -> list:
    e = m.get(name)
    if not isinstance(e, list) or not e:
        raise BankError(f"{path}: '{name}' must be a non-empty list of cells")
    if not all(isinstance(x, dict) for x in e):
        raise BankError(f"{path}: every '{name}' cell must be a mapping")
    return e


def _key(e: dict, where: str) -> tuple[float, float]:
    try:
        lr, lc = float(e["l_r"]), float(e["l_c"])
    except (KeyError, TypeError, ValueError):
        raise BankError(f"{where}: needs numeric l_r and l_c (cm)") from None
    if not (np.isfinite(lr) and np.isfinite(lc)) or lr < 0 or lc < 0:
        raise BankError(f"{where}: l_r and l_c must be finite and >= 0")
    if (lr, lc) != CONSTRAINED and lc == 0:
        raise BankError(f"{where}: l_c = 0 is the constrained cell, which must be (0, 0), got ({lr:g}, 0)")
    return lr, lc


def _read_clip(path: Path, fs: int) -> np.ndarray:
    if not path.is_file():
        raise BankError(f"sound bank: missing clip {path}")
    try:
        rate, x = wavfile.read(path)
    except (ValueError, OSError) as exc:
        raise BankError(f"sound bank: {path} is not a readable WAV file: {exc}") from None
    if rate != fs:
        raise BankError(f"sound bank: {path} is at {rate} Hz, the bank at {fs} Hz")
    if x.ndim != 1:
        raise BankError(f"sound bank: {path} has {x.shape[1]} channels, clips must be mono")
    if not len(x):
        raise BankError(f"sound bank: {path} is empty")
    return _to_int16(x)


def _to_int16(x: np.ndarray) -> np.ndarray:
    if x.dtype == np.int16:
        return x
    if x.dtype == np.int32:
        return (x >> 16).astype(np.int16)
    if x.dtype == np.uint8:
        return ((x.astype(np.int16) - 128) << 8).astype(np.int16)
    y = np.nan_to_num(np.asarray(x, np.float64))
    return np.round(np.clip(y, -1.0, 1.0) * 32767).astype(np.int16)


def _read_spectrum(path: Path, bins: int) -> np.ndarray:
    if not path.is_file():
        raise BankError(f"sound bank: missing spectrum {path}")
    try:
        s = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise BankError(f"sound bank: {path} is not a readable .npy array: {exc}") from None
    if s.shape != (bins,):
        raise BankError(f"sound bank: {path} has shape {s.shape}, expected ({bins},) = spectrum_size/2 + 1 bins")
    s = np.asarray(s, np.float64)
    if not np.all(np.isfinite(s)) or np.any(s < 0):
        raise BankError(f"sound bank: {path} holds negative or non-finite power")
    return s


# ------------------------------------------------------------- from recordings
_NAME = re.compile(r"^(?P<kind>crumple|flap|clac|friction)(?:_lr(?P<lr>[\d.p]+)_lc(?P<lc>[\d.p]+))?(?:_.*)?$",
                   re.IGNORECASE)


SILENT_DBFS = -60.0   # a recording whose peak is below this (dB of full scale) holds no sound to use


def build_bank(source: str | Path, output: str | Path, sample_rate: int = 44100, spectrum_size: int = 2048,
               material: str = "", progress=None) -> SoundBank:
    """A bank from a folder of recordings: WAV, mono or stereo (mixed down), 8/16/24/32-bit
    PCM or float, at the bank's rate or above (resampled); a lower rate lost what no
    resampling restores and is refused, and so is a silent recording.

    File names say what each recording is (l_r, l_c in cm, 'p' or '.' for a
    decimal point; anything after a further '_' is free):

      crumple_lr10_lc20_a.wav   a crumpling ("flap") clip of cell (10, 20)
      clac_3.wav                a constrained crumpling clip (cell (0, 0))
      friction_lr10_lc20.wav    a friction recording of cell (10, 20)
      friction_take2.wav        constrained friction (cell (0, 0))

    A friction recording becomes its time-averaged power spectrum over the
    middle 200 ms (Sec. 4.3.5), M-point sine-windowed frames at hop M/2.
    Crumpling clips are trimmed of leading and trailing silence (−60 dB).
    Raises BankError naming files it cannot use; writes ``output``.
    """
    src = Path(source)
    files = sorted(p for p in src.iterdir() if p.suffix.lower() == ".wav") if src.is_dir() else []
    if not files:
        raise BankError(f"bank build: no .wav recordings in {src}")
    crumple, friction = {}, {}
    for i, p in enumerate(files):
        m = _NAME.match(p.stem)
        if not m:
            raise BankError(f"bank build: cannot tell what {p.name} is; name it crumple_lrX_lcY*.wav, clac*.wav, "
                            "friction_lrX_lcY*.wav or friction*.wav")
        kind = m["kind"].lower()
        key = CONSTRAINED
        if m["lr"] is not None:
            key = (float(m["lr"].replace("p", ".")), float(m["lc"].replace("p", ".")))
        if kind == "clac" and key != CONSTRAINED:
            raise BankError(f"bank build: {p.name}: clac clips are constrained, they take no l_r/l_c")
        try:
            rate, x = wavfile.read(p)
        except (ValueError, OSError) as exc:
            raise BankError(f"bank build: {p} is not a readable WAV file: {exc}") from None
        if rate < sample_rate:
            raise BankError(f"bank build: {p.name} is recorded at {rate} Hz, below the bank's {sample_rate} Hz: "
                            f"what a lower rate lost cannot be resampled back; record at {sample_rate} Hz or more")
        x = _to_int16(x if x.ndim == 1 else x.mean(axis=1).astype(x.dtype)).astype(np.float64) / 32767.0
        peak = float(np.max(np.abs(x))) if len(x) else 0.0
        if peak < 10.0 ** (SILENT_DBFS / 20.0):
            level = f"{20.0 * np.log10(peak):.0f} dBFS" if peak > 0 else "all zeros"
            raise BankError(f"bank build: {p.name} is silent (peak {level}, below {SILENT_DBFS:.0f} dBFS)")
        if rate != sample_rate:
            g = gcd(rate, sample_rate)
            x = resample_poly(x, sample_rate // g, rate // g)
        if kind == "friction":
            friction[key] = average_spectrum(x, spectrum_size, sample_rate, p.name)
        else:
            crumple.setdefault(key, []).append(_to_int16(_trim(x)))
        if progress is not None:
            progress(i + 1, len(files))
    bank = SoundBank(sample_rate, spectrum_size, crumple, friction, synthesized=False, material=material,
                     description=f"built from {len(files)} recordings in {src}")
    try:
        bank.check()
    except ValueError as exc:
        raise BankError(f"bank build: {exc} (add clac*.wav / friction*.wav recordings)") from None
    save_bank(bank, output)
    return bank


def average_spectrum(x: np.ndarray, M: int, fs: int, what: str = "recording") -> np.ndarray:
    """Mean periodogram (bank convention) of the middle 200 ms of x (at least one frame)."""
    n = max(int(0.2 * fs), M)
    if len(x) < M:
        raise BankError(f"bank build: {what} is shorter than one {M}-sample frame")
    a = max(0, (len(x) - n) // 2)
    seg = x[a:a + n]
    w = np.sin(np.pi * (np.arange(M) + 0.5) / M)
    frames = [seg[i:i + M] for i in range(0, len(seg) - M + 1, M // 2)]
    P = np.mean([np.abs(np.fft.rfft(w * f)) ** 2 for f in frames], axis=0) / np.sum(w * w)
    P[0] = 0.0
    return P


def _trim(x: np.ndarray) -> np.ndarray:
    thr = np.max(np.abs(x)) * 1e-3
    idx = np.nonzero(np.abs(x) > thr)[0]
    return x[idx[0]: idx[-1] + 1] if len(idx) else x
