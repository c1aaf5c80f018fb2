"""Gaze control, closed loop: the head holds a moving target in both eyes, with video's delay.

TR 259 §1 names what the head Jacobians are for: "at what rate to move the cameras to
compensate continuously for continuous head motion and vice-versa". :class:`GazeController`
closes that loop the way the Rochester head did (Brown 1990; Coombs & Brown 1993):

- **Vision at video rate, late.** Every tick (``rate_hz``) it is handed the target's pixels in
  both eyes as they were ``delay_frames`` ticks ago. It triangulates them with the head and
  arm as they were then (it keeps its own record of the state it commanded), or takes the one
  eye's ray where the other has lost the target.
- **Estimation.** A bank of Kalman filters on the target's LAB position (a steady one and
  constant-acceleration ones from a slow to a fast jerk), fed the triangulated points with
  their covariance (depth is far less certain than bearing), predicts across the delay. Each
  filter is weighted by how well it has lately predicted the frames at the controller's
  horizon: one tuning for every motion, which follows the motion at hand (docs/gaze.md, whose
  benchmark measures it against the best predictor for each motion, :func:`limit_px`).
- **Pursuit and vergence.** The head is steered at the aim (TR 259 §10) of the predicted
  point, both azimuths at once, so vergence follows depth. With ``predict=False`` it steers at
  the delayed measurement instead: the comparison.
- **Saccades.** When the target is further than ``saccade_px`` from either eye's centre, the
  head jumps at its velocity limits to where the target will be when the jump ends.
- **VOR.** At the servo rate (``servo_hz``), the arm's joint rates are fed forward through
  the head Jacobians (:func:`puma_head.gaze.gaze_rates`), so that a still target stays still
  while the arm moves; ``vor=False`` leaves it to vision.

The head obeys its joint and velocity limits from the description; a target the head cannot
reach is an event in the recording (``"limit"``), never a silent clip.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import as_array, choice
from ._plots import pyplot
from .exceptions import BadInput, BehindCamera, CannotAim
from .gaze import gaze_rates
from .head import EYES
from .model import Robot
from .motion import Trajectory

__all__ = [
    "SCENARIOS",
    "TARGETS",
    "Event",
    "GazeController",
    "Recording",
    "Scenario",
    "limit_px",
    "run",
    "scenarios",
    "target",
]


@dataclass(frozen=True)
class Event:
    """Something the controller did or met, at time ``t`` [s].

    Attributes:
        t: [s] when.
        kind: ``"saccade"``, ``"lost"`` (no eye sees the target), ``"one eye"`` (one eye has
            lost it), ``"limit"`` (the head cannot aim where it should) or ``"found"``.
        amplitude_deg: for a saccade, the largest head joint change [deg]; else 0.
        detail: what, in words.
    """

    t: float
    kind: str
    amplitude_deg: float = 0.0
    detail: str = ""


class _Model:
    """One Kalman model of a 3-D point [mm]: state (p, v, a), 9 numbers."""

    def __init__(self, accel: bool, noise: float) -> None:
        self.accel, self.noise = accel, noise  # noise: [mm/s^3] (accel) or [mm/s^2] (not)
        self.x = np.zeros(9)
        self.P = np.zeros((9, 9))
        self._Q: dict[float, np.ndarray] = {}

    def F(self, dt: float) -> np.ndarray:
        F = np.eye(9)
        F[:3, 3:6] = dt * np.eye(3)
        if self.accel:
            F[:3, 6:] = 0.5 * dt * dt * np.eye(3)
            F[3:6, 6:] = dt * np.eye(3)
        else:
            F[6:, 6:] = 0.0  # constant velocity: no acceleration
        return F

    def Q(self, dt: float) -> np.ndarray:
        key = round(dt, 12)  # the ticks are evenly spaced: one matrix serves them all
        if key not in self._Q:
            self._Q[key] = self._make_Q(dt)
        return self._Q[key]

    def _make_Q(self, dt: float) -> np.ndarray:
        q = self.noise**2
        if self.accel:  # white jerk
            b = [[dt**5 / 20, dt**4 / 8, dt**3 / 6], [dt**4 / 8, dt**3 / 3, dt**2 / 2]]
            b += [[dt**3 / 6, dt**2 / 2, dt]]
        else:  # white acceleration
            b = [[dt**3 / 3, dt**2 / 2, 0.0], [dt**2 / 2, dt, 0.0], [0.0, 0.0, 0.0]]
        return np.kron(q * np.array(b), np.eye(3))


class _Tracker:
    """The target's LAB position [mm], by a bank of Kalman filters weighted by how they predict.

    The bank: a nearly-constant-velocity filter (white acceleration, :data:`STEADY_MM_S2`) and
    constant-acceleration ones, one per white-jerk noise in :data:`JERKS`, all run on every
    measurement. When a frame arrives, each filter's predictions of it, made ``delay_frames``
    and one more frames earlier (the controller's horizon), are scored by their error in
    units of the measurement's noise, across the line of sight and (a quarter weight, as
    vergence sees it) along it; the scores are averaged over the last :data:`MEMORY` seconds,
    and the bank predicts with the weights ``(score / best) ** -POWER``. A filter tuned for
    the motion at hand is the best of its kind (:func:`limit_px`); the bank finds which from
    the motion's own recent past, and follows it when the motion changes. Until
    :data:`SETTLE` frames have been scored it predicts with the steady filter alone.
    docs/gaze.md says why this and not an IMM.
    """

    #: [mm/s^3] the bank's jerk noises: from a target all but still to a fast one's turns
    JERKS = np.geomspace(30.0, 30_000.0, 10)
    #: the weights are score^-POWER: how sharply the best predictor is preferred
    POWER = 8.0
    #: [s] the scores' memory (an exponential average)
    MEMORY = 0.5
    #: [mm/s^2] the steady model's white-acceleration noise
    STEADY_MM_S2 = 30.0
    #: the weight of the error along the view (depth, seen as vergence) against across it
    DEPTH = 0.25
    #: how many frames are scored before the scores choose (the steady model until then)
    SETTLE = 5

    def __init__(
        self,
        jerks: Any = None,
        memory_s: float | None = None,
        like: _Tracker | None = None,
        delay_frames: int = 2,
    ) -> None:
        self.jerks = np.atleast_1d(np.asarray(self.JERKS if jerks is None else jerks, dtype=float))
        self.memory_s = float(self.MEMORY if memory_s is None else memory_s)
        # a nearly constant velocity (a still or steady target: the quietest predictions and
        # the quickest to settle), then the constant accelerations
        self.models = [_Model(False, self.STEADY_MM_S2)] if jerks is None else []
        self.models += [_Model(True, float(j)) for j in self.jerks]
        n = len(self.models)
        self.t = 0.0
        self.x: np.ndarray | None = None  # (9,) the weighted state, for the controller
        self.P = np.zeros((9, 9))
        self.xs = np.zeros((n, 9))
        self.Ps = np.zeros((n, 9, 9))
        self.score = np.full(n, np.nan)  # mean squared prediction error / measurement noise
        self.w = np.zeros(n)  # until the first scores: the first model (steady, if any)
        self.w[0] = 1.0
        self._made: list[tuple[float, np.ndarray]] = []  # (t made, xs)
        # the predictions scored: those made as old as the controller's are when used, from
        # the delay to one tick more [ticks]
        self._ages = (max(delay_frames, 1) - 0.5, delay_frames + 1.5)
        self._dt = 0.0
        self.scored = 0  # how many frames have been scored
        self._FQ: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        if like is not None and like.w.shape == self.w.shape:  # a new target, the old habits
            self.w, self.score, self.scored = like.w.copy(), like.score.copy(), like.scored

    def _fq(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Each model's F and Q, stacked (n, 9, 9), for a step of ``dt`` [s]."""
        key = round(dt, 12)
        if key not in self._FQ:
            F = np.array([m.F(dt) for m in self.models])
            Q = np.array([m.Q(dt) for m in self.models])
            self._FQ[key] = (F, Q)
        return self._FQ[key]

    def update(self, t: float, z: np.ndarray, R: np.ndarray) -> None:
        if self.x is None:
            self.xs[:] = np.concatenate([z, np.zeros(6)])
            self.Ps[:] = 0.0
            self.Ps[:, :3, :3] = R
            self.Ps[:, 3:6, 3:6] = np.eye(3) * 1000.0**2
            for P, m in zip(self.Ps, self.models):
                P[6:, 6:] = np.eye(3) * 3000.0**2 if m.accel else 0.0
            self._finish(t)
            return
        dt = t - self.t
        self._score(t, z, R)
        F, Q = self._fq(dt)
        x = np.einsum("kij,kj->ki", F, self.xs)
        P = F @ self.Ps @ F.transpose(0, 2, 1) + Q
        S = P[:, :3, :3] + R
        G = np.linalg.solve(S, P[:, :3, :]).transpose(0, 2, 1)  # (K, 9, 3): P H^T S^-1
        nu = z - x[:, :3]
        self.xs = x + np.einsum("kij,kj->ki", G, nu)
        P = P - G @ P[:, :3, :]
        self.Ps = 0.5 * (P + P.transpose(0, 2, 1))  # kept symmetric: the update's rounding grows
        self._finish(t)

    def _score(self, t: float, z: np.ndarray, R: np.ndarray) -> None:
        """Score each filter's earlier predictions of this frame's time against the frame.

        The error across the line of sight (R's long axis) and a quarter of it along, each in
        units of the measurement's own noise there.
        """
        lam, vec = np.linalg.eigh(R)
        u = vec[:, 2]  # along the view: the depth, far less certain
        errs = []
        for made, xs in self._made:
            age = t - made
            if not self._ages[0] * self._dt <= age <= self._ages[1] * self._dt:
                continue
            p = xs[:, :3] + age * xs[:, 3:6] + 0.5 * age * age * xs[:, 6:]
            d = p - z
            along = d @ u
            across = d - np.outer(along, u)
            errs.append(np.sum(across * across, axis=1) / lam[0] + self.DEPTH * along**2 / lam[2])
        self._made = [m for m in self._made if t - m[0] < self._ages[1] * self._dt]
        if not errs:
            return
        e = np.mean(errs, axis=0)
        a = 1.0 - math.exp(-(t - self.t) / self.memory_s)
        self.score = np.where(np.isnan(self.score), e, (1 - a) * self.score + a * e)
        self.scored += 1
        if self.scored < self.SETTLE:
            return  # too few scores to choose by: the prior's weights stay
        best = max(float(np.min(self.score)), 1e-12)  # noiseless frames score 0
        s = np.maximum(self.score, best) / best
        w = s**-self.POWER
        self.w = w / w.sum()

    def _finish(self, t: float) -> None:
        if self.x is not None:
            self._dt = t - self.t if self._dt == 0.0 else self._dt
        self.t = t
        self.x = self.w @ self.xs
        d = self.xs - self.x
        self.P = np.einsum("k,kij->ij", self.w, self.Ps + d[:, :, None] * d[:, None, :])
        self._made.append((t, self.xs.copy()))

    def predict(self, t: float) -> np.ndarray:
        """(3,) [mm] the point predicted at time ``t`` [s], the filters' weighted."""
        assert self.x is not None
        dt = t - self.t
        p = self.xs[:, :3] + dt * self.xs[:, 3:6] + (0.5 * dt * dt) * self.xs[:, 6:]
        return self.w @ p


