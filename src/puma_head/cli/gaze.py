"""The ``puma-head`` commands of one group. Gaze tracking: track, the closed loop.

Degrees and mm in, text or JSON out.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from .common import (
    Registry,
    robot_of,
    state_of,
)

#: Each command's example, shown in its --help.
EXAMPLES = {
    "track": "puma-head track --arm puma761 --target sine --seconds 6 --out out/track",
}


def _cmd_track(a: argparse.Namespace) -> Any:
    from .. import control
    from .._plots import pyplot

    pyplot()  # the plot needs the [viz] extra: say so before the run, not after
    robot = robot_of(a)
    q, _ = state_of(a, robot)
    c = control.GazeController(
        robot, predict=not a.no_predict, vor=not a.no_vor, delay_frames=a.delay
    )
    render = a.eyes == "render"
    video = None
    if a.drop_rate or a.frames_late is not None or a.head_inertia:
        late = (a.delay, a.delay) if a.frames_late is None else tuple(a.frames_late)
        video = control.Video(a.drop_rate, late, a.head_inertia, a.seed)
    if a.target in control.TARGETS:
        seconds = 6.0 if a.seconds is None else a.seconds
        f = control.target(robot, q, a.target)
        rec = control.run(robot, c, f, seconds, q=q, eyes=a.eyes, noise_px=a.noise,
                          seed=a.seed, keep_frames=render, video=video)  # fmt: skip
    else:  # one of the gaze benchmark's motions, laid out in front of the head at q
        s = control.scenarios(robot, q)[a.target]
        if a.seconds is not None:
            s = dataclasses.replace(s, seconds=a.seconds)
        seconds = s.seconds
        rec = s.run(
            robot, c, eyes=a.eyes, noise_px=a.noise, seed=a.seed, keep_frames=render, video=video
        )
    out = Path(a.out)
    npz = rec.save(out / "recording.npz")
    png = rec.plot(out / "error.png", f"{a.target}: gaze control at 30 Hz, {a.delay}-frame delay")
    written = [str(npz), str(png)] + ([str(rec.gif(out / "eyes.gif"))] if render else [])
    after = min(1.5, seconds / 2)
    sacc = rec.saccades()
    if a.json:
        return {
            "rms_servo_px": rec.rms_servo_px(after),  # the gaze benchmark's measure
            "rms_px": rec.rms_px(after),  # at the video ticks only
            "after_s": after,
            "saccades": [[e.t, e.amplitude_deg] for e in sacc],
            "events": [[e.t, e.kind, e.detail] for e in rec.events],
            "realtime": rec.realtime,
            "written": written,
        }
    return "\n".join(
        [
            f"{a.target}: RMS retinal error {rec.rms_servo_px(after):.2f} px at every servo step "
            f"(the gaze benchmark's measure) after {after:g} s, {len(sacc)} saccade(s), "
            f"{len(rec.events)} event(s)",
            *(f"  {e.t:7.3f} s  {e.kind}  {e.detail}" for e in rec.events[:10]),
            f"{rec.realtime:.2f}x real time",
            "wrote " + ", ".join(written),
        ]
    )


#: command -> its handler
COMMANDS = {
    "track": _cmd_track,
}


def register(reg: Registry) -> None:
    """Add this group's commands and their arguments to the parser (no units of its own)."""
    from .. import control as control_names  # the gaze benchmark's motions, for --target

    sp = reg.add(
        "track", "the head holds a moving target in both eyes: closed-loop gaze control", "puma761"
    )
    reg.joints(sp, required=False)
    reg.head(sp, angles=False)
    sp.add_argument(
        "--target",
        default="sine",
        choices=(*control_names.TARGETS, *control_names.SCENARIOS),
        metavar="NAME",
        help="sine, jump, approach, or a gaze benchmark motion (docs/gaze.md): "
        + ", ".join(control_names.SCENARIOS),
    )
    sp.add_argument(
        "--seconds", type=float, default=None, help="how long [s] (default 6, or the motion's)"
    )
    sp.add_argument(
        "--eyes",
        default="model",
        choices=("model", "render"),
        help="the pixels: Robot.project's with noise, or OpenCV's in MuJoCo's images (+ a GIF)",
    )
    sp.add_argument("--noise", type=float, default=0.3, help="pixel noise [px] (default 0.3)")
    sp.add_argument("--seed", type=int, default=0, help="the noise's seed")
    sp.add_argument("--delay", type=int, default=2, help="video delay [frames] (default 2)")
    sp.add_argument(
        "--drop-rate", type=float, default=0.0, help="the share of frames dropped (seeded)"
    )
    sp.add_argument(
        "--frames-late",
        type=int,
        nargs=2,
        metavar=("FEWEST", "MOST"),
        default=None,
        help="each frame's delay [frames] drawn between these (seeded; default --delay)",
    )
    sp.add_argument(
        "--head-inertia", action="store_true", help="the head on its servos and the URDF's inertia"
    )
    sp.add_argument("--no-predict", action="store_true", help="act on the delayed error alone")
    sp.add_argument("--no-vor", action="store_true", help="no feedforward of the arm's rates")
    sp.add_argument("--out", default="out/track", help="folder for recording.npz and error.png")
