"""Gaze control, closed loop: the head holds a moving target in both eyes (TR 259 §1).

At 30 Hz with a 2-frame video delay and 0.3 px of pixel noise, on the lab's puma761:

1. pursuit of a target on a sinusoid (±250 mm at 0.4 Hz, 1.6 m away), with prediction (the
   controller's Kalman filter) and without it (acting on the delayed error);
2. a still target while the arm makes a VAL MOVE at SPEED 50, with the VOR (the arm's rates
   fed forward through the head Jacobians) and without;
3. a 12 degree target jump: one saccade, then pursuit.

Writes gaze_control.png: the retinal error of the left eye in each run.

Run: python examples/13_gaze_control.py [out]
"""

import sys
from pathlib import Path

import matplotlib
import numpy as np

from puma_head import Robot, control, motion

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)
    robot = Robot("puma761")
    q = np.radians([10, -35, 75, 0, 35, 0])
    sine, jump = control.target(robot, q, "sine"), control.target(robot, q, "jump")
    still = control.target(robot, q, "sine")(0.0)
    move = motion.move(robot, q, q + np.radians([20, 6, -10, 15, 10, 20]), speed=50)
    runs = {
        "pursuit": [
            ("with prediction", control.GazeController(robot), dict(target=sine, q=q), 6.0),
            ("delayed error only", control.GazeController(robot, predict=False),
             dict(target=sine, q=q), 6.0),
        ],
        "VOR during a MOVE at SPEED 50": [
            ("VOR on", control.GazeController(robot), dict(target=lambda t: still, arm=move), 1.6),
            ("VOR off", control.GazeController(robot, vor=False),
             dict(target=lambda t: still, arm=move), 1.6),
        ],
        "a 12 degree jump": [
            ("saccade, then pursuit", control.GazeController(robot), dict(target=jump, q=q), 2.0)
        ],
    }  # fmt: skip
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), constrained_layout=True)
    for ax, (title, cases) in zip(axes, runs.items()):
        for label, c, kw, seconds in cases:
            tgt = kw.pop("target")
            rec = control.run(robot, c, tgt, seconds, noise_px=0.3, seed=1, **kw)
            after = {"pursuit": 1.5, "a 12 degree jump": 1.25}.get(title, 0.0)
            rms = rec.rms_servo_px(after)  # the gaze benchmark's measure: every servo step
            print(f"{title}, {label}: RMS retinal error {rms:.2f} px at every servo step "
                  f"(after {after:g} s), {len(rec.saccades())} saccade(s)")  # fmt: skip
            (line,) = ax.plot(
                rec.t, np.linalg.norm(rec.error_px[:, 0], axis=-1), label=f"{label}: {rms:.2f} px"
            )
            saccades = rec.saccades()
            for ev in saccades:  # in the run's own colour: whose saccade each line is
                ax.axvline(ev.t, color=line.get_color(), ls=":", lw=1)
            if saccades:
                ax.plot([], [], color=line.get_color(), ls=":", lw=1,
                        label=f"{label}: its saccades ({len(saccades)})")  # fmt: skip
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylim(bottom=0.0)
        ax.set_title(title)
        ax.set_ylabel("left-eye error [px]")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s] (each run's saccades dotted, in its colour)")
    fig.savefig(out / "gaze_control.png", dpi=110)
    print(f"wrote {out / 'gaze_control.png'}")


if __name__ == "__main__":
    main()
