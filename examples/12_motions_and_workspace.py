"""VAL's motions on the rig, and a map of where the arm can reach and the head can look.

1. The rig runs a little VAL program at SPEED 50: APPRO a location above the table, MOVES
   down onto it, DEPARTS, then MOVE back. Each motion is checked whole, then sent, and kept
   in ``rig.history``. One plot shows the joint speeds against their limits; the meshcat page
   plays the whole program.
2. A MOVES through the wrist singularity is refused before anything moves, with the
   fraction of the line where it fails.
3. The table map of the 761: reachable with the cameras looking straight down, the best
   manipulability, and what both eyes can fixate from a survey pose (PNG and meshcat page).

Run: python examples/12_motions_and_workspace.py [out/motion]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from puma_head import JntAng, Loc, Rig, Robot, motion, workspace
from puma_head.exceptions import Unreachable
from puma_head.viz import Viewer


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/motion")
    out.mkdir(parents=True, exist_ok=True)

    # 1. a VAL program on the rig
    # a 120 mm pointer along T6 z: (O, A, T) = (90, -90, 0) is the identity rotation in VAL
    rig = Rig("puma560", tool=Loc(0, 0, 120, 90, -90, 0))
    rig.move(JntAng(10, -40, 70, 5, 60, 0))
    rig.speed = 50
    above = Loc(450, 100, -150, 0, 90, 0)  # A = 90: the pointer points down
    start = rig.q
    rig.appro(above, 80)  # joint-interpolated, 80 mm above
    rig.move(above, path="straight")  # MOVES down onto it
    rig.depart(80, path="straight")  # DEPARTS
    rig.move(JntAng.from_radians(start))  # MOVE back
    program = rig.history[1:]
    for traj in program:
        print(f"{traj.kind:>8}: {traj.duration:.3f} s, {len(traj)} samples, ends {traj.config}")
    vmax, amax, _ = motion.limits(rig.robot, rig.speed)
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True, constrained_layout=True)
    t0 = 0.0
    colours = plt.get_cmap("tab10").colors
    for k, traj in enumerate(program):
        for j in range(6):  # one colour per joint, all through the program
            label = f"J{j + 1}" if k == 0 else None
            axes[0].plot(
                t0 + traj.t, np.abs(traj.qd[:, j]) / vmax[j], color=colours[j], label=label
            )
            axes[1].plot(t0 + traj.t, np.abs(traj.qdd[:, j]) / amax[j], color=colours[j])
        axes[0].text(t0 + traj.duration / 2, 1.05, traj.kind, ha="center", fontsize=9)
        t0 += traj.duration
    axes[0].legend(loc="upper center", bbox_to_anchor=(0.5, 0.88), ncol=6, fontsize=8)
    axes[0].set_ylim(0, 1.15)
    # the limits a path keeps at SPEED p: velocity x p, acceleration x p^2 (motion.limits)
    axes[0].set_ylabel(f"|qd| / (limit x {rig.speed:g} %)")
    axes[1].set_ylabel(f"|qdd| / (limit x {rig.speed / 100:g}²)")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(
        "APPRO, MOVES, DEPARTS, MOVE at SPEED 50: every joint within its limits, scaled by SPEED"
    )
    for ax in axes:
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
    fig.savefig(out / "joint_speeds.png", dpi=110)
    plt.close(fig)
    scene = Viewer(rig.robot)
    try:
        names = ["APPRO", "MOVES", "DEPARTS", "MOVE"]  # the program's four motions, in turn
        frames = scene.animate(program, fps=25, names=names)
        scene.frame()  # on the TOOL's path: its start, end and each motion's label
        scene.save_html(out / "program.html")
    finally:
        scene.close()
    print(f"wrote {out / 'joint_speeds.png'} and {out / 'program.html'} ({frames} frames)")

    # 2. a line through the wrist singularity
    robot = Robot("puma560", tool=Loc(0, 0, -56.25, 90, -90, 0))  # TOOL at the wrist centre
    q0 = np.radians([10, -40, 70, 5, 20, 0])
    q1 = q0.copy()
    q1[4] = np.radians(-20)
    try:
        motion.moves(robot, q0, robot.placement("tool", q1))
    except Unreachable as exc:
        print(f"refused: {exc.reason} at {exc.fraction:.3f} of the line")

    # 3. the table map
    r761 = Robot("puma761")
    z = -150.0  # the simulated table's top, 750 mm above the floor
    xs, ys = np.arange(-495.0, 500.0, 10.0), np.arange(705.0, 1700.0, 10.0)
    survey = workspace.survey_pose(r761, 0.0, 1200.0, z, 500.0)
    tmap = workspace.table_map(r761, z, (xs, ys), workspace.eye_tool(r761, 400.0), view=survey)
    s = tmap.summary()
    print(
        f"table map: {int(s['points'])} points, reachable {s['reachable']:.0%}, visible from "
        f"the survey pose {s['visible']:.0%}, both {s['both']:.0%}"
    )
    png = tmap.plot(out / "workspace.png")
    scene = Viewer(r761)
    try:
        centre = np.array([0.0, 1200.0, z])
        scene.show(survey, r761.aim(centre, survey), fixation=centre)
        scene.table_map(tmap)
        corners = tmap.points()[[0, -1]]  # the map's two far corners [mm]
        scene.frame([*corners, r761.placement("lab", survey)[:3, 3], centre])
        scene.save_html(out / "workspace.html")
    finally:
        scene.close()
    print(f"wrote {png} and {out / 'workspace.html'}")


if __name__ == "__main__":
    main()
