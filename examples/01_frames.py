"""The report's frames at JntAng = 0, Head = 0, for both arm presets (TR 259 §3, Figure 1).

Run: python examples/01_frames.py
"""

import numpy as np

from puma_head import Robot
from puma_head.model import REPORT_FRAMES, frame_table


def main() -> None:
    for arm in ("puma761", "puma560"):
        robot = Robot(arm)
        q = np.zeros(6)
        print(f"{arm}: Loc = {robot.loc(q)}")
        print(frame_table(robot.placements(q), REPORT_FRAMES), end="\n\n")
    robot = Robot("puma761")
    T_lab_flange = robot.placement("flange", np.zeros(6))
    print("FLANGE in LAB (T_lab_flange), mm:\n", np.round(T_lab_flange, 3))
    print(
        "CamPos of the left camera in FLANGE at Head = 0:\n",
        np.round(robot.campos((0, 0, 0), "left"), 3),
    )


if __name__ == "__main__":
    main()
