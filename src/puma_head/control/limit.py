"""The benchmark's anchor: the best one Kalman filter tuned for a motion alone predicts it.

In pixels [px], 2.5 ticks ahead, as the controller must.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from .._checks import as_array
from ..exceptions import BadInput
from ..head import EYES
from ..model import Robot
from .loop import arm_state
from .scenarios import Scenario
from .tracker import Tracker, ray_midpoint
from .video import Video

__all__ = [
    "Limit",
    "limit_px",
]


class Limit(NamedTuple):
    """The gaze benchmark's anchor for one motion (:func:`limit_px`).

    Attributes:
        px: [px] the best linear predictor's RMS retinal error over both eyes: the bound a
            controller's ``Recording.rms_servo_px`` is scored against.
        jerk_mm_s3: [mm/s^3] the white-jerk noise of the constant-acceleration filter that
            gave it (the best of those tried, for this motion alone).
    """

    px: float
    jerk_mm_s3: float


def limit_px(
    scenario: Scenario,
    robot: Robot | None = None,
    *,
    rate_hz: float = 30.0,
    delay_frames: int = 2,
    noise_px: float = 0.3,
    seed: int = 0,
    after_s: float = 1.5,
    jerks_mm_s3: Any = None,
    until_s: float = math.inf,
    video: Video | None = None,
) -> Limit:
    """The best a linear predictor does on one motion alone: the anchor of the gaze benchmark.

    Each tick (``rate_hz``) both eyes, aimed exactly at the target, see it with Gaussian pixel
    noise ``noise_px`` (each axis); the two rays are triangulated (the midpoint, with the
    controller's covariance). A constant-acceleration Kalman filter (white jerk) predicts the
    point ``delay_frames + 0.5`` ticks ahead (the controller's delay, and half a tick: the mean
    age of a prediction between two frames), and the error is that prediction's pixels in each
    eye aimed at the true point then, from ``after_s`` [s] on. The filter's jerk noise is the
    best of ``jerks_mm_s3`` (default 24 values from 100 to 10^6 mm/s^3) for this motion:
    tuned for it alone, which no controller for every motion can be.

    Args:
        scenario: one of :func:`scenarios`.
        robot: the robot (default the lab's, ``Robot("puma761")``).
        rate_hz: [Hz] the vision rate.
        delay_frames: the frames' delay, in ticks.
        noise_px: [px] the pixel noise.
        seed: the noise's seed.
        after_s: [s] the error counts from here.
        jerks_mm_s3: [mm/s^3] the jerk noises to try.
        until_s: [s] and up to here (say, a MOVE's span in another scenario).
        video: a :class:`~puma_head.control.video.Video`: its dropped frames are never seen,
            and each tick predicts from the newest frame that has arrived, as late as its
            delay made it (``delay_frames`` is then the bank's belief, as the controller's).
            Its head inertia does not enter: the limit's eyes are aimed exactly. None: every
            frame, ``delay_frames`` late.

    Returns:
        a :class:`Limit`: ``px``, the RMS error [px] over both eyes, and ``jerk_mm_s3``, the
        best jerk noise [mm/s^3]; it unpacks as the pair ``(px, jerk_mm_s3)``.
    """
    robot = robot if robot is not None else Robot("puma761")
    jerks = np.atleast_1d(
        np.geomspace(100.0, 1e6, 24)
        if jerks_mm_s3 is None
        else as_array(jerks_mm_s3, "jerks_mm_s3", ())
    )
    if jerks.ndim != 1 or jerks.size == 0 or np.any(jerks <= 0):
        raise BadInput(f"jerks_mm_s3 must be positive numbers [mm/s^3], got {jerks_mm_s3!r}")
    rng = np.random.default_rng(seed)
    dt = 1.0 / rate_hz
    n = round(scenario.seconds * rate_hz) + 1
    t = np.arange(n) * dt
    if video is None:
        arrive = np.arange(n) + delay_frames  # every frame, delay_frames ticks late
    else:
        arrive = Video.of(video).arrivals(n)

    def arm_q(tt: float) -> np.ndarray:
        return arm_state(scenario.arm, scenario.q, tt - scenario.arm_start_s)[0]

    centre = np.array([robot.camera_for(e).center for e in EYES])
    sigma = noise_px / robot.camera_for("left").f
    # every jerk at once: the controller's own bank of constant-acceleration filters
    bank = Tracker(jerks, delay_frames=delay_frames, tick_s=dt)
    states = np.empty((n, jerks.size, 9))  # each filter's state after frame k (if kept)
    for k in range(n):
        qk = arm_q(t[k])
        h = robot.aim(np.asarray(scenario.target(t[k]), dtype=float), qk)
        rays = [robot.rays(centre[e] + rng.normal(0.0, noise_px, 2), qk, h, eye)
                for e, eye in enumerate(EYES)]  # fmt: skip
        if arrive[k] < 0:
            continue  # dropped: never seen
        z_R = ray_midpoint(rays, sigma)
        assert z_R is not None  # both eyes aimed at one point within reach: their rays meet
        bank.update(t[k], *z_R)
        states[k] = bank.xs
    # at each tick j the newest frame that has arrived, m(j), predicts half a tick ahead (the
    # mean age of a prediction between two frames): delay_frames + 0.5 ticks, with perfect video
    newest = np.full(n, -1)
    came = (arrive >= 0) & (arrive < n)  # kept, and within the run
    np.maximum.at(newest, arrive[came], np.flatnonzero(came))
    newest = np.maximum.accumulate(newest)
    ahead = t + 0.5 * dt
    keep = (newest >= 0) & (ahead >= after_s) & (ahead <= min(scenario.seconds, until_s))
    if not keep.any():
        raise BadInput(f"no tick between {after_s:g} s and {min(scenario.seconds, until_s):g} s")
    sq = np.zeros(jerks.size)  # [px^2] each jerk's summed squared error, both eyes
    for j in np.flatnonzero(keep):
        xs, horizon = states[newest[j]], ahead[j] - t[newest[j]]
        pred = xs[:, :3] + horizon * xs[:, 3:6] + (0.5 * horizon**2) * xs[:, 6:]
        qk = arm_q(ahead[j])
        h = robot.aim(np.asarray(scenario.target(ahead[j]), dtype=float), qk)
        for e, eye in enumerate(EYES):
            err = robot.project(pred, qk, h, eye) - centre[e]
            sq += np.sum(err * err, axis=-1)
    rms = np.sqrt(sq / (2 * keep.sum()))
    i = int(np.argmin(rms))
    return Limit(float(rms[i]), float(jerks[i]))
