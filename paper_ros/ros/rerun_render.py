"""A recorded bag → a rerun recording (.rrd), offline.

Each topic's messages are logged on the ``sim_time`` timeline (message
header stamps when present, else the recording time): the finger handles
(3D points, tangent-plane normals, grip state) and a per-frame handle count;
the sheet (PaperMesh) as paper, a white shaded Mesh3D; the analysis overlays
(regions coloured by kind, rulings, singular and junction points, table and
self contacts, resonators as discs, Fig. 2.1 and 4.9) as entities of their
own; the 2D pattern view of every thesis figure (triangle edges, outline,
regions, tears); the isometry measures and singular-point count as scalars;
the sound events per kind and the audio: its waveform envelope on the
timeline, a spectrogram (Fig. 4.4), and the WAV as an audio asset logged
where the sound starts on sim_time, so the Audio view plays it with the
timeline. A bag with sound events but no /paper/audio is given its audio
here, synthesized offline with the default sound settings.

The recording carries its default view (``default_blueprint``): the sheet in
3D with the camera framed on it and the overlays switched off (a user
switches them on in the blueprint panel), the pattern, the audio, the
spectrogram and the scalars.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from paper_msgs.msg import AudioChunk, Handles, PaperMesh, SoundEvents
from rclpy.serialization import deserialize_message
from scipy.spatial.transform import Rotation

from paper_ros.io.bag import BagReader
from paper_ros.ros.conversions import SoundMessageError, sound_arrays_from_msg
from paper_ros.ros.topics import AUDIO, HANDLES, MESH, SOUND_EVENTS
from paper_ros.sheet.tearing.fibers import tear_masks
from paper_ros.sound.analysis import spectrogram_image
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.engine import render_frames
from paper_ros.sound.events import vertex_normals

FLAT = np.array([140, 204, 115], np.uint8)     # thesis figures: flat regions green
CURVED = np.array([178, 115, 204], np.uint8)   # curved regions purple
PAPER = np.array([246, 244, 238], np.uint8)    # the sheet as a person sees it
DESK = [58, 62, 68]                            # the 3D view's background: paper reads on a dark desk
# Analysis overlays: in the recording, off in the default view.
OVERLAYS = ("world/regions", "world/rulings", "world/singular", "world/junctions", "world/table_contacts",
            "world/self_contacts", "world/resonators", "world/handles/normals")


def log_handles(msg: Handles, rec: rr.RecordingStream) -> None:
    """Log one Handles message: points, normals (finger plane z axis), grip colours."""
    if not msg.handles:
        rec.log("world/handles", rr.Clear(recursive=True))
        return
    pos = np.array([[h.target.position.x, h.target.position.y, h.target.position.z] for h in msg.handles])
    quat = np.array([[h.target.orientation.x, h.target.orientation.y, h.target.orientation.z,
                      h.target.orientation.w] for h in msg.handles])
    normals = Rotation.from_quat(quat).apply([0.0, 0.0, 0.01])
    colors = np.array([[230, 80, 40] if h.grip else [120, 120, 120] for h in msg.handles], dtype=np.uint8)
    labels = [h.id for h in msg.handles]
    rec.log("world/handles", rr.Points3D(pos, colors=colors, radii=0.002, labels=labels))
    rec.log("world/handles/normals", rr.Arrows3D(origins=pos, vectors=normals, colors=colors))
    uv = np.array([[h.pattern_u, h.pattern_v] for h in msg.handles])
    rec.log("pattern/handles", rr.Points2D(uv, colors=colors, radii=0.002, labels=labels))
    rec.log("stats/handles", rr.Scalars(float(len(msg.handles))))


def log_mesh(msg: PaperMesh, rec: rr.RecordingStream) -> None:
    """Log one PaperMesh: the 3D sheet, its contacts, the pattern view, the isometry measures."""
    X = np.asarray(msg.vertices, float).reshape(-1, 3)
    P = np.asarray(msg.pattern_vertices, float).reshape(-1, 2)
    F = np.asarray(msg.triangles, np.uint32).reshape(-1, 3)
    kinds = np.asarray(msg.region_kinds, np.uint8)
    # Per-vertex colour: curved if any triangle around it is curved.
    curved = np.zeros(len(X), bool)
    if len(kinds):
        curved[F[kinds == PaperMesh.KIND_CURVED].ravel()] = True
    colors = np.where(curved[:, None], CURVED, FLAT)
    normals = vertex_normals(X, F) if len(F) else None
    rec.log("world/sheet", rr.Mesh3D(vertex_positions=X, triangle_indices=F, vertex_normals=normals,
                                     albedo_factor=PAPER, face_rendering="DoubleSided"))
    rec.log("world/regions", rr.Mesh3D(vertex_positions=X, triangle_indices=F, vertex_normals=normals,
                                       vertex_colors=colors, face_rendering="DoubleSided"))
    for name, idx in (("table_contacts", msg.table_contacts), ("self_contacts", msg.self_contacts)):
        idx = np.asarray(idx, np.int64)
        rec.log(f"world/{name}", rr.Points3D(X[idx] if len(idx) else np.zeros((0, 3)), radii=0.0008,
                                             colors=[80, 80, 220] if name == "table_contacts" else [220, 60, 60]))
    edges = np.sort(np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1)
    edges = np.unique(edges, axis=0)
    rec.log("pattern/triangles", rr.LineStrips2D(P[edges], radii=0.0002, colors=[120, 120, 120]))
    offs = np.asarray(msg.boundary_offsets, np.int64)
    bv = np.asarray(msg.boundary_vertices, np.int64)
    loops = [np.r_[bv[a:b], bv[a]] for a, b in zip(offs[:-1], offs[1:]) if b > a]
    rec.log("pattern/outline", rr.LineStrips2D([P[lp] for lp in loops], radii=0.0005, colors=[20, 20, 20]))
    log_structure(msg, X, P, F, kinds, rec)
    rec.log("stats/c_mean_pct", rr.Scalars(100.0 * msg.c_mean))
    rec.log("stats/n_comp_pct", rr.Scalars(100.0 * msg.n_comp))


def log_structure(msg: PaperMesh, X, P, F, kinds, rec: rr.RecordingStream) -> None:
    """S_G as in Fig. 2.1: regions (pattern triangles coloured flat/curved),
    rulings (purple), singular points (red) and junctions (yellow), in 3D and
    in the pattern view."""
    if len(kinds):
        tri_col = np.where((kinds == PaperMesh.KIND_CURVED)[:, None], CURVED, FLAT)
        rec.log("pattern/regions", rr.LineStrips2D(P[np.c_[F, F[:, :1]]], radii=0.00025, colors=tri_col))
    R = np.asarray(msg.rulings, np.int64).reshape(-1, 2)
    rec.log("world/rulings", rr.LineStrips3D(X[R] if len(R) else np.zeros((0, 2, 3)), radii=0.0004,
                                             colors=[110, 40, 140]))
    rec.log("pattern/rulings", rr.LineStrips2D(P[R] if len(R) else np.zeros((0, 2, 2)), radii=0.0004,
                                               colors=[110, 40, 140]))
    for name, idx, col, r in (("singular", msg.singular_vertices, [220, 30, 30], 0.0018),
                              ("junctions", msg.junction_vertices, [240, 210, 30], 0.0012)):
        idx = np.asarray(idx, np.int64)
        rec.log(f"world/{name}", rr.Points3D(X[idx] if len(idx) else np.zeros((0, 3)), radii=r, colors=col))
        rec.log(f"pattern/{name}", rr.Points2D(P[idx] if len(idx) else np.zeros((0, 2)), radii=r, colors=col))
    rec.log("stats/singular_points", rr.Scalars(float(len(msg.singular_vertices))))
    log_tears(msg, rec)


def log_tears(msg: PaperMesh, rec: rr.RecordingStream) -> None:
    """Tears (Ch. 3): detailed paths in 3D and in the pattern, coarse tips in the pattern,
    pieces and torn length as scalars."""
    det3 = [np.asarray(t.detail_points, float).reshape(-1, 3) for t in msg.tears]
    det2 = [np.asarray(t.detail_pattern_points, float).reshape(-1, 2) for t in msg.tears]
    coarse = [np.asarray(t.pattern_points, float).reshape(-1, 2) for t in msg.tears]
    strips = [s for d3, d2 in zip(det3, det2) for s in lip_runs(d3, d2)]
    rec.log("world/tears", rr.LineStrips3D(strips, radii=0.0004, colors=[200, 40, 20]))
    rec.log("pattern/tears", rr.LineStrips2D([d for d in det2 if len(d) > 1], radii=0.0002, colors=[200, 40, 20]))
    tips = np.array([c[-1] for c, t in zip(coarse, msg.tears) if len(c) and t.active]).reshape(-1, 2)
    rec.log("pattern/tear_tips", rr.Points2D(tips, radii=0.0012, colors=[255, 120, 0]))
    torn = sum(float(np.linalg.norm(np.diff(c, axis=0), axis=1).sum()) for c in coarse if len(c) > 1)
    rec.log("stats/torn_length_m", rr.Scalars(torn))
    rec.log("stats/pieces", rr.Scalars(float(len(set(msg.piece_ids))) if len(msg.piece_ids) else 1.0))


def lip_runs(points: np.ndarray, pattern: np.ndarray, stretch: float = 3.0) -> list[np.ndarray]:
    """A tear's detailed path in 3D cut into runs that stay on one lip: a point on the
    cut lands on either side, and once the lips part, a step between them spans the
    opening (in 3D ``stretch`` × longer than in the pattern, and over 1 mm)."""
    if len(points) < 2:
        return []
    step3 = np.linalg.norm(np.diff(points, axis=0), axis=1)
    step2 = np.linalg.norm(np.diff(pattern, axis=0), axis=1) if len(pattern) == len(points) else step3
    cut = np.flatnonzero((step3 > stretch * step2) & (step3 > 1e-3)) + 1
    return [r for r in np.split(points, cut) if len(r) > 1]


def log_tear_masks(msg: PaperMesh, rec: rr.RecordingStream, pixel: float = 2.5e-4, band: float = 0.001) -> None:
    """T_left / T_right of each tear of the last frame (Fig. 3.24), as images for renderers."""

    P = np.asarray(msg.pattern_vertices, float).reshape(-1, 2)
    for t in msg.tears:
        d = np.asarray(t.detail_pattern_points, float).reshape(-1, 2)
        left, right = tear_masks(d, P.min(axis=0), P.max(axis=0), pixel, band)
        rec.log(f"pattern/tear_masks/{t.id}/left", rr.Image(left.T[::-1]), static=True)
        rec.log(f"pattern/tear_masks/{t.id}/right", rr.Image(right.T[::-1]), static=True)


KIND_NAMES = ("crumple", "friction", "tear")


def log_sound_events(msg: SoundEvents, rec: rr.RecordingStream) -> None:
    """Events per kind as scalars; every resonator as a point sized by a, coloured constrained/free."""
    kinds = np.asarray(msg.kinds, np.uint8)
    counts = np.bincount(kinds[kinds < 3], minlength=3)
    for name, n in zip(KIND_NAMES, counts):
        rec.log(f"sound/events/{name}", rr.Scalars(float(n)))
    centres = np.asarray(msg.centers, float).reshape(-1, 3)
    radii = np.maximum(0.1 * np.asarray(msg.sizes, float), 5e-4)
    colors = np.where(np.asarray(msg.constrained, bool)[:, None], [90, 90, 90], [230, 140, 30]).astype(np.uint8)
    rec.log("world/resonators", rr.Points3D(centres, radii=radii if len(radii) else None,
                                            colors=colors.reshape(-1, 3)))


def log_audio(samples: np.ndarray, fs: int, t0: float, rec: rr.RecordingStream, envelope_ms: float = 5.0) -> None:
    """The waveform's peak envelope on the sim_time timeline, the spectrogram
    image and the audio itself (WAV asset), for a (n, channels) float stream
    starting at simulation time t0."""
    import io

    from scipy.io import wavfile


    mono = samples.mean(axis=1) if samples.ndim == 2 else samples
    step = max(1, int(fs * envelope_ms / 1000))
    n = len(mono) // step
    if n:
        env = np.abs(mono[: n * step]).reshape(n, step).max(axis=1)
        times = t0 + (np.arange(n) * step) / fs
        rec.send_columns("audio/envelope", indexes=[rr.TimeColumn("sim_time", duration=times)],
                         columns=rr.Scalars.columns(scalars=env))
    rec.log("audio/spectrogram", rr.Image(spectrogram_image(mono, fs)), static=True)
    log_spectrogram_timeline(mono, fs, t0, rec)
    buf = io.BytesIO()
    wavfile.write(buf, fs, np.round(np.clip(samples, -1, 1) * 32767).astype(np.int16))
    rec.set_time("sim_time", duration=t0)           # the Audio view plays it from here, with the timeline
    rec.log("audio/clip", rr.AssetAudio(contents=buf.getvalue(), media_type="audio/wav"))


def log_spectrogram_timeline(mono: np.ndarray, fs: int, t0: float, rec: rr.RecordingStream,
                             window: float = 1.0, step: float = 0.1, max_images: int = 600) -> None:
    """On the sim_time timeline, the spectrogram of the last ``window`` seconds
    every ``step`` seconds (Fig. 4.4 as the session plays)."""

    n_win = int(window * fs)
    hop = max(int(step * fs), int(len(mono) / max_images) + 1)
    for end in range(hop, len(mono) + 1, hop):
        seg = mono[max(0, end - n_win):end]
        if len(seg) < n_win:
            seg = np.r_[np.zeros(n_win - len(seg), mono.dtype), seg]
        rec.set_time("sim_time", duration=t0 + end / fs)
        rec.log("audio/spectrogram_live", rr.Image(spectrogram_image(seg, fs, height=128, width=200)))


# topic -> (message type, its frame counter, how it is drawn)
_DRAWN = {
    HANDLES: (Handles, lambda m: m.sequence, log_handles),
    MESH: (PaperMesh, lambda m: m.frame, log_mesh),
    SOUND_EVENTS: (SoundEvents, lambda m: m.frame, log_sound_events),
}


def render_bag(bag: str | Path, out: str | Path, progress: Callable[[int], None] | None = None) -> dict:
    """Write ``out`` (.rrd) from ``bag``; returns counts per topic drawn.

    progress: called with the number of messages handled so far.
    """
    reader = BagReader(bag)
    rec = rr.RecordingStream("paper_ros", recording_id=Path(bag).stem)
    rec.save(str(out))
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    drawn: dict[str, int] = {}
    chunks, frames, fs, t_audio, last_mesh = [], [], 44100, None, None
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)      # the sheet's extent over the session
    size = 0.0                                              # and its largest extent in one frame
    for i, m in enumerate(reader.messages()):
        if m.topic == AUDIO:
            a = deserialize_message(m.data, AudioChunk)
            data = np.asarray(a.float32_data if a.sample_format == "F32LE" else
                              np.asarray(a.int16_data, np.float32) / 32767.0, np.float32)
            chunks.append(data.reshape(-1, max(a.channels, 1)))
            fs = a.sample_rate
            if t_audio is None:
                t_audio = a.header.stamp.sec + a.header.stamp.nanosec * 1e-9
            drawn[AUDIO] = drawn.get(AUDIO, 0) + 1
        if m.topic == SOUND_EVENTS:
            frames.append(deserialize_message(m.data, SoundEvents))
        if m.topic == MESH:
            last_mesh = m.data
        if m.topic in _DRAWN:
            msg_type, sequence, log = _DRAWN[m.topic]
            msg = deserialize_message(m.data, msg_type)
            rec.set_time("sim_time", duration=msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
            rec.set_time("frame", sequence=int(sequence(msg)))
            log(msg, rec)
            drawn[m.topic] = drawn.get(m.topic, 0) + 1
            if m.topic == MESH and len(msg.vertices):
                X = np.asarray(msg.vertices, float).reshape(-1, 3)
                lo, hi = np.minimum(lo, X.min(axis=0)), np.maximum(hi, X.max(axis=0))
                size = max(size, float(np.linalg.norm(X.max(axis=0) - X.min(axis=0))))
        if progress is not None:
            progress(i + 1)
    if last_mesh is not None:
        mesh = deserialize_message(last_mesh, PaperMesh)
        if mesh.tears:
            log_tear_masks(mesh, rec)
    if chunks:
        log_audio(np.concatenate(chunks), fs, t_audio or 0.0, rec)
    elif frames:
        samples, fs = _synthesize(frames)
        t0 = frames[0].header.stamp.sec + frames[0].header.stamp.nanosec * 1e-9
        log_audio(samples, fs, t0, rec)
        drawn["synthesized_audio_s"] = len(samples) / fs
    rec.send_blueprint(default_view(lo, hi, size, sound=bool(chunks or frames)))
    rec.flush()
    rec.disconnect()  # writes the .rrd footer
    return {"drawn": drawn, "errors": [str(e) for e in reader.errors]}


def framing(lo: np.ndarray, hi: np.ndarray, size: float) -> rrb.EyeControls3D:
    """An orbital camera on the sheet: looking at the centre of its extent over the
    session (lo, hi) from the front and above (the listener's side), at the distance
    where a sheet ``size`` across (its largest extent in one frame) fills most of a
    60° view, and following the sheet as it moves."""
    if not np.all(np.isfinite(lo)):
        lo, hi, size = np.zeros(3), np.array([0.1, 0.1, 0.0]), 0.14
    centre = 0.5 * (lo + hi)
    radius = max(0.5 * size, 0.02)
    direction = np.array([0.0, -0.75, 0.66])
    eye = centre + 1.8 * radius * direction / np.linalg.norm(direction)
    return rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=eye, look_target=centre, eye_up=[0.0, 0.0, 1.0],
                             tracking_entity="world/sheet")


def default_view(lo: np.ndarray, hi: np.ndarray, size: float, sound: bool = True) -> rrb.Blueprint:
    """The view a recording opens with: the paper in 3D, framed; the pattern; the audio,
    its spectrogram and the scalars; the analysis overlays off (OVERLAYS)."""
    sheet = rrb.Spatial3DView(name="Sheet", origin="world", eye_controls=framing(lo, hi, size), background=DESK,
                              overrides={path: rrb.EntityBehavior(visible=False) for path in OVERLAYS})
    # (the tear masks are images in pixels: in the pattern's view they would dwarf the metres)
    side = [rrb.Spatial2DView(name="Pattern", origin="pattern", contents=["+ $origin/**", "- /pattern/tear_masks/**"])]
    if sound:
        side += [rrb.AudioView(name="Audio", origin="audio/clip"),
                 rrb.Spatial2DView(name="Spectrogram", origin="audio/spectrogram_live")]
    side += [rrb.TimeSeriesView(name="Sound events", origin="sound/events"),
             rrb.TimeSeriesView(name="Measures", origin="stats")]
    return rrb.Blueprint(rrb.Horizontal(sheet, rrb.Vertical(*side), column_shares=[3, 2]), collapse_panels=True)


def _synthesize(frames: list) -> tuple[np.ndarray, int]:
    """Audio of recorded SoundEvents (default sound settings); bad frames are skipped."""

    def good():
        for f in frames:
            try:
                yield f.frame, f.frame_dt, sound_arrays_from_msg(f)
            except SoundMessageError:
                continue
    cfg = SoundConfig()
    return render_frames(good(), cfg), cfg.sample_rate
