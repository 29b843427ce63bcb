"""The Ch. 4 set-ups as sessions through the nodes (script → simulation → audio → recorder),
checked on what the thesis shows of each:

* slide_and_pinch (Fig. 4.4): friction on the table while the front edge slides,
  crumpling only once the back is let go and the front pinched;
* near_wall (Fig. 4.19): the wall's image source notches the sound at c/(2d),
  and the notch falls as the sheet is carried away from the wall;
* shake (Fig. 4.21): each resonator is one region, sized by that region's area (Eq. 4.1).
"""
from __future__ import annotations

import numpy as np
import pytest
from paper_msgs.msg import PaperMesh, SoundEvents
from rclpy.serialization import deserialize_message

from conftest import REPO
from paper_ros.io.bag import BagReader
from paper_ros.io.scenario import load_scenario
from paper_ros.ros.conversions import sound_events_from_msg
from paper_ros.ros.sessions import simulate_scenario
from paper_ros.ros.topics import AUDIO, HANDLES, MESH, SOUND_EVENTS
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.engine import render_frames
from paper_ros.sound.events import CONTACT_TABLE, CRUMPLE, FRICTION, Event
from paper_ros.sound.kernels import dipole_paths
from paper_ros.sound.spatial import planes_of

SCENARIOS = REPO / "config" / "scenarios"
FS = 44100


def _session(tmp_path_factory, name: str, topics: list[str]) -> dict:
    out = tmp_path_factory.mktemp(name) / f"{name}.mcap"
    run = simulate_scenario(SCENARIOS / f"{name}.yaml", out, topics=topics, audio={})
    reader = BagReader(out)
    events = [deserialize_message(m.data, SoundEvents) for m in reader.messages([SOUND_EVENTS])]
    meshes = [deserialize_message(m.data, PaperMesh) for m in reader.messages([MESH])] if MESH in topics else []
    return {"run": run, "bag": out, "events": [(int(m.frame), float(m.frame_dt), sound_events_from_msg(m))
                                               for m in events], "meshes": meshes}


@pytest.fixture(scope="module")
def slide_and_pinch(tmp_path_factory):
    return _session(tmp_path_factory, "slide_and_pinch", [HANDLES, SOUND_EVENTS])


@pytest.fixture(scope="module")
def near_wall(tmp_path_factory):
    return _session(tmp_path_factory, "near_wall", [HANDLES, SOUND_EVENTS, AUDIO])


@pytest.fixture(scope="module")
def shake(tmp_path_factory):
    return _session(tmp_path_factory, "shake", [HANDLES, MESH, SOUND_EVENTS])


def _amplitude(frames, kind, lo: float, hi: float, contact=None) -> tuple[float, int]:
    """Summed amplitude and number of frames with events of ``kind`` between lo and hi s."""
    total, n = 0.0, 0
    for k, dt, events in frames:
        if lo <= k * dt < hi:
            a = sum(e.amplitude for e in events if e.kind == kind and (contact is None or e.contact == contact))
            total += a
            n += a > 0
    return total, n


def test_slide_and_pinch_rubs_while_it_slides_and_crumples_when_pinched(slide_and_pinch):
    frames = slide_and_pinch["events"]
    assert len(frames) == load_scenario(SCENARIOS / "slide_and_pinch.yaml").frame_count
    # The slide (0.1–1.8 s: after the arch has formed, until the front edge stops): the
    # front edge rubs on the table on nearly every frame, and nothing crumples.
    rub, rub_frames = _amplitude(frames, FRICTION, 0.1, 1.8, CONTACT_TABLE)
    slide_frames = round(1.7 * 60)
    assert rub_frames >= 0.8 * slide_frames and rub > 0
    assert _amplitude(frames, CRUMPLE, 0.1, 1.8)[0] == 0.0
    # The pinch (from 2.0 s: back let go, front border squeezed): the crumpling sounds
    pinch, pinch_frames = _amplitude(frames, CRUMPLE, 2.0, 3.4)
    assert pinch_frames >= 10 and pinch > 0.05            # ∑ ∫|ΔH| dA (m): 25× a unit at gain 1
    assert slide_and_pinch["run"]["audio"]["dropped_units"] == 0


def _facing_unit(frames, lo: float, hi: float, wall: list[float], cfg: SoundConfig) -> Event:
    """The loudest crumpling resonator of the frames between lo and hi s whose image in the
    wall reaches the listener within 0.6–1.67 × as loud as it does (so the comb is deep),
    as an event of its own."""
    units = [(e.amplitude, e, i) for k, dt, ev in frames if lo <= k * dt < hi for e in ev if e.kind == CRUMPLE
             for i in range(e.resonator_count)]
    rows = np.array([e.rows[i] for _, e, i in units])
    planes = planes_of(False, 0.0, wall)
    g, _ = dipole_paths(rows[:, :3], rows[:, 3:6], rows[:, 6], np.array([cfg.listener], float),
                        np.array([p for p, _ in planes]), np.array([n for _, n in planes]), cfg.reference_size,
                        cfg.reference_distance, cfg.speed_of_sound)
    ratio = np.abs(g[:, 0, 1]) / np.maximum(np.abs(g[:, 0, 0]), 1e-300)
    facing = (ratio >= 0.6) & (ratio <= 1 / 0.6)
    assert facing.sum() >= 3, "too few units facing the wall"
    amp, e, i = max((u for u, ok in zip(units, facing) if ok), key=lambda u: u[0])
    return Event(CRUMPLE, amp, e.position, e.triangles, rows=e.rows[i:i + 1], region_ids=e.region_ids[i:i + 1])


