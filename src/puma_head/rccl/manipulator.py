"""RCCL's task level on a rig in purdue mode: motion requests towards position equations.

:class:`Manipulator` puts a trajectory generator on the rig's :class:`~puma_head.rccl.Link`.
The user's program queues requests (:meth:`Manipulator.move`) and goes on; the generator,
in the link's thread, computes one setpoint a sample, a sample ahead:

1. The equation is evaluated once for the sample (a ``func`` term called once, ``hold``
   terms as they were when the motion started) and solved for T6
   (:mod:`puma_head.rccl.equations`).
2. The setpoint moves from where the arm was when the motion started, T6₀ (or its joints
   q₀), towards the equation's T6(t), by the motion's profile s(τ) from 0 to 1:

   - ``mode="cartesian"``: the position p₀ + s (p(t) - p₀)... written as
     p(t) + (1 - s)(p₀ - p(t)), and the rotation R(t) exp((1 - s) log(R(t)ᵀ R₀)): a
     straight line and one rotation about a fixed axis when the target is still;
   - ``mode="joint"``: q(t) + (1 - s)(q₀ - q(t)), with q(t) the IK of T6(t).

   At s = 0 the setpoint is the start, at rest, however the target moves; at s = 1 it is
   the target, and the arm keeps tracking it after the motion is done (a moving COORD is
   followed until the next request).
3. The IK is the closed-form branch of the configuration the manipulator holds (the one the
   arm was in when it took over, or the one a joint motion's ``config`` changed it to), by
   whole turns nearest the last setpoint.
4. The setpoint is checked before it is sent: joint limits, joint rates (the URDF's velocity
   limits) and joint accelerations (VAL's full-speed ones). One that fails is not sent: the
   request fails with the reason, and the arm is stopped, each joint decelerating at its
   limit, then held.

The profile is RCCL's: a segment time ``tseg_s`` (or one from ``velocity``), with transitions
of ``ta_s`` at each end, here a cosine ramp of the velocity, so that s has continuous rate and
acceleration: a cruise at 1 / (T - ta) between ramps of ta.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from typing import Any

import numpy as np

from .. import ik, motion
from .._window import Window
from ..exceptions import BadInput, ControllerLost, ControllerOutOfSync, OutsideLimits, Unreachable
from ..rig import Rig
from .equations import Position, Sample
from .link import SETTLE_DEG, SETTLE_S, Link

__all__ = [
    "DEFAULT_TRANSITION_S",
    "DEFAULT_VELOCITY",
    "FUNC_SHARE",
    "Manipulator",
    "ManipulatorStats",
    "Request",
    "profile",
]

#: (mm/s, deg/s): the translation and rotation speeds a motion's time comes from by default.
DEFAULT_VELOCITY = (100.0, 30.0)
#: [s] the transition (acceleration) time at each end of a motion.
DEFAULT_TRANSITION_S = 0.2
#: The share of the period a func term's function may take (its overruns are counted).
FUNC_SHARE = 0.25
#: The newest samples' compute times the stats keep.
KEEP_SAMPLES = 60_000


def _log3(R: np.ndarray) -> np.ndarray:
    c = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    angle = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * w
    if math.pi - angle < 1e-6:  # near a half turn: the axis from the symmetric part
        axis = np.sqrt(np.maximum((np.diag(R) + 1.0) / 2.0, 0.0))
        k = int(np.argmax(axis))
        axis = (R[:, k] + np.eye(3)[k]) / (2.0 * axis[k]) if axis[k] > 0 else axis
        return angle * axis / np.linalg.norm(axis)
    return angle * w / (2.0 * math.sin(angle))


def _exp3(w: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(w))
    if angle < 1e-12:
        return np.eye(3)
    k = w / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def profile(tau: float, T: float, ta: float) -> float:
    """s(τ) in [0, 1]: RCCL's segment of time ``T`` [s] with transitions ``ta`` [s] at each end.

    The rate of s ramps up as a cosine over [0, ta], cruises at 1 / (T - ta), and ramps down
    over [T - ta, T]: rate and acceleration are zero at both ends. ``T >= 2 ta``.
    """
    if tau <= 0.0:
        return 0.0
    if tau >= T:
        return 1.0
    V = 1.0 / (T - ta)
    if ta <= 0.0:
        return tau * V

    def ramp(x: float) -> float:  # the distance of the ramp-up after x [s]
        return V * (x / 2.0 - ta / (2.0 * math.pi) * math.sin(math.pi * x / ta))

    if tau < ta:
        return ramp(tau)
    if tau <= T - ta:
        return V * (tau - ta / 2.0)
    return 1.0 - ramp(T - tau)


class Request:
    """A motion request: where it goes, how, and how it ended.

    Attributes:
        position: the :class:`~puma_head.rccl.Position` it moves to.
        mode: ``"joint"`` or ``"cartesian"``.
        status: ``"queued"``, ``"moving"``, ``"done"``, ``"failed"`` or ``"stopped"``.
        error: the exception a failed request ended with (raised again by ``wait``).
        duration_s: [s] the segment's time, once it started.
        started_s, ended_s: [s] on the manipulator's clock.
    """

    def __init__(self, position: Position, mode: str, tseg_s: float | None,
                 velocity: tuple[float, float], ta_s: float) -> None:  # fmt: skip
        self.position, self.mode = position, mode
        self.tseg_s, self.velocity, self.ta_s = tseg_s, velocity, ta_s
        self.status = "queued"
        self.config: frozenset[str] = frozenset()  # VAL's words it ends in (joint mode)
        self.error: BaseException | None = None
        self.duration_s: float | None = None
        self.started_s: float | None = None
        self.ended_s: float | None = None
        self._done = threading.Event()

    @property
    def finished(self) -> bool:
        """Whether it is over: done, failed or stopped (no units)."""
        return self._done.is_set()

    def finish(self, status: str, t: float, error: BaseException | None = None) -> None:
        """End it (the manipulator does): ``status``, at ``t`` [s] on its clock, with ``error``."""
        if not self._done.is_set():
            self.status, self.ended_s, self.error = status, t, error
            self._done.set()

    def __repr__(self) -> str:
        return f"Request({self.position!r}, mode={self.mode!r}, status={self.status!r})"


class ManipulatorStats:
    """What the generator did.

    Attributes:
        samples: samples computed.
        overruns: func terms' calls that took more than :data:`FUNC_SHARE` of the period.
        compute_s: [s] each of the newest samples' compute time (a ``Window``).
        link: the link's :class:`~puma_head.rccl.LinkStats` (``late``, ``sent``, ...).
    """

    def __init__(self, link: Link) -> None:
        self.samples = 0
        self.overruns = 0
        self.compute_s: Window[float] = Window(KEEP_SAMPLES)
        self.link = link.stats

    @property
    def late(self) -> int:
        """Setpoints the link sent late (no units)."""
        return self.link.late

    def __repr__(self) -> str:
        worst = max(self.compute_s, default=0.0)
        return (
            f"ManipulatorStats(samples={self.samples}, overruns={self.overruns}, "
            f"late={self.late}, worst compute={worst * 1e3:.3f} ms)"
        )


class _Motion:
    """A request under way: its start, its time, and its profile."""

    def __init__(self, req: Request, t0: float, T: float, held: dict[int, np.ndarray],
                 T6_0: np.ndarray, q0: np.ndarray) -> None:  # fmt: skip
        self.req, self.t0, self.T, self.held = req, t0, T, held
        self.T6_0, self.q0 = T6_0, q0


class Manipulator:
    """RCCL's task level on a rig in purdue mode (its controller an :class:`~puma_head.rccl.Link`).

    Args:
        rig: the :class:`~puma_head.rig.Rig`; it must be trusted (synced).
        period_s: [s] the sample period; the link's (None), or the same number.

    Its clock, ``t`` [s], starts at 0 when it takes over. While it drives the arm a rig
    motion is refused; :meth:`close` hands the arm back and syncs the rig.

    Raises:
        BadInput: the rig is not in purdue mode, or ``period_s`` is not the link's.
        ControllerOutOfSync: the rig is not trusted (``Rig.sync()`` first).
        ControllerRefused: something else drives the link.
    """

    def __new__(cls, rig: Rig, *, period_s: float | None = None) -> Manipulator:
        """A Manipulator, or the kind its rig's link asks for (its ``manipulator_class``).

        A link whose channel runs in a process of its own (:class:`~puma_head.rccl.ProcessLink`)
        has its own kind, whose generator runs there.
        """
        kind = getattr(rig.controller, "manipulator_class", None)
        if cls is Manipulator and isinstance(kind, type) and issubclass(kind, Manipulator):
            return super().__new__(kind)
        return super().__new__(cls)

    def __init__(self, rig: Rig, *, period_s: float | None = None) -> None:
        link = rig.controller
        if not isinstance(link, Link):
            raise BadInput(
                "a Manipulator drives a rig in purdue mode: Rig(arm, controller=rccl.Link(address))"
            )
        if period_s is not None and abs(float(period_s) - link.period_s) > 1e-12:
            raise BadInput(
                f"the link samples every {link.period_s} s; a period is chosen when the link "
                "is opened: rccl.Link(address, period_s=...)"
            )
        if not rig.trusted:
            raise ControllerOutOfSync("the rig does not know where the arm is: Rig.sync() first")
        self.rig, self.link, self.robot = rig, link, rig.robot
        self.period_s = link.period_s
        self.stats = ManipulatorStats(link)
        p = self.robot.ik_params
        self._args = (*p.lengths, p.sense)
        self._lo, self._hi = np.array(p.lower), np.array(p.upper)
        vel, acc, _ = motion.limits(self.robot, 100.0)
        self._vmax, self._amax = vel, acc
        q = link.q_command
        self._branch = self._branch_of(q)
        self._lock = threading.Lock()
        self._queue: deque[Request] = deque()
        self._motion: _Motion | None = None
        self._tracking: tuple[Position, dict[int, np.ndarray]] | None = None
        self._stopping = False
        self._q_prev = q.copy()  # the setpoint before the last: for the rate of change
        self._t_start: float | None = None
        self._sample_now: Sample | None = None
        #: the exception that last stopped the arm (a request's, or the tracking's after its
        #: request was done), or None
        self.error: BaseException | None = None
        self._closed = False
        link.drive(self._sample)

    # ------------------------------------------------------------------ the user's side
    def move(
        self,
        position: Position,
        *,
        mode: str = "joint",
        tseg_s: float | None = None,
        velocity: Any = None,
        ta_s: float = DEFAULT_TRANSITION_S,
        config: str | None = None,
    ) -> Request:
        """Queue a motion to ``position``; it starts when the ones before it are done.

        Args:
            position: the :class:`~puma_head.rccl.Position` to go to (and then track).
            mode: ``"joint"`` or ``"cartesian"`` (RCCL's ``setmod``).
            tseg_s: [s] the segment's time; at least ``2 ta_s``.
            velocity: mm/s, or (mm/s, deg/s): the segment's time from the distance and
                rotation to go when it starts (default :data:`DEFAULT_VELOCITY`); not with
                ``tseg_s``.
            ta_s: [s] the transition time at each end.
            config: VAL's configuration words (``"RIGHTY ABOVE"``, any of LEFTY/RIGHTY,
                ABOVE/BELOW, FLIP/NOFLIP) for a joint motion: it ends in that configuration,
                which the manipulator holds from then on (RCCL changes configuration in joint
                mode only). None keeps the one it holds.

        Returns:
            the :class:`Request`; :meth:`wait` waits for it.

        Raises:
            BadInput: not a Position, an unknown mode, a bad time or velocity, or the
                manipulator is closed.
        """
        req = self._request(position, mode, tseg_s, velocity, ta_s, config)
        with self._lock:
            self._queue.append(req)
        return req

    def _request(self, position: Position, mode: str, tseg_s: float | None, velocity: Any,
                 ta_s: float, config: str | None) -> Request:  # fmt: skip
        """The request :meth:`move` queues, its arguments checked."""
        if self._closed:
            raise BadInput("the manipulator is closed")
        if not isinstance(position, Position):
            raise BadInput(f"move takes an rccl.Position, got {type(position).__name__}")
        if mode not in ("joint", "cartesian"):
            raise BadInput(f"mode must be 'joint' or 'cartesian', got {mode!r}")
        words: frozenset[str] = frozenset()
        if config is not None:
            if mode != "joint":
                raise BadInput("a configuration changes in a joint motion only (mode='joint')")
            words = frozenset(str(config).upper().split())
            pairs = (("LEFTY", "RIGHTY"), ("ABOVE", "BELOW"), ("FLIP", "NOFLIP"))
            known = {w for pair in pairs for w in pair}
            if not words or not words <= known or any(set(pr) <= words for pr in pairs):
                raise BadInput(
                    f"config takes VAL's words LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP, "
                    f"one of each pair, got {config!r}"
                )
        ta = float(ta_s)
        if not (math.isfinite(ta) and ta >= 0.0):
            raise BadInput(f"ta_s must be a time >= 0 [s], got {ta_s!r}")
        if tseg_s is not None and velocity is not None:
            raise BadInput("give tseg_s or velocity, not both")
        if tseg_s is not None:
            ts = float(tseg_s)
            if not (math.isfinite(ts) and ts >= 2.0 * ta and ts > 0.0):
                raise BadInput(f"tseg_s must be a time >= 2 ta_s = {2 * ta:g} s, got {tseg_s!r}")
        vel: Any = DEFAULT_VELOCITY if velocity is None else velocity
        try:
            pair = (
                (float(vel), DEFAULT_VELOCITY[1]) if np.ndim(vel) == 0 else tuple(map(float, vel))
            )
        except (TypeError, ValueError):
            raise BadInput(f"velocity is mm/s or (mm/s, deg/s), got {velocity!r}") from None
        if len(pair) != 2 or not all(math.isfinite(v) and v > 0.0 for v in pair):
            raise BadInput(f"velocity is mm/s or (mm/s, deg/s), both > 0, got {velocity!r}")
        req = Request(position, mode, tseg_s, (pair[0], pair[1]), ta)
        req.config = words
        for term in position.terms:
            if term.kind == "func":  # on a virtual clock a call takes no time: no budget
                term.budget_s = None if self.link.virtual else FUNC_SHARE * self.period_s
        return req

    def wait(self, request: Request, timeout_s: float | None = None) -> bool:
        """Wait until ``request`` is over; True if it is, False if ``timeout_s`` [s] ran out.

        Raises:
            Unreachable: the request failed so (out of reach, too fast, too sudden), or
                another error it failed with (OutsideLimits, a func term's BadInput).
            ControllerLost: the link was lost.
            ControllerRefused: the arm faulted before it moved.
            ControllerOutOfSync: the arm faulted part way.
        """
        clock = self.link.clock
        limit = None if timeout_s is None else clock.now() + float(timeout_s)
        while not request.finished:
            self._check_link(request)
            left = self.period_s if limit is None else min(self.period_s, limit - clock.now())
            if left <= 0:
                return False
            self.link.run_until(lambda: request.finished, left)
        if request.error is not None:
            raise request.error
        return True

    def _check_link(self, request: Request) -> None:
        failure = self.link.failure()
        if failure is not None and not request.finished:
            request.finish("failed", self.t, failure)
            return
        try:
            self.link.where()
        except ControllerLost as exc:
            request.finish("failed", self.t, exc)
            return
        state = self.link.state
        if state.fault and not request.finished:
            request.finish("failed", self.t, self.link.refusal("move", self._q_prev))

    def stop(self) -> None:
        """Stop: drop every request (``"stopped"``); the arm decelerates at its limits, holds.

        No units; it returns at once, and the stop takes a few samples.
        """
        with self._lock:
            self._stopping = True
            t = self.t
            for req in self._queue:
                req.finish("stopped", t)
            self._queue.clear()
            if self._motion is not None:
                self._motion.req.finish("stopped", t)
                self._motion = None
            self._tracking = None

    @property
    def t(self) -> float:
        """[s] the manipulator's clock: the time of the sample computed last."""
        return 0.0 if self._t_start is None else self._t_now - self._t_start

    @property
    def t0_s(self) -> float | None:
        """[s] when its clock reads 0, on the link's clock; None before its first sample.

        The state for setpoint ``k`` is the arm at ``k * period_s`` on the link's clock.
        """
        return self._t_start

    _t_now = 0.0

    def close(self) -> None:
        """Stop, hand the arm back to the rig, and sync the rig once the arm has settled.

        The arm settles when every joint is within ``SETTLE_DEG`` of its last setpoint
        (for at most ``SETTLE_S``); then the rig reads the joints back.
        """
        if self._closed:
            return
        self.stop()
        clock = self.link.clock
        deadline = clock.now() + SETTLE_S
        self.link.run_until(self._at_rest, SETTLE_S)
        self._closed = True
        self.link.drive(None)

        def settled() -> bool:  # the arm at its last setpoint, or the link gone
            if self.link.failure() is not None or self.link.state.fault:
                return True
            try:
                self.link.where()
            except ControllerLost:
                return True
            return bool(np.degrees(np.abs(self.link.q_arm - self.link.q_command)).max()
                        <= SETTLE_DEG)  # fmt: skip

        self.link.run_until(settled, max(0.0, deadline - clock.now()))
        self.rig.sync()

    def _at_rest(self) -> bool:
        with self._lock:
            return not self._stopping

    def __enter__(self) -> Manipulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ the generator
    def _branch_of(self, q: np.ndarray) -> int:
        raw, ok, _ = ik.branches(self._t6_of(q)[None], *self._args)
        err = np.where(ok[0], np.abs(self._wrap(raw[0] - q)).max(axis=1), np.inf)
        return int(np.argmin(err))

    @staticmethod
    def _wrap(a: np.ndarray) -> np.ndarray:
        return np.remainder(a + math.pi, 2.0 * math.pi) - math.pi

    def _t6_of(self, q: np.ndarray) -> np.ndarray:
        return self.robot.base_inv @ self.robot.placement("t6", q)

    def _ik(self, T6: np.ndarray, near: np.ndarray, what: str) -> np.ndarray:
        q, ok = ik.one_branch(T6[None], *self._args, self._branch)
        if not ok[0]:
            raise Unreachable(what, "out of reach", "no joints in the held configuration")
        return near + self._wrap(q[0] - near)

    def _sample(self, t: float, q_last: np.ndarray) -> np.ndarray | None:
        """The setpoint for the arm at ``t`` [s] (the link's clock), or None to hold."""
        start = time.perf_counter()
        with self._lock:
            if self._t_start is None:
                self._t_start = t
            self._t_now = t
            try:
                out = self._setpoint(t - self._t_start, q_last)
            except Exception as exc:  # the request (or the tracking after it) fails; the arm stops
                self.error = exc
                if self._motion is not None:
                    self._motion.req.finish("failed", t - self._t_start, exc)
                    self._motion = None
                for req in self._queue:
                    req.finish("stopped", t - self._t_start)
                self._queue.clear()
                self._tracking = None
                self._stopping = True
                out = self._stop_step(q_last)
        if self._sample_now is not None:
            self.stats.overruns += self._sample_now.overruns
            self._sample_now = None
        self._q_prev = q_last.copy()
        self.stats.samples += 1
        self.stats.compute_s.append(time.perf_counter() - start)
        return out

    def _stop_step(self, q_last: np.ndarray) -> np.ndarray | None:
        """Decelerate each joint at its limit; None once at rest (the link holds)."""
        P = self.period_s
        v = (q_last - self._q_prev) / P
        dv = np.minimum(np.abs(v), self._amax * P)
        v = v - np.sign(v) * dv
        if not np.any(v):
            self._stopping = False
            return None
        return np.clip(q_last + v * P, self._lo, self._hi)

    def _setpoint(self, t: float, q_last: np.ndarray) -> np.ndarray | None:
        if self._stopping:
            return self._stop_step(q_last)
        sample = self._sample_now = Sample(t)
        if self._motion is None and self._queue:
            self._start(self._queue.popleft(), t, q_last, sample)
        m = self._motion
        if m is None:
            if self._tracking is None:
                return None
            pos, held = self._tracking
            sample.held = held
            q = self._ik(pos.solve(sample), q_last, repr(pos))
            return self._checked(q, q_last, repr(pos))
        sample.held = m.held
        target = m.req.position.solve(sample)
        s = profile(t - m.t0, m.T, m.req.ta_s)
        what = repr(m.req.position)
        if m.req.mode == "cartesian":
            T = np.eye(4)
            T[:3, 3] = target[:3, 3] + (1.0 - s) * (m.T6_0[:3, 3] - target[:3, 3])
            R = target[:3, :3]
            T[:3, :3] = R @ _exp3((1.0 - s) * _log3(R.T @ m.T6_0[:3, :3]))
            q = self._ik(T, q_last, what)
        else:
            q1 = self._ik(target, q_last, what)
            q = q1 + (1.0 - s) * (m.q0 - q1)
        q = self._checked(q, q_last, what)
        if s >= 1.0:
            m.req.finish("done", t)
            self._motion = None
            self._tracking = (m.req.position, m.held)
        return q

    def _branch_for(self, T6: np.ndarray, near: np.ndarray, words: frozenset[str],
                    what: str) -> int:  # fmt: skip
        """The IK branch of ``T6`` with VAL's configuration ``words``, nearest ``near``."""
        raw, ok, _ = ik.branches(T6[None], *self._args)
        cands = near + self._wrap(raw[0] - near)
        have = ik.config_of(cands, self.robot)
        fits = [b for b in range(8) if ok[0, b] and words <= set(str(have[b]).split())]
        if not fits:
            raise Unreachable(what, "configuration not available", " ".join(sorted(words)))
        return min(fits, key=lambda b: float(np.abs(cands[b] - near).max()))

    def _start(self, req: Request, t: float, q_last: np.ndarray, sample: Sample) -> None:
        held = req.position.latch()
        sample.held = held
        target = req.position.solve(sample)
        if req.config:  # a joint motion that changes configuration: hold the new one
            self._branch = self._branch_for(target, q_last, req.config, repr(req.position))
        T6_0 = self._t6_of(q_last)
        if req.tseg_s is not None:
            T = float(req.tseg_s)
        else:
            dist = float(np.linalg.norm(target[:3, 3] - T6_0[:3, 3]))
            angle = math.degrees(float(np.linalg.norm(_log3(target[:3, :3].T @ T6_0[:3, :3]))))
            T = max(dist / req.velocity[0], angle / req.velocity[1])
            if req.mode == "joint":
                q1 = self._ik(target, q_last, repr(req.position))
                T = max(T, float(np.max(np.abs(q1 - q_last) / self._vmax)))
            T = max(T + req.ta_s, 2.0 * req.ta_s, self.period_s)
        req.status, req.started_s, req.duration_s = "moving", t, T
        self._motion = _Motion(req, t, T, held, T6_0, q_last.copy())
        self._tracking = None

    def _checked(self, q: np.ndarray, q_last: np.ndarray, what: str) -> np.ndarray:
        P = self.period_s
        if np.any(q < self._lo) or np.any(q > self._hi):
            j = int(np.argmax((q < self._lo) | (q > self._hi)))
            raise OutsideLimits(
                f"{what}: J{j + 1} would go to {math.degrees(q[j]):.3f} deg, outside "
                f"[{math.degrees(self._lo[j]):.1f}, {math.degrees(self._hi[j]):.1f}]",
                joint=j + 1,
            )
        checks = (
            ("too fast", "turn at", "deg/s", np.abs(q - q_last) / P, self._vmax),
            ("too sudden", "accelerate at", "deg/s^2",
             np.abs(q - 2.0 * q_last + self._q_prev) / (P * P), self._amax),
        )  # fmt: skip
        for reason, verb, unit, value, limit in checks:
            if np.any(value > limit):
                j = int(np.argmax(value / limit))
                raise Unreachable(
                    what, reason, f"J{j + 1} would {verb} {math.degrees(value[j]):.1f} {unit}, "
                    f"over its {math.degrees(limit[j]):.1f}",
                )  # fmt: skip
        return q