def _midpoint(
    rays: list[tuple[np.ndarray, np.ndarray]], sigma_rad: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """The midpoint of two rays (TR 259 §12) and its covariance from the geometry.

    Args:
        rays: the left and right eyes' (origin (3,) [mm], direction (1, 3) or (3,)).
        sigma_rad: [rad] each ray's angular noise (pixel noise / f).

    Returns:
        (point (3,) [mm], covariance (3, 3) [mm^2]): sigma times the range across the view,
        and range / baseline times that along it; None for parallel rays.
    """
    (o_l, d_l), (o_r, d_r) = ((o, np.reshape(d, 3)) for o, d in rays)
    w = o_l - o_r
    b, dd, ee = float(d_l @ d_r), float(d_l @ w), float(d_r @ w)
    den = 1.0 - b * b
    if den <= 1e-12:
        return None
    s_l, s_r = (b * ee - dd) / den, (ee - b * dd) / den
    X = 0.5 * (o_l + s_l * d_l + o_r + s_r * d_r)
    view = X - 0.5 * (o_l + o_r)
    rng_mm = float(np.linalg.norm(view))
    across = sigma_rad * rng_mm
    along = across * rng_mm / max(float(np.linalg.norm(w)), 1e-9)
    u = view / rng_mm
    return X, across**2 * np.eye(3) + (along**2 - across**2) * np.outer(u, u)


class GazeController:
    """Saccades, pursuit with prediction, vergence and VOR for the head (module docstring).

    Args:
        robot: the :class:`Robot` with the head (a calibrated one too).
        rate_hz: [Hz] the vision rate: one measurement a tick.
        delay_frames: how many ticks old each measurement is when it arrives.
        predict: estimate and predict the target (Kalman); False acts on the delayed
            measurement alone.
        vor: feed the arm's rates forward through the head Jacobians at the servo rate.
        saccade_px: [px] an error beyond this in either eye starts a saccade.
        pixel_sigma: [px] the pixel noise the filter assumes.
        jerk_mm_s3: [mm/s^3] None (the default): a bank of filters from 30 to 30 000, weighted
            by how well each has predicted lately (one controller for every motion); a number:
            one constant-acceleration filter with that white-jerk noise.
        servo_hz: [Hz] the head servo's rate, at which the VOR runs.
        gain: [1/s] how fast pursuit closes the gap to the aimed point.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        rate_hz: float = 30.0,
        delay_frames: int = 2,
        predict: bool = True,
        vor: bool = True,
        saccade_px: float = 40.0,
        pixel_sigma: float = 0.5,
        jerk_mm_s3: float | None = None,
        servo_hz: float = 200.0,
        gain: float = 100.0,
    ) -> None:
        if not isinstance(robot, Robot) or not robot.has_head:
            raise BadInput(f"GazeController needs a Robot with the head, got {robot!r}")
        jerk = 1.0 if jerk_mm_s3 is None else jerk_mm_s3
        nums = as_array([rate_hz, saccade_px, pixel_sigma, jerk, servo_hz, gain], "args", (6,))
        if np.any(nums <= 0):
            raise BadInput("rate_hz, saccade_px, pixel_sigma, jerk_mm_s3, servo_hz, gain > 0")
        if not isinstance(delay_frames, int) or delay_frames < 0:
            raise BadInput(f"delay_frames must be a whole number >= 0, got {delay_frames!r}")
        self.robot = robot
        self.rate_hz, self.delay_frames = float(rate_hz), delay_frames
        self.predict, self.vor = bool(predict), bool(vor)
        self.saccade_px, self.pixel_sigma = float(saccade_px), float(pixel_sigma)
        self.servo_hz, self.gain = float(servo_hz), float(gain)
        self._jerk = None if jerk_mm_s3 is None else float(jerk_mm_s3)
        lo, hi = robot.lower[6:] - robot.head_zeros, robot.upper[6:] - robot.head_zeros
        self.lower, self.upper = lo, hi  # [rad] the head's limits, as readings
        self.velocity = np.asarray(robot.model.velocityLimit[6:], dtype=float).copy()
        self.reset()

    def _aim(self, point: np.ndarray, q: np.ndarray) -> np.ndarray | None:
        """Robot.aim's closed form for one point, or None where it cannot aim."""
        try:
            return np.asarray(self.robot.aim(point, q))
        except CannotAim:
            return None

    def reset(self) -> None:
        """Forget the target and the history (a new run)."""
        self.filter = _Tracker(self._jerk, delay_frames=self.delay_frames)
        self.goal: np.ndarray | None = None  # the head readings being steered at [rad]
        self.saccade_to: np.ndarray | None = None
        self.estimate: np.ndarray | None = None  # [mm] the target, believed, at the last tick
        self.tracking = False
        self._target_rates = np.zeros(3)
        self._z = np.zeros(3)
        self._q_tick = np.zeros(6)
        self.states: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.events: list[Event] = []
        self._seen = "both"
        self._restarted = -math.inf  # [s] when the filter last started afresh on a jump
        self._out_of_reach = False  # the target is where the head cannot aim

    # ----------------------------------------------------------------- vision, each tick
    def _measure(self, k: int, pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The LAB point (3,) and its covariance (3, 3) from tick k's pixels (2, 2), or None."""
        q, head = self.states[k]
        seen = ~np.isnan(pixels).any(axis=1)
        if seen.all():
            # the midpoint of the two rays (TR 259 §12), and its covariance from the geometry:
            # sigma [px] / f across each ray, and (range / baseline) times that along the view
            rays = [self.robot.rays(pixels[e], q, head, eye) for e, eye in enumerate(EYES)]
            both = _midpoint(rays, self.pixel_sigma / self.robot.camera_for("left").f)
            if both is not None:
                return both
        for e, eye in enumerate(EYES):  # one eye: the point on its ray nearest the estimate
            if seen[e] and self.filter.x is not None:
                o, d = self.robot.rays(pixels[e], q, head, eye)
                d = d.reshape(3)
                p = self.filter.predict(self.filter.t)
                z = o + d * float((p - o) @ d)
                depth_var = float(self.filter.P[:3, :3].trace())  # along the ray: the prior's
                bearing = (
                    self.pixel_sigma / self.robot.camera_for(eye).f * np.linalg.norm(z - o)
                ) ** 2
                R = bearing * np.eye(3) + (depth_var - bearing) * np.outer(d, d)
                return z, R
        return None

    def step(
        self, k: int, t: float, q: np.ndarray, qdot: np.ndarray, head: np.ndarray, seen: Any
    ) -> None:
        """One vision tick: record the state, take the measurement, choose the goal.

        Args:
            k: the tick's number; ``seen`` was taken at tick ``k - delay_frames``.
            t: [s] now.
            q: (6,) [rad] the arm's joints now.
            qdot: (6,) [rad/s] their rates.
            head: (3,) [rad] the head readings now.
            seen: (2, 2) [px] the target's pixels (left, right) at tick k - delay, NaN rows
                for an eye that does not see it; None before the first arrives.
        """
        self.states[k] = (np.array(q, dtype=float), np.array(head, dtype=float))
        self.states.pop(k - self.delay_frames - 2, None)
        k_seen, dt_tick = k - self.delay_frames, 1.0 / self.rate_hz
        if seen is None or k_seen not in self.states:
            return
        px = np.asarray(seen, dtype=float).reshape(2, 2)
        lost = np.isnan(px).any(axis=1)
        kind = "lost" if lost.all() else ("one eye" if lost.any() else "both")
        if kind != self._seen:
            self.events.append(Event(t, kind if kind != "both" else "found"))
            self._seen = kind
        m = self._measure(k_seen, px)
        if m is None:
            return
        z, R = m
        t_seen = t - self.delay_frames * dt_tick
        centre = np.array([self.robot.camera_for(e).center for e in EYES])
        jumped = np.nanmax(np.linalg.norm(px - centre, axis=1)) > self.saccade_px
        fresh = t - self._restarted < 0.2  # [s] a restarted filter is still learning the speed
        if jumped and self.filter.x is not None and self.saccade_to is None and not fresh:
            self._restarted = t
            # far off in a frame taken while pursuing: a new target, not the old one
            # accelerating (a constant-acceleration model would overshoot): start afresh,
            # keeping what the bank learnt of how the target moves (its scores and weights)
            self.filter = _Tracker(self._jerk, like=self.filter, delay_frames=self.delay_frames)
        if self.predict:
            self.filter.update(t_seen, z, R)
            target_now = self.filter.predict(t)
            target_next = self.filter.predict(t + dt_tick)
        else:
            target_now = target_next = z  # the delayed point, as it was seen
        self._z, self._q_tick = z, np.array(q, dtype=float)
        self.estimate = target_now
        # the error now, as believed: the delayed frame's own error is stale after a jump
        err = self._error_now(target_now, q, head, centre)
        aim = self._aim(target_next, q)
        if aim is None:
            if not self._out_of_reach:  # one event as it leaves the head's reach
                self.events.append(
                    Event(t, "limit", detail=f"cannot aim at {np.round(target_next, 1)}")
                )
            self._out_of_reach = True
            self.tracking = False
            return
        self.tracking, self._out_of_reach = True, False
        # the target's own motion, fed forward: d aim / dt at a still arm, over the next tick
        self._target_rates = np.zeros(3)
        if self.predict:
            now_aim = self._aim(target_now, q)
            if now_aim is not None:
                self._target_rates = (aim - now_aim) * self.rate_hz
        if err > self.saccade_px and self.saccade_to is None:
            # jump to where the target will be when the jump ends (one refinement)
            span = float(np.max(np.abs(aim - head) / self.velocity))
            aim_end = self._aim(self.filter.predict(t + span) if self.predict else z, q)
            self.saccade_to = aim if aim_end is None else aim_end
            amp = math.degrees(float(np.max(np.abs(self.saccade_to - head))))
            self.events.append(Event(t, "saccade", amp, f"{err:.0f} px off"))

    def _error_now(
        self, point: np.ndarray, q: np.ndarray, head: np.ndarray, centre: np.ndarray
    ) -> float:
        """[px] the larger eye's distance of ``point``'s pixel from its centre, at this state."""
        try:
            px = np.array([self.robot.project(point, q, head, e) for e in EYES])
        except (BadInput, BehindCamera):  # behind a camera: as far off as can be
            return math.inf
        return float(np.max(np.linalg.norm(px - centre, axis=1)))

    def _target(self, t: float) -> np.ndarray:
        """(3,) [mm] where the controller believes the target is at time ``t`` [s]."""
        return self.filter.predict(t) if self.predict else self._z

    # ----------------------------------------------------------------- the servo, between ticks
    def head_rates(self, t: float, q: np.ndarray, qdot: np.ndarray, head: np.ndarray) -> np.ndarray:
        """(3,) [rad/s] the head's rates at a servo step: a saccade, or pursuit plus VOR.

        Pursuit steers at the aim of the believed target now (with the arm as the encoders say,
        or, without VOR, as it was at the last tick), the target's own motion fed forward from
        the filter; the VOR adds :func:`~puma_head.gaze.gaze_rates` of the arm's rates.
        """
        if self.saccade_to is not None:
            gap = self.saccade_to - head
            if np.max(np.abs(gap)) < 1e-4:
                self.saccade_to = None
            else:
                return gap * self.servo_hz  # the velocity limits make it a jump at full speed
        if not self.tracking:
            return np.zeros(3)
        q_arm = q if self.vor else self._q_tick
        p = self._target(t)
        goal = self._aim(p, q_arm)
        if goal is None:
            return np.zeros(3)
        rates = self.gain * (goal - head) + self._target_rates
        if self.vor and np.any(qdot != 0.0):
            try:
                rates = rates + gaze_rates(self.robot, p, q, head, qdot).rates
            except (BadInput, BehindCamera):  # the point behind a camera: nothing to hold
                pass
        return rates


@dataclass
class Recording:
    """A closed-loop run, tick by tick (``run``).

    Attributes:
        t: (T,) [s] the ticks.
        q: (T, 6) [rad] the arm's joints.
        head: (T, 3) [rad] the head's true angles (readings plus the encoder zeros).
        target: (T, 3) [mm] the true target in LAB.
        error_px: (T, 2, 2) [px] the true retinal error per eye (left, right) and axis (x, y):
            the target's pixel minus the principal point, from the true state at that tick
            (NaN where the target is behind a camera).
        seen: (T, 2, 2) [px] what the controller was handed at each tick (delayed, noisy).
        events: the controller's :class:`Event` list.
        rate_hz: [Hz] the vision rate.
        realtime: the run's real-time factor, simulated seconds per second of wall clock.
        frames: with rendered eyes and ``keep_frames``, each tick's two images side by side at
            half size, (256, 512, 3) uint8 for the 512 x 512 eyes.
        commanded: (T, 3) [rad] the head's command at each tick, as true angles. With model
            eyes it is ``head``; with rendered eyes the head follows it through MuJoCo's
            servos (:meth:`puma_head.sim.Scene.step`), and ``head - commanded`` is their
            tracking error.
        servo_t: (S,) [s] the end of every servo step (``servo_hz``), S about T times
            servo_hz / rate_hz.
        servo_q: (S, 6) [rad] the arm's joints then.
        servo_head: (S, 3) [rad] the head's true angles then, where the step took it.
        servo_target: (S, 3) [mm] the true target then.
        robot: the :class:`Robot` of the run (None for a recording made by hand: then
            :attr:`servo_error_px` is NaN).
        servo_error_px: (S, 2, 2) [px] (a property, worked out from the four above when first
            read) the true retinal error at the end of each servo step: the error between the
            ticks too, where :attr:`error_px` samples it only at each tick, just before a new
            frame arrives (when the prediction is oldest). NaN where behind a camera.
    """

    t: np.ndarray
    q: np.ndarray
    head: np.ndarray
    target: np.ndarray
    error_px: np.ndarray
    seen: np.ndarray
    events: list[Event] = field(default_factory=list)
    rate_hz: float = 30.0
    realtime: float = math.nan
    frames: list[np.ndarray] = field(default_factory=list)
    commanded: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    servo_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    servo_q: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    servo_head: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    servo_target: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    robot: Robot | None = field(default=None, repr=False, compare=False)
    _servo_error: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def servo_error_px(self) -> np.ndarray:
        """(S, 2, 2) [px] the true retinal error at the end of each servo step (class doc)."""
        if self._servo_error is None:
            err = np.full((self.servo_t.size, 2, 2), np.nan)
            if self.robot is not None:
                robot = self.robot
                centre = np.array([robot.camera_for(e).center for e in EYES])
                readings = self.servo_head - robot.head_zeros
                for i in range(self.servo_t.size):
                    for e, eye in enumerate(EYES):
                        px, ok = robot.project(self.servo_target[i][None], self.servo_q[i],
                                               readings[i], eye, return_mask=True)  # fmt: skip
                        if ok[0]:
                            err[i, e] = px[0] - centre[e]
            self._servo_error = err
        return self._servo_error

    def rms_px(self, after_s: float = 0.0, until_s: float = math.inf) -> float:
        """[px] sqrt(mean |error|^2) over both eyes and the ticks from ``after_s`` [s].

        Ticks at or after ``until_s`` [s] are left out.
        """
        e = self.error_px[(self.t >= after_s) & (self.t < until_s)]
        if e.size == 0:
            raise BadInput(f"no tick at or after {after_s} s (the run ends at {self.t[-1]:.3f} s)")
        return float(np.sqrt(np.nanmean(np.sum(e * e, axis=-1))))

    def rms_servo_px(self, after_s: float = 0.0, until_s: float = math.inf) -> float:
        """[px] sqrt(mean |error|^2) over both eyes and every servo step from ``after_s`` [s].

        The retinal error over time, between the ticks too: what :func:`limit_px` bounds.
        Steps at or after ``until_s`` [s] are left out.
        """
        e = self.servo_error_px[(self.servo_t >= after_s) & (self.servo_t < until_s)]
        if e.size == 0:
            raise BadInput(f"no servo step at or after {after_s} s")
        return float(np.sqrt(np.nanmean(np.sum(e * e, axis=-1))))

    def save(self, path: str | Path) -> Path:
        """Write the recording as a NumPy ``.npz``.

        The arrays as above; ``events`` as rows of (t [s], kind, amplitude [deg], detail) text.
        """
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        events = np.array(
            [(f"{e.t:.6f}", e.kind, f"{e.amplitude_deg:.4f}", e.detail) for e in self.events],
            dtype=str,
        ).reshape(-1, 4)
        np.savez(out, t=self.t, q=self.q, head=self.head, target=self.target,
                 error_px=self.error_px, seen=self.seen, events=events,
                 rate_hz=self.rate_hz)  # fmt: skip
        return out

    def gif(self, path: str | Path, fps: float | None = None) -> Path:
        """Write :attr:`frames` (both eyes, side by side) as an animated GIF, one a tick.

        Raises:
            BadInput: no frames (run with ``eyes="render", keep_frames=True``).
        """
        if not self.frames:
            raise BadInput('no frames: run with eyes="render" and keep_frames=True')
        from PIL import Image

        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        images = [Image.fromarray(f) for f in self.frames]
        ms = round(1000.0 / (fps or self.rate_hz))
        images[0].save(out, save_all=True, append_images=images[1:], duration=ms, loop=0)
        return out

    def saccades(self) -> list[Event]:
        """The saccade events, in order."""
        return [e for e in self.events if e.kind == "saccade"]

    def plot(self, path: str | Path, title: str = "") -> Path:
        """A PNG of each eye's error [px] over time [s], saccades marked."""
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        for e, (eye, colour) in enumerate(zip(EYES, ("tab:blue", "tab:red"))):
            ax.plot(self.t, np.linalg.norm(self.error_px[:, e], axis=-1), color=colour, label=eye)
        for ev in self.saccades():
            ax.axvline(ev.t, color="k", ls=":", lw=1)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("retinal error |pixel - centre| [px]")
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylim(bottom=0.0)
        ax.set_title(title or f"gaze control, {len(self.saccades())} saccade(s) (dotted)")
        ax.legend()
        ax.grid(alpha=0.3)
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=110)
        plt.close(fig)
        return out


#: The scenarios of ``puma-head track`` and the tests: see :func:`target`.
TARGETS = ("sine", "jump", "approach")


def target(robot: Robot, q: Any, kind: str) -> Callable[[float], np.ndarray]:
    """A moving target (time [s] to a LAB point [mm]), placed in front of the head at ``q``.

    Args:
        robot: the robot.
        q: (6,) [rad] the arm joints the scenario is laid out from.
        kind: ``"sine"``: ±250 mm sideways at 0.4 Hz, 1.6 m away; ``"jump"``: still, then a
            12 deg step sideways at 1 s; ``"approach"``: from 3 m to 0.9 m in 4 s.
    """
    kind = choice(kind, "kind", TARGETS)
    T = robot.placement("flange", q)
    x, y, z, o = T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3]
    centre = o + z * 1600.0 + x * 40.0 - y * 120.0
    if kind == "sine":
        return lambda t: centre + x * 250.0 * math.sin(2 * math.pi * 0.4 * t)
    if kind == "jump":
        eye = robot.placement("cam_left", q, robot.aim(centre, q))[:3, 3]
        step = x * math.tan(math.radians(12.0)) * float(np.linalg.norm(centre - eye))
        return lambda t: centre if t < 1.0 else centre + step
    start, end = o + z * 3000.0 - y * 120.0, o + z * 900.0 - y * 120.0
    return lambda t: start + (end - start) * min(t / 4.0, 1.0)


