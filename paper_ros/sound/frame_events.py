"""One frame of Algorithm 4's analysis: the events and each event's resonators.

    source = SoundEventSource(SoundConfig())
    events = source.frame(surface, tears)   # a frame's SoundSurface and tear advances
                                            # (paper_ros.run.frame makes both from the sheet)
"""
from __future__ import annotations

from paper_ros.sound.config import SoundConfig
from paper_ros.sound.events import Event, EventDetector, TearAdvance
from paper_ros.sound.resonators import RegionGraph
from paper_ros.sound.surface import SoundSurface


class SoundEventSource:
    def __init__(self, cfg: SoundConfig):
        self.cfg = cfg
        self.detector = EventDetector(cfg.grid_spacing, cfg.crumple_threshold, cfg.friction_min_speed)

    def frame(self, surface: SoundSurface, tears: list[TearAdvance] = ()) -> list[Event]:
        events = self.detector.detect(surface, tears)
        if events:
            graph = RegionGraph(surface, self.cfg.a_max)
            for e in events:
                e.resonators = graph.resonators_for(e.triangles)
        return events
