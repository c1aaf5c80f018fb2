"""The gaze benchmark: every motion of ``control.scenarios()`` against its predictor limit.

For each motion: the limit (``control.limit_px``: the best constant-acceleration Kalman
filter for that motion alone, predicting the controller's 2.5 ticks ahead, from 0.3 px of
noise, with the eyes on the same arm), the controller's RMS retinal error over every servo
step after 1.5 s (model eyes, ``GazeController`` defaults but ``pixel_sigma`` = the noise),
the ratio, the goal (1.4 x limit + 0.3 px; during the arm's MOVE, over the MOVE, + 0.5 px)
met or not, and without prediction. ``--render`` adds rendered eyes for four motions. Every
band-limited motion is run again with imperfect video (``VIDEO``: 5 % of frames dropped, a
delay of one to three frames, the head on its inertia), against the limit with the same
video. Writes a Markdown table (``--out``, default out/bench/gaze.md).

    python benchmarks/gaze_limit.py [--render] [--out FILE]
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

from puma_head import Robot, control
from puma_head.exceptions import MissingExtra

RENDERED = ("sine_x_0.5", "lissajous", "random", "circle")
NOISE_PX = 0.3
#: the imperfect video of the table's last columns
VIDEO = control.Video(drop_rate=0.05, delay_frames=(1, 3), head_inertia=True, seed=1)


def _span(s: control.Scenario) -> tuple[float, float, float]:
    """(from [s], until [s], the goal's margin [px]) over which a motion is judged."""
    if s.moving_s is None:
        return 1.5, float("inf"), 0.3
    a, b = s.moving_s  # pursuit during a MOVE, over the MOVE
    return a, b, 0.5


def measure(
    robot: Robot, s: control.Scenario, video: control.Video | None = None
) -> tuple[float | None, float, float, float]:
    """One motion's row: (limit, ours, goal, without prediction) [px]; limit and goal are None
    for the motions judged by reacquisition; with ``video`` both ours and the limit have it
    (without prediction is then NaN). tests/test_control.py recomputes some rows."""
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=NOISE_PX),
                noise_px=NOISE_PX, seed=1, video=video)  # fmt: skip
    a, b, margin = _span(s)
    ours = rec.rms_servo_px(a, b)
    off = float("nan")
    if video is None:
        rec_off = s.run(robot, control.GazeController(robot, predict=False), noise_px=NOISE_PX,
                        seed=1)  # fmt: skip
        off = rec_off.rms_servo_px(a, b)
    if s.visible is not None or s.reappear_s:
        return None, ours, float("nan"), off
    limit = control.limit_px(s, robot, noise_px=NOISE_PX, after_s=a, until_s=b, video=video)[0]
    return limit, ours, 1.4 * limit + margin, off


def _judged(limit: float, ours: float, goal: float) -> list[str]:
    return [f"{limit:.2f}", f"{ours:.2f}", f"{ours / limit:.2f}",
            ("met" if ours <= goal else "**missed**") + f" ({goal:.2f})"]  # fmt: skip


def main() -> None:
    try:  # the bank's compiled frame (numba, once loaded), with which the table was made: on
        import numba  # noqa: F401  numpy's path, the same to rounding, a jittered video row
    except ImportError:  # during a MOVE can differ in its second decimal
        pass
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--render", action="store_true", help="rendered eyes for four motions")
    ap.add_argument("--out", default="out/bench/gaze.md")
    a = ap.parse_args()
    if a.render and importlib.util.find_spec("mujoco") is None:  # before any row is run
        raise SystemExit(f"gaze_limit.py: {MissingExtra('--render', 'mujoco', 'sim')}")
    robot = Robot("puma761")
    rows = [
        "| motion | limit [px] | ours [px] | ratio | goal | no prediction [px] |"
        + (" rendered [px] |" if a.render else "")
        + " video: limit [px] | video: ours [px] | video: ratio | video: goal |",
        "|---|---|---|---|---|---|" + ("---|" if a.render else "") + "---|---|---|---|",
    ]
    for name, s in control.scenarios(robot).items():
        t0 = time.perf_counter()
        limit, ours, goal, off = measure(robot, s)
        if limit is not None:
            cells = _judged(limit, ours, goal)
        else:  # occlusion and leaving the range: judged by reacquisition (tests/test_control.py)
            cells = ["-", f"{ours:.2f}", "-", "reacquired, see below"]
        row = f"| `{name}` | " + " | ".join(cells) + f" | {off:.2f} |"
        if a.render:
            if name in RENDERED:
                c = control.GazeController(robot, pixel_sigma=NOISE_PX)
                rec = s.run(robot, c, eyes="render", noise_px=NOISE_PX, seed=1)
                row += f" {rec.rms_servo_px(1.5):.2f} |"
            else:
                row += " |"
        if s.band_hz is not None and limit is not None:
            v_limit, v_ours, v_goal, _ = measure(robot, s, VIDEO)
            assert v_limit is not None
            row += " " + " | ".join(_judged(v_limit, v_ours, v_goal)) + " |"
        else:
            row += " | | | |"
        rows.append(row)
        print(row, f"[{time.perf_counter() - t0:.1f} s]", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(rows) + "\n", encoding="utf-8")
    print("wrote", out)


if __name__ == "__main__":
    main()