@dataclass(frozen=True)
class Scenario:
    """One target motion of the gaze benchmark, laid out in front of the head.

    Attributes:
        name: e.g. ``"sine_x_0.5"`` (FLANGE x, sideways, at 0.5 Hz).
        target: time [s] to the target's LAB point (3,) [mm].
        seconds: [s] how long to run it.
        band_hz: [Hz] the motion's highest frequency, or None (ramps, steps).
        description: what it is, in words.
        arm: the arm's VAL MOVE during it (a :class:`~puma_head.motion.Trajectory`), or None.
        q: (6,) [rad] the arm's joints it is laid out from (held, unless ``arm``).
        arm_start_s: [s] when the arm starts its MOVE (it holds at the MOVE's start until then).
        visible: time [s] to two bools (left, right eye sees it), or None (always both): an
            occluder, for :func:`run`'s ``visible``.
        reappear_s: [s] the times the target comes back into view or into the head's range,
            from which reacquisition is timed.
    """

    name: str
    target: Callable[[float], np.ndarray]
    seconds: float
    band_hz: float | None
    description: str
    arm: Trajectory | None = None
    q: np.ndarray = field(default_factory=lambda: np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]))
    visible: Callable[[float], Any] | None = None
    reappear_s: tuple[float, ...] = ()
    arm_start_s: float = 0.0

    @property
    def moving_s(self) -> tuple[float, float] | None:
        """[s] (start, end) of the arm's MOVE within the run, or None without one."""
        if self.arm is None:
            return None
        return self.arm_start_s, self.arm_start_s + self.arm.duration

    def run(
        self, robot: Robot, controller: GazeController | None = None, **kwargs: Any
    ) -> Recording:
        """:func:`run` this motion: its duration, pose, arm and occluder.

        ``controller`` defaults to a :class:`GazeController` with its defaults; ``kwargs`` go
        to :func:`run` (``eyes``, ``noise_px``, ``seed``, ...).
        """
        controller = controller if controller is not None else GazeController(robot)
        kwargs.setdefault("q", self.q)
        return run(robot, controller, self.target, self.seconds, arm=self.arm,
                   arm_start_s=self.arm_start_s, visible=self.visible, **kwargs)  # fmt: skip


