"""The robot in a browser: a meshcat scene written as a self-contained HTML page.

Run: python examples/08_viewer.py [out/scene.html]
"""

import sys

import numpy as np

from puma_head import Robot
from puma_head.viz import Viewer


def main(path: str = "out/scene.html") -> None:
    robot = Robot("puma761")
    q = np.radians([10, -35, 75, 0, 35, 0])
    point = np.array([850.0, 1600.0, 250.0])
    head = robot.aim(point, q)
    scene = Viewer(robot)
    try:
        scene.show(q, head, fixation=point)
        # the camera on what show() drew and labelled, from above and across the gaze
        scene.frame(direction=(-0.62, 0.21, 0.75), fill=0.9)
        print(f"wrote {scene.save_html(path)}; a live viewer was at {scene.url()}")
    finally:
        scene.close()


if __name__ == "__main__":
    main(*sys.argv[1:2])
