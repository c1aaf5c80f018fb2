"""The main job (``make demo``): a newcomer's first run through the report's calculations."""

from __future__ import annotations

from typing import Any

import numpy as np

from .model import REPORT_FRAMES, Robot, frame_table


def run(out: str = "out", arm: str = "puma761", as_json: bool = False) -> Any:
    """Print the frame tables at JntAng = 0, Head = 0 for both arm presets.

    Args:
        out: folder for the demo's files.
        arm: the arm to run the main job on (the lab's is ``puma761``).
        as_json: return a mapping instead of printing.
    """
    result: dict[str, Any] = {}
    for name in ("puma761", "puma560"):
        robot = Robot(name)
        q = np.zeros(6)
        P = robot.placements(q)
        loc = robot.loc(q)
        result[name] = {"loc": list(loc), "frames": {n: P[n] for n in REPORT_FRAMES}}
        if not as_json:
            print(f"\n{name} at JntAng = 0, Head = 0: Loc = {loc}")
            print(frame_table(P, REPORT_FRAMES))
    return result if as_json else None
