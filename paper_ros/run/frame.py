"""One frame handed from the core to whoever publishes or records it: the
sheet's snapshot of arrays and that frame's sound events with their
resonators (Algorithm 4), made once.

    frames = FrameBuilder(sheet, SoundConfig())
    frame = frames.frame(sheet.step())      # frame.sheet: SheetFrame, frame.events: [Event]
"""
from __future__ import annotations

from dataclasses import dataclass, field

from paper_ros.sheet.frame import SheetFrame, snapshot
from paper_ros.sheet.report import StepReport
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.events import TearAdvance
from paper_ros.sound.frame_events import SoundEventSource
from paper_ros.sound.surface import SoundSurface


@dataclass(frozen=True)
class Frame:
    sheet: SheetFrame
    events: list = field(default_factory=list)   # sound.events.Event, each with its resonators
    sound_error: str = ""                          # why the sound analysis skipped this frame ("" if it ran)


def sound_surface(frame: SheetFrame) -> SoundSurface:
    """What the sound side reads of a frame (Sec. 4.3.2): S_P, its regions, what holds or touches it."""
    return SoundSurface(frame.X, frame.P, frame.F, frame.region_ids, frame.region_kinds, frame.rulings, frame.V,
                        frame.anchored, frame.table_contacts, frame.self_contacts, frame.table_height)


def tear_advances(frame: SheetFrame) -> list[TearAdvance]:
    """The tearing core's advances of the frame as the sound side's TearAdvance (Sec. 4.4)."""
    return [TearAdvance(a.tip, a.speed, a.length, a.triangle) for a in frame.tear_advances]


class FrameBuilder:
    """The frames of one sheet; ``sound``: the event analysis' config (None or
    ``sound: false``: frames carry no events)."""

    def __init__(self, sheet, sound: SoundConfig | None = None):
        self.sheet = sheet
        self.source = SoundEventSource(sound) if sound is not None and sound.sound else None

    def frame(self, report: StepReport) -> Frame:
        """The frame the sheet's last step left (``report``). A failure of the sound
        analysis leaves the frame silent and says why (it must not stop the simulation)."""
        snap = snapshot(self.sheet, report)
        if self.source is None:
            return Frame(snap)
        try:
            return Frame(snap, self.source.frame(sound_surface(snap), tear_advances(snap)))
        except Exception as exc:  # noqa: BLE001 — the sheet's frame is published all the same
            return Frame(snap, [], f"{type(exc).__name__}: {exc}")


__all__ = ["Frame", "FrameBuilder", "sound_surface", "tear_advances"]
