"""Closed-form inverse kinematics: every solution with its VAL configuration.

Run: python examples/03_ik.py
"""

import numpy as np

from puma_head import Robot
from puma_head.exceptions import Unreachable


def main() -> None:
    robot = Robot("puma560")
    q = np.radians([20, -60, 150, 30, 40, 50])
    loc = robot.loc(q)
    print(f"q = {np.degrees(q).round(3).tolist()} deg gives {loc}")
    for sol in robot.ik_solutions(loc, near=q):
        print(f"  {np.degrees(sol.q).round(3).tolist()}  {sol.config}")
    print("RIGHTY only:", np.degrees(robot.ik(loc, config="RIGHTY")).round(1).tolist())
    try:
        robot.ik_or_raise((5000, 0, 0, 0, 0, 0))
    except Unreachable as exc:
        print("5 m away:", exc)


if __name__ == "__main__":
    main()
