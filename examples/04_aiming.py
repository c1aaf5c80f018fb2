"""Aim both cameras at a 3-D point and check it lands in the image centre (TR 259 §10).

Run: python examples/04_aiming.py
"""

import numpy as np

from puma_head import Robot
from puma_head.exceptions import CannotAim


def main() -> None:
    robot = Robot("puma761")
    q = np.radians([10, -35, 75, 0, 35, 0])
    point = np.array([850.0, 1600.0, 250.0])  # a table point, LAB mm
    head = robot.aim(point, q)
    print(f"head (alt, azL, azR) = {np.degrees(head).round(4).tolist()} deg")
    for eye in ("left", "right"):
        print(f"  {eye:5}: pixel {robot.project(point, q, head, eye).round(9).tolist()}")
    # many points at once
    rng = np.random.default_rng(1)
    pts = point + rng.normal(0, 100, (5, 3))
    print("batched:\n", np.degrees(robot.aim(pts, q)).round(3))
    try:
        robot.aim(robot.placement("flange", q)[:3, 3], q)
    except CannotAim as exc:
        print("the flange itself:", exc)


if __name__ == "__main__":
    main()
