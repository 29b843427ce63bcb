"""A recording opened as a person opens it: the rerun web viewer on localhost in headless
Chromium (SwiftShader), read from a screenshot. The default view is paper: a white,
shaded sheet that fills a good part of the 3D view; the Audio view holds the sound, to
be played with the timeline; no view reports an error."""
from __future__ import annotations

import os
import re

import numpy as np
import pytest

from browser import CHROMIUM, TESSERACT, errors, view
from conftest import REPO
from paper_ros.ros.rerun_render import DESK, render_bag

# What a view says when it cannot show its data (OCR of the screen, case-insensitive).
ERROR_WORDS = re.compile(r"error|cannot|can't|failed|unsupported|invalid", re.IGNORECASE)


def paper_fraction(img: np.ndarray) -> float:
    """Share of the 3D view (the left 3/5 of the window, under the top bar and above the
    timeline) whose pixels are paper: light and nearly grey, unlike the dark desk."""
    h, w, _ = img.shape
    region = img[int(0.06 * h): int(0.95 * h), : int(0.58 * w)].astype(int)
    light = region.mean(axis=2) > 1.8 * np.mean(DESK)
    grey = region.max(axis=2) - region.min(axis=2) < 40
    return float(np.mean(light & grey))


def test_the_recording_opens_as_paper_with_its_sound_playable(tmp_path):
    if CHROMIUM is None or TESSERACT is None:
        missing = "chromium and tesseract-ocr (scripts/setup.sh installs them as root)"
        if os.environ.get("CI"):
            pytest.fail(f"CI needs {missing}")
        pytest.skip(f"needs {missing}")
    rrd = tmp_path / "near_wall.rrd"
    render_bag(REPO / "bags" / "near_wall.mcap", rrd)
    img, text, console = view(rrd, loaded=r"audio/wav", shot=tmp_path / "view.png")
    # the Audio view shows the clip, temporal ("at …s"), i.e. it plays with the timeline
    assert re.search(r"44\s?100 Hz", text) and re.search(r"audio/wav\s*.\s*at", text), text
    assert not ERROR_WORDS.search(text), text
    assert not errors(console), errors(console)[:3]
    # the 3D view: paper on the desk, the camera framed on it
    covered = paper_fraction(img)
    assert covered >= 0.15, f"the sheet covers {covered:.1%} of the 3D view ({tmp_path / 'view.png'})"
