"""The arm follows what the eyes see: RCCL's purdue mode closing the loop through vision.

The lab's 761 is the emulated arm (``rccl.ServoEmulator``), driven over the real-time link
every 28 ms. By default the link and the arm run in lockstep on a virtual clock, so that every
run prints the same table; with ``--real-time`` the arm is ``puma-head rccl-emulator`` in a
process of its own and the link streams to it over UDP on the wall clock.

The gaze controller (30 Hz video, two frames late) tracks a moving target with the head, and
its estimate of the target feeds a functionally defined transform, TARGET, of the position
equation

    T6 · D = TARGET(t),

D holding the target where it was at the start in front of the head (in T6's axes). So the
arm carries the head after the target while the head pursues it; the VOR feeds the arm's
actual motion (the joints the link recovers from the arm's Locs) forward to the head.

Three of the gaze benchmark's motions (``control.scenarios()``' names) are run. Each prints
its retinal error against the gaze benchmark's rule (1.4 times the predictor's limit for the
motion, ``control.limit_px``, plus 0.5 px) and the arm's distance error. The true pixels are
projected every 5 ms from where the arm is (the emulator integrates its servos as time
passes). Writes arm_follows_the_eyes.png: each eye's retinal error and the arm's distance
error.

Run: python examples/16_arm_follows_the_eyes.py [out] [seconds] [--real-time]
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import matplotlib
import numpy as np

import puma_head as ph
from puma_head import control, rccl
from puma_head.head import EYES

matplotlib.use("Agg")
import matplotlib.pyplot as plt

MOTIONS = ("sine_x_0.2", "sine_y_0.2", "sine_depth_0.2")
START_DEG = rccl.servo.START_DEG  # T6 1.1 m out, the elbow well bent, the wrist off J5 = 0
SERVO_HZ = 200  # the head's servo steps, between video ticks
NOISE_PX = 0.3  # [px] the pixel noise, as the gaze benchmark's
PURSUIT_W = 2 * np.pi * 1.0  # [rad/s] the arm's pursuit of the head's estimate: 1 Hz
ACCEL_MM_S2 = 1500.0  # [mm/s^2] and its largest acceleration


def arm_t6(robot: ph.Robot, q: np.ndarray) -> np.ndarray:
    """(4, 4) [mm] T6 in the arm's base frame at joints ``q`` (6,) [rad]."""
    return robot.base_inv @ robot.placement("t6", q)


def arm_now(link: rccl.Link) -> np.ndarray:
    """(6,) [rad] the arm now, as the link knows it: its newest joints, moved on at their rate."""
    return link.q_arm + link.qd_arm * link.state_age_s