#: (axis name, FLANGE axis index, amplitude [mm]) of the sinusoids: sideways, vertical, depth
_SINE_AXES = (("x", 0, 250.0), ("y", 1, 90.0), ("depth", 2, 300.0))
#: [Hz] the sinusoids' frequencies
_SINE_HZ = (0.2, 0.5, 1.0)
#: The motions that :func:`scenarios` also gives during an arm MOVE.
_BASE = (
    *(f"sine_{name}_{hz:g}" for name, _, _ in _SINE_AXES for hz in _SINE_HZ),
    "lissajous", "lissajous_depth", "random", "ramp", "stop_and_go", "pendulum", "circle",
    "approach_recede",
)  # fmt: skip
#: The names of :func:`scenarios`, in order (``puma-head track --target NAME``).
SCENARIOS = (*_BASE, *(f"{n}_during_move" for n in _BASE), "occlusion", "leave_range")


def scenarios(robot: Robot | None = None, q: Any = None, *, seed: int = 0) -> dict[str, Scenario]:
    """The named, seeded target motions of the gaze benchmark, in front of the head at ``q``.

    All are FLANGE-relative about a centre 1.6 m ahead of the head (as :func:`target`'s):
    sinusoids at 0.2, 0.5 and 1.0 Hz along FLANGE x (±250 mm), y (±90 mm) and depth (±300 mm);
    two Lissajous figures; band-limited random motion (20 sinusoids from 0.05 to 1 Hz, random
    phases from ``seed``); a constant-velocity ramp; stop-and-go; a pendulum; a circle about the
    centre; approach and recession; each of those again as ``<name>_during_move``, while the
    arm makes a VAL MOVE at SPEED 50 from 2 s (pursuit and the VOR at once); a sinusoid with
    one eye, then both, occluded (``occlusion``); and a target that swings out of the head's
    range and back (``leave_range``).

    Args:
        robot: the robot (with the head); default the lab's, ``Robot("puma761")``.
        q: (6,) [rad] the arm joints the scenarios are laid out from (default a pose that
            looks at the table: 10, -35, 75, 0, 35, 0 deg).
        seed: the random motion's seed.

    Returns:
        {name: :class:`Scenario`}, in a fixed order.
    """
    from . import motion

    robot = robot if robot is not None else Robot("puma761")
    q0 = np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]) if q is None else as_array(q, "q", (6,))
    T = robot.placement("flange", q0)
    axes, o = T[:3, :3].T, T[:3, 3]  # rows: FLANGE x, y, z in LAB
    centre = o + axes[2] * 1600.0 + axes[0] * 40.0 - axes[1] * 120.0
    out: dict[str, Scenario] = {}

    def add(name: str, f: Callable[[float], np.ndarray], seconds: float, band: float | None,
            what: str, arm: Trajectory | None = None, **more: Any) -> None:  # fmt: skip
        out[name] = Scenario(name, f, seconds, band, what, arm, q0.copy(), **more)

    def along(k: int, amp: float, hz: float) -> Callable[[float], np.ndarray]:
        return lambda t: centre + axes[k] * amp * math.sin(2 * math.pi * hz * t)

    for name, k, amp in _SINE_AXES:
        for hz in _SINE_HZ:
            add(f"sine_{name}_{hz:g}", along(k, amp, hz), max(6.0, 3.0 / hz), hz,
                f"±{amp:g} mm along FLANGE {name} at {hz:g} Hz")  # fmt: skip
    add("lissajous", lambda t: centre + axes[0] * 260.0 * math.sin(2 * math.pi * 0.4 * t)
        + axes[1] * 90.0 * math.sin(2 * math.pi * 0.8 * t), 6.0, 0.8,
        "x 260 mm at 0.4 Hz with y 90 mm at 0.8 Hz")  # fmt: skip
    add("lissajous_depth", lambda t: centre + axes[0] * 200.0 * math.sin(2 * math.pi * 0.3 * t)
        + axes[2] * 250.0 * math.sin(2 * math.pi * 0.5 * t + 0.7), 8.0, 0.5,
        "x 200 mm at 0.3 Hz with depth 250 mm at 0.5 Hz")  # fmt: skip
    rng = np.random.default_rng(seed)
    freq = np.linspace(0.05, 1.0, 20)  # [Hz]
    phase = rng.uniform(0.0, 2 * math.pi, (3, freq.size))
    shape = 1.0 / np.sqrt(1.0 + freq / 0.3)  # more of the slow than of the fast
    rms = np.array([150.0, 60.0, 150.0])  # [mm] along FLANGE x, y, depth
    gain = rms[:, None] * shape[None, :] / math.sqrt(float((shape**2).sum()) / 2.0)

    def random_motion(t: float) -> np.ndarray:
        d = (gain * np.sin(2 * math.pi * freq[None, :] * t + phase)).sum(axis=1)
        return centre + axes.T @ d

    add(
        "random",
        random_motion,
        10.0,
        1.0,
        f"band-limited random (seed {seed}): 20 sinusoids, 0.05-1 Hz, RMS 150, 60, 150 mm",
    )
    add("ramp", lambda t: centre + axes[0] * (-300.0 + 200.0 * min(max(t - 0.5, 0.0), 3.0)),
        4.5, None, "sideways at a constant 200 mm/s for 3 s, from -300 mm")  # fmt: skip

    def stop_and_go(t: float) -> np.ndarray:
        k, r = divmod(t, 1.0)  # 0.5 s moving 150 mm (a cosine step), 0.5 s still, 4 times
        step = 0.5 * (1 - math.cos(math.pi * min(r / 0.5, 1.0)))
        return centre + axes[0] * (-300.0 + 150.0 * (k + step if k < 4 else 4.0))

    add("stop_and_go", stop_and_go, 5.0, None, "150 mm sideways in 0.5 s, then 0.5 s still, x4")
    w = math.sqrt(9810.0 / 500.0)  # [rad/s] a 500 mm pendulum, 25 deg, hung above the centre
    swing = math.radians(25.0)

    def pendulum(t: float) -> np.ndarray:
        a = swing * math.cos(w * t)
        return centre + 500.0 * (axes[0] * math.sin(a) + axes[1] * (math.cos(a) - 0.7))

    add(
        "pendulum",
        pendulum,
        6.0,
        w / math.pi,
        "a 500 mm pendulum swinging 25 deg (0.7 Hz; its height at twice that)",
    )
    add("circle", lambda t: centre + 300.0 * (axes[0] * math.cos(2 * math.pi * 0.25 * t)
        + axes[2] * math.sin(2 * math.pi * 0.25 * t)), 8.0, 0.25,
        "a 300 mm circle about the centre, in the horizontal plane, at 0.25 rev/s")  # fmt: skip
    near, far = o + axes[2] * 900.0 - axes[1] * 120.0, o + axes[2] * 3000.0 - axes[1] * 120.0
    add("approach_recede", lambda t: far + (near - far) * 0.5 * (1 - math.cos(2 * math.pi * t / 6)),
        6.0, 1 / 6, "from 3 m to 0.9 m and back, in 6 s (a cosine)")  # fmt: skip
    # each motion also while the arm makes a VAL MOVE (pursuit and the VOR at once), from 2 s
    move = motion.move(robot, q0, q0 + np.radians([15.0, -5.0, 5.0, 0.0, 0.0, 0.0]), speed=50.0)
    for base in list(out.values()):
        add(f"{base.name}_during_move", base.target, base.seconds, base.band_hz,
            f"{base.description}, while the arm makes a VAL MOVE at SPEED 50 from 2 s",
            move, arm_start_s=2.0)  # fmt: skip

    def occluder(t: float) -> tuple[bool, bool]:
        return (not 2.0 <= t < 2.3 and not 3.5 <= t < 3.8), not 3.5 <= t < 3.8

    add(
        "occlusion",
        along(0, 250.0, 0.5),
        6.0,
        0.5,
        "the 0.5 Hz sideways sinusoid; the left eye loses it for 0.3 s at 2 s, both at 3.5 s",
        visible=occluder,
        reappear_s=(2.3, 3.8),
    )
    # a target that swings about the head out past its 60 deg azimuth limit, and back
    pivot = o - axes[1] * 120.0
    reach = math.radians(85.0)

    def swing_out(t: float) -> np.ndarray:
        u = min(max((t - 0.5) / 2.0, 0.0), 1.0) if t < 3.0 else max(1.0 - (t - 3.0) / 2.0, 0.0)
        a = reach * 0.5 * (1.0 - math.cos(math.pi * u))
        return pivot + 1600.0 * (axes[0] * math.sin(a) + axes[2] * math.cos(a))

    back = 3.0 + 2.0 * math.acos(1.0 - 2.0 * math.radians(60.0) / reach) / math.pi
    add(
        "leave_range",
        swing_out,
        7.0,
        None,
        "1.6 m from the head, swung sideways to 85 deg (the eyes turn to 60) and back",
        reappear_s=(back,),
    )
    return out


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
) -> tuple[float, float]:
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

    Returns:
        (RMS error [px] over both eyes, the best jerk noise [mm/s^3]).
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
    horizon = (delay_frames + 0.5) * dt

    def arm_q(tt: float) -> np.ndarray:
        return _arm_state(scenario.arm, scenario.q, tt - scenario.arm_start_s)[0]

    centre = np.array([robot.camera_for(e).center for e in EYES])
    sigma = noise_px / robot.camera_for("left").f
    # every jerk at once: the controller's own bank of constant-acceleration filters
    bank = _Tracker(jerks, delay_frames=delay_frames)
    pred = np.empty((n, jerks.size, 3))  # [mm] each filter's prediction, horizon ahead
    for k in range(n):
        qk = arm_q(t[k])
        h = robot.aim(np.asarray(scenario.target(t[k]), dtype=float), qk)
        rays = [robot.rays(centre[e] + rng.normal(0.0, noise_px, 2), qk, h, eye)
                for e, eye in enumerate(EYES)]  # fmt: skip
        z_R = _midpoint(rays, sigma)
        assert z_R is not None  # both eyes aimed at one point within reach: their rays meet
        bank.update(t[k], *z_R)
        xs = bank.xs
        pred[k] = xs[:, :3] + horizon * xs[:, 3:6] + (0.5 * horizon**2) * xs[:, 6:]
    ahead = t + horizon
    keep = (ahead >= after_s) & (ahead <= min(scenario.seconds, until_s))
    if not keep.any():
        raise BadInput(f"no tick between {after_s:g} s and {min(scenario.seconds, until_s):g} s")
    sq = np.zeros(jerks.size)  # [px^2] each jerk's summed squared error, both eyes
    for j in np.flatnonzero(keep):
        qk = arm_q(ahead[j])
        h = robot.aim(np.asarray(scenario.target(ahead[j]), dtype=float), qk)
        for e, eye in enumerate(EYES):
            err = robot.project(pred[j], qk, h, eye) - centre[e]
            sq += np.sum(err * err, axis=-1)
    rms = np.sqrt(sq / (2 * keep.sum()))
    i = int(np.argmin(rms))
    return float(rms[i]), float(jerks[i])


