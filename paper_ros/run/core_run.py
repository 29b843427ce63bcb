"""Run a scenario straight through the sheet core, without ROS (tests,
benchmarks, notebooks): the same sheet, parameters and handle stream the
simulation node would see, frame by frame.

    sheet, reports = run_scenario("config/scenarios/first_sharp_feature.yaml")
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from paper_ros.io.scenario import Scenario, load_scenario
from paper_ros.run.timeline import Timeline
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.sheet import Sheet, StepReport
from paper_ros.sheet.tearing.two_hand_sheet import TwoHandSheet


def make_sheet(outline, cfg: SheetConfig):
    """The sheet of ``cfg.mode``: the simulated Sheet, or the two-hand procedural tear (Sec. 3.2)."""
    if cfg.mode == "two_hand":
        return TwoHandSheet(outline, cfg)
    return Sheet(outline, cfg)


def sheet_for(scenario: Scenario, **overrides) -> Sheet:
    """The scenario's sheet: outline, paper, seed, its sheet params, then ``overrides``; pre-set creases applied."""
    values = {"paper": scenario.sheet.paper, "seed": scenario.seed, **scenario.sheet.params, **overrides}
    sheet = make_sheet(scenario.sheet.outline, SheetConfig.from_dict(values))
    for a, b, angle in scenario.sheet.creases:
        sheet.add_crease(a, b, angle)
    return sheet


def run_scenario(scenario: str | Path | Scenario, frames: int | None = None,
                 on_frame: Callable[[int, Sheet, StepReport], bool | None] | None = None,
                 sheet: Sheet | None = None, start: int = 0, **overrides) -> tuple[Sheet, list[StepReport]]:
    """Step the sheet once per handle message of the scenario (its rate), from
    frame ``start``. ``on_frame`` may return True to stop early. Returns the
    sheet and the step reports."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    sheet = sheet or sheet_for(sc, **overrides)
    timeline = Timeline(sc)
    n = sc.frame_count if frames is None else min(frames, sc.frame_count)
    reports = []
    for k in range(start, n):
        sheet.set_handles(timeline.at(k / sc.rate))
        r = sheet.step()
        reports.append(r)
        if on_frame is not None and on_frame(k, sheet, r):
            break
    return sheet, reports