@contextlib.contextmanager
def the_arm(real_time: bool) -> Iterator[tuple[rccl.Link, Callable[[], np.ndarray]]]:
    """The link to the arm, and where the arm really is (6,) [rad].

    On the virtual clock the emulator is in memory and its own state is the truth. With
    ``real_time`` it is ``puma-head rccl-emulator`` in a process of its own: the truth is then
    what the arm reports, moved on to now at its rate.
    """
    if not real_time:
        with rccl.ServoEmulator("puma761", clock="virtual", start_deg=START_DEG) as emu:
            link = rccl.Link(emu)
            yield link, lambda: emu.q
        return
    proc = subprocess.Popen(
        [sys.executable, "-m", "puma_head.cli", "rccl-emulator", "--port", "0", "--realtime",
         "--start-deg", *(f"{v:g}" for v in START_DEG)],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        address = proc.stdout.readline().split(" on ")[1].split()[0]
        link = rccl.Link(address)
        yield link, lambda: arm_now(link)
    finally:
        proc.terminate()
        proc.wait()


def follow(name: str, seconds: float, real_time: bool) -> dict[str, np.ndarray]:
    """Run one motion; the retinal error [px] and the arm's distance error [mm] each tick."""
    with the_arm(real_time) as (link, arm_q):
        rig = ph.Rig("puma761", controller=link)
        robot = rig.robot
        q0 = rig.q
        scene = control.scenarios(robot, q0)[name]
        truth = scene.target
        ctl = control.GazeController(robot)
        T6_0 = robot.base_inv @ robot.placement("t6", q0)
        d = np.linalg.solve(T6_0, np.append(truth(0.0), 1.0))[:3]  # the target in T6's axes
        D = np.eye(4)
        D[:3, 3] = d
        # the head's estimate of the target, (t [s], p [mm], v [mm/s], when it came [s]), the
        # newest and the one before: the arm blends from the old to the new over a video tick
        # after the new one came, so that a new estimate is no jump in the setpoints
        still = (0.0, truth(0.0), np.zeros(3), 0.0)
        belief = (still, still)
        clock0 = link.time_s  # the link's clock: virtual, or the wall's
        dt = 1.0 / ctl.rate_hz

        smooth = {"x": truth(0.0).copy(), "v": np.zeros(3)}  # the arm's own pursuit of it

        def target(_t: float) -> np.ndarray:
            # where the head believes the target will be when the arm gets there (two periods on)
            (t_new, p_new, v_new, came), (t_old, p_old, v_old, _) = belief
            wall = link.time_s - clock0
            now = wall + 2 * link.period_s
            w = min(1.0, max(0.0, (wall - came) / dt))
            goal = w * (p_new + v_new * (now - t_new)) + (1 - w) * (p_old + v_old * (now - t_old))
            rate = w * v_new + (1 - w) * v_old
            # a critically damped pursuit of the estimate, its rate fed forward, its
            # acceleration bounded: the video's noise is not passed on to the arm's joints
            x, v = smooth["x"], smooth["v"]
            a = PURSUIT_W**2 * (goal - x) + 2.0 * PURSUIT_W * (rate - v)
            a *= min(1.0, ACCEL_MM_S2 / max(float(np.linalg.norm(a)), 1e-9))
            v = v + a * link.period_s
            smooth["x"], smooth["v"] = x + v * link.period_s, v
            p = smooth["x"]
            T = np.eye(4)
            T[:3, :3] = T6_0[:3, :3]
            T[:3, 3] = robot.base_inv[:3, :3] @ p + robot.base_inv[:3, 3]
            return T

        m = rccl.Manipulator(rig)
        m.move(rccl.Position([rccl.T6, rccl.const(D)], [rccl.func(target, "TARGET")]),
               mode="cartesian", tseg_s=1.0, ta_s=0.4)  # fmt: skip
        head = robot.aim(truth(0.0), q0)
        centre = np.array([robot.camera_for(e).center for e in EYES])
        frames: dict[int, np.ndarray] = {}
        out: dict[str, list] = {"t": [], "left": [], "right": [], "arm_mm": []}
        ticks = int(seconds * ctl.rate_hz)
        rng = np.random.default_rng(0)
        for k in range(ticks):
            t = k * dt
            q_true = arm_q()  # where the arm really is
            p = truth(t)
            px = np.array([robot.project(p, q_true, head, e) for e in EYES])  # the true pixels
            err = np.linalg.norm(px - centre, axis=1)
            spot = robot.base @ arm_t6(robot, q_true) @ np.append(d, 1.0)  # the place, held
            out["t"].append(t)
            out["left"].append(err[0])
            out["right"].append(err[1])
            out["arm_mm"].append(np.linalg.norm(spot[:3] - p))
            frames[k] = px + rng.normal(0.0, NOISE_PX, (2, 2))
            seen = frames.pop(k - ctl.delay_frames, None)  # the video, two frames late
            ctl.step(k, t, arm_now(link), link.qd_arm, head, seen)
            if ctl.estimate is not None:
                ahead = ctl.filter.predict(t + dt) if ctl.filter.x is not None else ctl.estimate
                came = link.time_s - clock0
                belief = ((t, ctl.estimate.copy(), (ahead - ctl.estimate) / dt, came), belief[0])
            for s in range(SERVO_HZ // int(ctl.rate_hz)):
                ts = t + s / SERVO_HZ
                qdot = link.qd_arm  # the arm's actual rates, from the Locs it sends
                rates = np.clip(ctl.head_rates(ts, arm_now(link), qdot, head), -ctl.velocity,
                                ctl.velocity)  # fmt: skip
                head = np.clip(head + rates / SERVO_HZ, ctl.lower, ctl.upper)
                wait = clock0 + ts + 1.0 / SERVO_HZ - link.time_s
                if wait > 0:
                    link.sleep(wait)  # on the virtual clock, the samples of that time run
        stopped = m.error
        m.close()
        late, missed = link.stats.late, link.stats.missed
        link.close()
    print(f"{name}: {ticks} ticks, {late} late setpoints, {missed} missed replies")
    if stopped is not None:
        print(f"  the arm stopped: {stopped}")
    rec = {k: np.array(v) for k, v in out.items()}
    # the gaze benchmark's rule, against the best predictor for this motion alone with the
    # same video (30 Hz, two frames late, 0.3 px of noise), from 2 s on
    limit, _ = control.limit_px(scene, robot, noise_px=NOISE_PX, after_s=2.0, until_s=seconds)
    after = rec["t"] >= 2.0
    rms = float(np.sqrt(np.mean(np.concatenate([rec["left"][after], rec["right"][after]]) ** 2)))
    rule = 1.4 * limit + 0.5
    print(f"  retinal RMS {rms:.2f} px against the rule 1.4 x {limit:.2f} + 0.5 = {rule:.2f} px: "
          f"{'met' if rms <= rule else 'not met'}")  # fmt: skip
    return rec


def main() -> None:
    real_time = "--real-time" in sys.argv
    args = [a for a in sys.argv[1:] if a != "--real-time"]
    out = Path(args[0] if args else "out")
    seconds = float(args[1]) if len(args) > 1 else 8.0
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    print("the wall clock, the emulator in its own process" if real_time else "a virtual clock")
    for name in MOTIONS:
        rec = follow(name, seconds, real_time)
        after = rec["t"] >= 2.0  # after the head has caught it and the arm has joined it
        print(f"  after 2 s: the arm {np.sqrt(np.mean(rec['arm_mm'][after] ** 2)):.1f} mm RMS, "
              f"{rec['arm_mm'][after].max():.1f} mm at most from holding it")  # fmt: skip
        axes[0].plot(rec["t"], rec["left"], label=f"{name}, left")
        axes[0].plot(rec["t"], rec["right"], "--", label=f"{name}, right")
        axes[1].plot(rec["t"], rec["arm_mm"], label=name)
    axes[0].set_ylabel("retinal error [px]")
    axes[0].set_yscale("log")
    axes[0].set_ylim(1e-2, 1e2)
    axes[1].set_ylabel("arm's distance error [mm]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle("The arm follows the eyes (purdue mode, 28 ms; video 30 Hz, two frames late)")
    fig.tight_layout()
    path = out / "arm_follows_the_eyes.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