def _notch(unit: Event, wall: list[float], cfg: SoundConfig) -> tuple[float, float, float]:
    """(measured, predicted frequency (Hz), depth) of the first notch the wall adds to one
    crumpling unit: its power spectrum with the wall over the same unit without it (one
    clip, the same variant), against c/Δ, Δ = |L − y′| − |L − y| the image's extra path
    (≈ 2d for a listener in front: the image dipole's sign is the direct one's opposite,
    so the sum cancels where the delay is one period)."""
    base = dict(table_reflection=False, limiter=False, seed=cfg.seed, paper=cfg.paper)
    with_wall = render_frames([(0, 1 / 60, [unit])], SoundConfig(walls=wall, **base))[:, 0]
    without = render_frames([(0, 1 / 60, [unit])], SoundConfig(**base))[:, 0]
    smooth = np.ones(15) / 15                                  # ~20 Hz: the comb's notch is ~10× wider
    power = lambda x: np.convolve(np.abs(np.fft.rfft(x.astype(float))) ** 2, smooth, "same")  # noqa: E731
    f = np.fft.rfftfreq(len(with_wall), 1 / FS)
    ratio = power(with_wall) / np.maximum(power(without), 1e-30)
    point, normal = np.array(wall[:3]), np.array(wall[3:])
    y = unit.rows[0, :3]
    image = y - 2 * ((y - point) @ normal) * normal
    listener = np.array(cfg.listener)
    predicted = cfg.speed_of_sound / (np.linalg.norm(listener - image) - np.linalg.norm(listener - y))
    band = (f > 0.6 * predicted) & (f < 1.4 * predicted)
    return float(f[band][np.argmin(ratio[band])]), float(predicted), float(ratio[band].min())


def test_near_wall_notches_the_sound_at_the_frequency_its_distance_gives(near_wall):
    sc = load_scenario(SCENARIOS / "near_wall.yaml")
    wall = sc.sound["walls"]
    frames = near_wall["events"]
    cfg = SoundConfig()
    near = _notch(_facing_unit(frames, 0.8, 1.45, wall, cfg), wall, cfg)    # held ~4–6 cm in front of the wall
    far = _notch(_facing_unit(frames, 2.1, 2.8, wall, cfg), wall, cfg)      # carried away, ~10–14 cm
    for measured, predicted, depth in (near, far):
        assert abs(measured - predicted) <= 0.03 * predicted
        assert depth < 0.2                                            # 7 dB down at the notch, at least
    assert far[0] < 0.8 * near[0]                                     # the pitch falls as the sheet moves away
    audio = near_wall["run"]["audio"]
    assert audio["dropped_units"] == 0 and audio["chunks"] > 0


def _region_areas(mesh: PaperMesh) -> dict[int, float]:
    X = np.asarray(mesh.vertices).reshape(-1, 3)
    F = np.asarray(mesh.triangles, np.int64).reshape(-1, 3)
    area = 0.5 * np.linalg.norm(np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]), axis=1)
    ids = np.asarray(mesh.region_ids, np.int64)
    return {int(r): float(area[ids == r].sum()) for r in np.unique(ids)}


def test_shake_resonators_are_the_regions_and_sized_by_their_area(shake):
    meshes = {int(m.frame): m for m in shake["meshes"]}
    checked, whole = 0, 0
    for k, _, events in shake["events"]:
        if not events:
            continue
        areas = _region_areas(meshes[k])
        for e in events:
            for rid, size in zip(e.region_ids, e.rows[:, 6]):
                assert int(rid) in areas, f"frame {k}: resonator of a region the mesh does not have"
                disk = np.pi * size ** 2                         # Eq. 4.1: a = √(A/π)
                assert disk <= areas[int(rid)] * 1.001, f"frame {k}: resonator larger than its region"
                checked += 1
                whole += disk >= 0.999 * areas[int(rid)]
    assert checked >= 200
    # a region is cut short only at an inner ridge (resonators.py): most resonators are whole regions
    assert whole >= 0.6 * checked
    sizes = np.concatenate([e.rows[:, 6] for _, _, ev in shake["events"] for e in ev])
    assert sizes.max() > 2 * np.median(sizes)                   # large flapping regions and small ones
    assert shake["run"]["audio"]["dropped_units"] == 0


def test_a_session_sounds_with_the_bank_of_its_sheets_paper(tmp_path):
    run = simulate_scenario(SCENARIOS / "cylinder_bend.yaml", tmp_path / "news.mcap", topics=[HANDLES], audio={},
                            paper="newspaper")
    assert run["audio"]["bank"].startswith("newspaper paper")
    run = simulate_scenario(SCENARIOS / "cylinder_bend.yaml", tmp_path / "given.mcap", topics=[HANDLES],
                            audio={"paper": "tracing"}, paper="newspaper")
    assert run["audio"]["bank"].startswith("tracing paper")                # the caller's word wins