def _arm_state(arm: Trajectory | None, q: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(q (6,) [rad], qdot (6,) [rad/s]) of ``arm`` at ``t`` [s] from its start.

    Still at its ends before it starts and after it ends; ``q``, still, without one.
    """
    if arm is None:
        return q, np.zeros(6)
    if t <= 0.0:
        return arm.q[0], np.zeros(6)
    if t >= arm.duration:
        return arm.q[-1], np.zeros(6)
    qs, qds, _ = arm.at(np.array([t]))
    return qs[0], qds[0]


def run(
    robot: Robot,
    controller: GazeController,
    target: Callable[[float], Any],
    duration_s: float,
    *,
    q: Any = None,
    arm: Trajectory | None = None,
    eyes: str = "model",
    noise_px: float = 0.0,
    seed: int = 0,
    head0: Any = None,
    radius_mm: float = 10.0,
    keep_frames: bool = False,
    visible: Callable[[float], Any] | None = None,
    arm_start_s: float = 0.0,
) -> Recording:
    """Run the loop: the arm moves (or holds), the target moves, the head follows.

    Args:
        robot: the robot (the controller's).
        controller: a :class:`GazeController`; it is reset first.
        target: a function from time [s] to the target's LAB point (3,) [mm].
        duration_s: [s] how long.
        q: (6,) [rad] the arm, held still (default zeros), unless ``arm`` is given.
        arm: a :class:`~puma_head.motion.Trajectory` the arm follows (held at its end after).
        eyes: ``"model"``: the pixels are ``Robot.project``'s plus seeded Gaussian noise
            ``noise_px`` [px] (each axis); ``"render"``: MuJoCo renders both eyes with the
            target as a red sphere, and the pixels are the blob OpenCV finds in each image
            (plus ``noise_px``), and the head moves through MuJoCo's position servos
            (:meth:`puma_head.sim.Scene.step`), the controller reading the angles they reach.
            The arm moves kinematically in both (VAL's servos hold its path).
        noise_px: [px] the pixel noise's standard deviation.
        seed: the noise generator's seed.
        head0: (3,) [rad] the head readings at the start; default aimed at the target at 0.
        radius_mm: [mm] the rendered target sphere's radius.
        keep_frames: with ``eyes="render"``, keep each tick's two images side by side, at half
            size, in :attr:`Recording.frames` (for a GIF).
        visible: a function from time [s] to two bools (left, right): whether each eye can see
            the target then (an occluder); default both, always. A hidden eye's pixels are
            NaN, as for a target off its image.
        arm_start_s: [s] when ``arm`` starts; the arm holds at its first sample until then.

    Returns:
        The :class:`Recording`, one row a vision tick.
    """
    eyes = choice(eyes, "eyes", ("model", "render"))
    if controller.robot is not robot:
        raise BadInput("the controller was made for another Robot")
    if not duration_s > 0:
        raise BadInput(f"duration_s must be positive [s], got {duration_s!r}")
    if arm is not None and not isinstance(arm, Trajectory):
        raise BadInput(f"arm must be a motion.Trajectory, got {type(arm).__name__}")
    q_still = np.zeros(6) if q is None else as_array(q, "q", (6,))
    if not (math.isfinite(arm_start_s) and arm_start_s >= 0.0):
        raise BadInput(f"arm_start_s must be a time >= 0 [s], got {arm_start_s!r}")
    rng = np.random.default_rng(seed)

    def arm_at(t: float) -> tuple[np.ndarray, np.ndarray]:
        return _arm_state(arm, q_still, t - arm_start_s)

    p0 = as_array(target(0.0), "target(0)", (3,))
    h = (
        robot.aim(p0, arm_at(0.0)[0])
        if head0 is None
        else as_array(head0, "head0", (3,)).astype(float).copy()
    )
    controller.reset()
    dt = 1.0 / controller.rate_hz
    n = round(duration_s * controller.rate_hz) + 1
    sub = max(1, round(controller.servo_hz / controller.rate_hz))
    centre = np.array([robot.camera_for(e).center for e in EYES])
    lo, hi, vmax = controller.lower, controller.upper, controller.velocity
    rec: dict[str, list[Any]] = {
        k: []
        for k in ("t", "q", "head", "target", "error", "seen", "commanded", "st", "sq", "sh", "sp")
    }
    scene, sphere = None, ""
    frames: list[np.ndarray] = []
    if eyes == "render":
        from . import sim

        scene = sim.Scene(robot)
        sphere = scene.add_sphere(p0, radius_mm, (1.0, 0.0, 0.0, 1.0))
        # a dotted plate 0.8 m behind the start, so that the images show the head's motion
        plate = sim.facing_pose(robot, arm_at(0.0)[0], h, p0, 800.0)
        scene.add_dot_grid(plate, 7, 9, 150.0, 20.0)
        scene.set_state(arm_at(0.0)[0], h)  # at rest
    h_cmd = h.copy()
    started = time.perf_counter()
    measured: dict[int, np.ndarray] = {}
    limited = False
    for k in range(n):
        t = k * dt
        qk, qdk = arm_at(t)
        p = as_array(target(t), "target(t)", (3,))
        px = np.full((2, 2), np.nan)
        for e, eye in enumerate(EYES):
            pix, ok = robot.project(p[None], qk, h, eye, return_mask=True)
            if ok[0]:
                px[e] = pix[0]
        rec["t"].append(t)
        rec["q"].append(qk)
        rec["head"].append(h + robot.head_zeros)
        rec["target"].append(p)
        rec["error"].append(px - centre)  # the truth, from the true state
        rec["commanded"].append(h_cmd + robot.head_zeros)
        if scene is not None:  # what the rendered eyes show, as OpenCV finds it
            scene.move_object(sphere, p)
            images = scene.render_stereo()
            for e, img in enumerate(images):
                blobs = sim.detect_blobs(img, (255, 0, 0))
                px[e] = blobs[0] if len(blobs) else np.nan
            if keep_frames:
                frames.append(np.hstack(images)[::2, ::2].copy())
        noisy = px + rng.normal(0.0, noise_px, (2, 2)) if noise_px > 0 else px.copy()
        inside = np.array([robot.camera_for(e).in_image(noisy[i]) for i, e in enumerate(EYES)])
        noisy[~inside] = np.nan  # off the image: not seen
        if visible is not None:
            shown = np.asarray(visible(t), dtype=bool).reshape(2)
            noisy[~shown] = np.nan  # occluded
        measured[k] = noisy
        seen = measured.pop(k - controller.delay_frames, None)
        rec["seen"].append(np.full((2, 2), np.nan) if seen is None else seen)
        controller.step(k, t, qk, qdk, h, seen)
        for s in range(sub):  # the servo, until the next tick
            ts = t + s * dt / sub
            qs, qds = arm_at(ts) if s else (qk, qdk)
            rates = np.clip(controller.head_rates(ts, qs, qds, h), -vmax, vmax)
            h_new = h_cmd + rates * (dt / sub)
            clipped = np.clip(h_new, lo, hi)
            if np.any(clipped != h_new) and not limited:
                controller.events.append(Event(ts, "limit", detail="at the head's joint limits"))
            limited = bool(np.any(clipped != h_new))
            rates = np.where(clipped != h_new, 0.0, rates)
            h_cmd = clipped
            if scene is None:  # the head is where it is told to be
                h = h_cmd
            else:  # the head moves through MuJoCo's servos, the encoders read where it went
                h = scene.step(arm_at(ts + dt / sub)[0], h_cmd, dt / sub, head_rates=rates)
            # the state when the step ends, where the head now is (Recording.servo_error_px)
            te = ts + dt / sub
            rec["st"].append(te)
            rec["sq"].append(arm_at(te)[0])
            rec["sh"].append(h + robot.head_zeros)
            rec["sp"].append(as_array(target(te), "target(t)", (3,)))
    if scene is not None:
        scene.close()
    wall = time.perf_counter() - started
    return Recording(
        np.array(rec["t"]),
        np.array(rec["q"]),
        np.array(rec["head"]),
        np.array(rec["target"]),
        np.array(rec["error"]),
        np.array(rec["seen"]),
        list(controller.events),
        controller.rate_hz,
        float(rec["t"][-1]) / wall if wall > 0 else math.inf,
        frames,
        np.array(rec["commanded"]),
        np.array(rec["st"]),
        np.array(rec["sq"]).reshape(-1, 6),
        np.array(rec["sh"]).reshape(-1, 3),
        np.array(rec["sp"]).reshape(-1, 3),
        robot,
    )
