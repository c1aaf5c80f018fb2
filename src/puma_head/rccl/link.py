"""The purdue mode of TR 259 §15: the host streams a joint setpoint every sample to the arm.

:class:`Link` is a :class:`~puma_head.rig.Controller` (``mode == "purdue"``) for
``Rig(arm, controller=rccl.Link(address))``. Its channel sends one setpoint
(:mod:`puma_head.rccl.packets`) at every sample of its period and reads the arm's state back;
between motions it sends the last setpoint again (the arm holds). The channel is one sample at
a time (``_cycle``), on a clock (:mod:`puma_head.clock`) and a packet line
(:mod:`puma_head.rccl.transport`) that it is given:

- on the wall clock, over UDP, a thread of its own drives it, as RCCL's channel ran apart from
  the user's program. While a link runs, the interpreter's thread switch interval is a
  fiftieth of its period, so that a user's thread that computes for seconds cannot hold the
  channel up for longer; and the channel wakes a little before each sample
  (:data:`~puma_head.clock.EARLY_S`) and waits the rest out awake;
- on a virtual clock (``Link(ServoEmulator(clock="virtual"))``), in memory, the waiting
  calls drive it: nothing sleeps, and every run is the same.

- A rig motion (``Rig.move`` and the rest) is sampled at the period and streamed; the call
  returns once the arm has come to its end (within :data:`SETTLE_DEG`).
- :class:`~puma_head.rccl.Manipulator` puts RCCL's trajectory generator on the channel:
  it computes each setpoint, one sample ahead, in the channel.
- The state is T6's Loc by default (TR 259 §7: "Our current Purdue robot control software
  only returns a Loc"). The arm's answer to HELLO gives its joints once; after that the link
  recovers the joints from each Loc with the configuration it holds: the closed-form IK
  branch, by whole turns, nearest where the joints it last recovered were heading (the last
  two, extrapolated), so that a motion through a singularity keeps its branch.
  ``feedback="joints"`` takes joints instead.

What a failure means, as on the console (the rig's trust rules hold):

- no usable reply (late, missing, or a bad checksum) for ``timeout_s``, or the port closed:
  :class:`~puma_head.exceptions.ControllerLost`; the rig is untrusted until ``Rig.sync()``;
- the arm's fault (power off, a velocity, torque or joint limit, too many late samples, a
  servo fault): :class:`~puma_head.exceptions.ControllerRefused` with the arm's words if the
  arm had not moved, else :class:`~puma_head.exceptions.ControllerOutOfSync` (the arm stopped
  part way), caused by the refusal. A sample whose state says power is off is skipped (no
  generator call, no new setpoint), as RCCL's channel skipped it; once power is back on the
  channel goes on.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _kernels, ik, motion
from .._checks import choice
from .._window import Window
from ..clock import EARLY_S, VirtualClock, WallClock
from ..exceptions import BadInput, ControllerLost, ControllerOutOfSync, ControllerRefused
from ..model import Robot
from ..records import JntAng, Loc, matrix_from_loc
from ..rig import Hand
from . import packets
from .packets import FAULTS, HELLO, RELEASE, SETPOINT, State
from .servo import DEFAULT_PERIOD_S, ServoEmulator
from .transport import MemoryLine, Transport, UdpLine

__all__ = [
    "DEFAULT_TIMEOUT_S",
    "EARLY_S",
    "KEEP_SAMPLES",
    "REPLY_SHARE",
    "SETTLE_DEG",
    "SETTLE_S",
    "START_DEG",
    "Link",
    "LinkStats",
    "sample_rows",
]

#: [deg] a rig motion ends when every joint of the arm is this close to the motion's end.
SETTLE_DEG = 0.01
#: [s] how long after its last setpoint a rig motion may take to settle.
SETTLE_S = 3.0
#: [deg] a motion must start this close to where the arm is (else the rig is out of sync).
START_DEG = 0.05
#: The newest samples' lateness :class:`LinkStats` keeps (a minute at 1 kHz).
KEEP_SAMPLES = 60_000
#: [s] without a usable reply for this long the link is lost (at least four periods).
DEFAULT_TIMEOUT_S = 0.25
#: The share of the period within which the arm's answer to a setpoint counts as on time.
REPLY_SHARE = 0.6


#: The interpreter's thread switch interval while a link runs: a fiftieth of its period, so
#: that a user's thread that computes for seconds holds the GIL (and the channel) for at most
#: that long (Python's own default is 5 ms, a fifth of RCCL's 28 ms period).
_SWITCH_SHARE = 1.0 / 50.0
_switch_lock = threading.Lock()
_switch: dict[str, Any] = {"links": 0, "saved": None}


def _fast_switch(period: float) -> None:
    with _switch_lock:
        if _switch["links"] == 0:
            _switch["saved"] = sys.getswitchinterval()
        _switch["links"] += 1
        sys.setswitchinterval(min(sys.getswitchinterval(), max(1e-4, period * _SWITCH_SHARE)))


def _restore_switch() -> None:
    with _switch_lock:
        _switch["links"] -= 1
        if _switch["links"] == 0 and _switch["saved"] is not None:
            sys.setswitchinterval(_switch["saved"])


def _address(address: str) -> tuple[str, int]:
    text = str(address)
    body = text[len("udp://") :] if text.startswith("udp://") else text
    host, _, port = body.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        number = -1
    if not host or not 0 < number < 65536:
        raise BadInput(f"a link's address is udp://HOST:PORT, got {address!r}")
    return host, number


def sample_rows(traj: motion.Trajectory, period_s: float) -> np.ndarray:
    """(n, 6) [rad] a rig motion's setpoints, one a period [s] from its start, its end last."""
    t = np.arange(1, math.ceil(traj.duration / period_s - 1e-9) + 1) * period_s
    return traj.at(np.minimum(t, traj.duration))[0] if len(t) else traj.q[-1:]


class LinkStats:
    """What the real-time channel did: counts, and each sample's lateness.

    Attributes:
        sent: setpoints sent.
        late: setpoints sent more than a tenth of a period after their time.
        replies: usable states received.
        missed: samples with no usable reply by the next sample.
        corrupt: replies that were not packets (a bad checksum, size or magic).
        skipped: samples the channel could not send at all (it was a whole period late).
        lateness_s: [s] how late each of the newest :data:`KEEP_SAMPLES` setpoints went, as
            a ``Window`` (a deque that slices); ``lateness_s.total`` counts them all.
    """

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self.sent = self.late = self.replies = self.missed = self.corrupt = self.skipped = 0
        self.lateness_s: Window[float] = Window(KEEP_SAMPLES)

    def summary(self) -> dict[str, float]:
        """p50, p99 and the largest lateness [s], and the share of late setpoints (no units)."""
        lat = np.array(self.lateness_s, dtype=float)
        if lat.size == 0:
            return {"p50_s": 0.0, "p99_s": 0.0, "max_s": 0.0, "late_share": 0.0}
        return {
            "p50_s": float(np.percentile(lat, 50)),
            "p99_s": float(np.percentile(lat, 99)),
            "max_s": float(lat.max()),
            "late_share": self.late / max(self.sent, 1),
        }

    def __repr__(self) -> str:
        s = self.summary()
        return (
            f"LinkStats(sent={self.sent}, late={self.late}, missed={self.missed}, "
            f"p99={s['p99_s'] * 1e3:.3f} ms, max={s['max_s'] * 1e3:.3f} ms)"
        )


class Link:
    """A :class:`~puma_head.rig.Controller` that streams setpoints to the arm, one a sample.

    Args:
        address: the arm's ``udp://HOST:PORT`` (a wall-clock
            :class:`~puma_head.rccl.ServoEmulator`'s ``address``), or a
            :class:`~puma_head.rccl.ServoEmulator` itself: on a virtual clock the link runs in
            lockstep with it, in memory (see below); on the wall clock, over its UDP port.
        feedback: ``"loc"`` (the arm returns T6's Loc; the link recovers joints) or
            ``"joints"``; it must be what the arm sends.
        timeout_s: [s] how long without a usable reply before the link is lost (default
            :data:`DEFAULT_TIMEOUT_S`, at least four periods).
        period_s: [s] the sample period (default 28 ms, our choice: no source gives RCCL's).

    **The virtual clock.** Given a ``ServoEmulator(clock="virtual")``, the link has no thread
    and no socket. Each sample's setpoint and state pass in memory through the same encoder
    and decoder as on UDP, the emulator integrates that sample, and the shared clock moves
    one period a sample; nothing sleeps. Time passes only while the host waits:
    ``Rig.move`` (and every rig motion), ``Manipulator.wait`` and :meth:`sleep` run samples
    until they are done. So a program written for the real arm runs unchanged, and the same
    seeds give the same joints, states and stats, bit for bit, at any load.
    :meth:`delay` makes the host late for chosen samples, on either clock.

    Attributes:
        period_s: [s] the sample period.
        clock: the link's clock (the emulator's, on the virtual clock).
        stats: the channel's :class:`LinkStats`.
        log: the newest :data:`KEEP_SAMPLES` states as the link read them, ``(seq, q (6,)
            [rad])``, the joints recovered from each Loc (a ``Window``).
        state: the newest :class:`~puma_head.rccl.packets.State` from the arm.

    Raises:
        BadInput: a bad address, feedback or period.
        ControllerLost: the arm does not answer HELLO within ``timeout_s``.
        ControllerRefused: the arm answers with a fault (power off, another period), or
            sends another feedback than ``feedback``.
    """

    mode = "purdue"

    def __init__(
        self,
        address: str | ServoEmulator,
        *,
        feedback: str = "loc",
        timeout_s: float | None = None,
        period_s: float | None = None,
    ) -> None:
        self.feedback = choice(feedback, "feedback", ("loc", "joints"))
        period = DEFAULT_PERIOD_S if period_s is None else float(period_s)
        if not 0.0 < period <= 1.0 or not math.isfinite(period):
            raise BadInput(f"period_s must be in (0, 1] s, got {period_s!r}")
        self.period_s = period
        wait = DEFAULT_TIMEOUT_S if timeout_s is None else float(timeout_s)
        if not wait > 0.0 or not math.isfinite(wait):
            raise BadInput(f"timeout_s must be a positive time [s], got {timeout_s!r}")
        self.timeout_s = max(wait, 4.0 * period)
        self.clock: WallClock | VirtualClock
        self._line: Transport
        if isinstance(address, ServoEmulator) and address.virtual:
            self.clock = address.clock
            self._line = MemoryLine(address)
            self.host, self.port, self.address = "", 0, "memory"
        else:
            text = address.address if isinstance(address, ServoEmulator) else address
            self.host, self.port = _address(str(text))
            self.address = f"udp://{self.host}:{self.port}"
            self.clock = WallClock(early_s=min(EARLY_S, period / 4.0))  # a quarter, at most
            try:
                self._line = UdpLine(self.host, self.port, self.clock)
            except OSError as exc:
                raise ControllerLost("HELLO", f"cannot reach {self.address}") from exc
        self.stats = LinkStats(period)
        self.log: Window[tuple[int, np.ndarray]] = Window(KEEP_SAMPLES)
        self.robot: Robot | None = None
        self._cv = threading.Condition()
        self._queue: deque[np.ndarray] = deque()
        self._source: Callable[[float, np.ndarray], np.ndarray | None] | None = None
        self._lost: str | None = None
        self._failure: BaseException | None = None  # a source's error, for its caller
        self._closed = False
        self._delays: deque[float] = deque()  # [s] how late the next samples go (delay())
        self._observers: list[Callable[[], None]] = []
        self.head = np.zeros(3)
        self.tool: Loc | None = None
        self.hand: Hand | None = None
        # on the wall clock, the compiled kernels a motion's plan and check call, compiled or
        # loaded now (once numba is loaded): a first call later holds the interpreter ~0.1 s,
        # and the samples of the stream that runs from HELLO on would go late (in lockstep
        # nothing is late, and nothing is warmed)
        if not self.virtual:
            _kernels.warm_per_call()
        try:
            self._line.send(packets.encode_setpoint(HELLO, 0, period, np.zeros(6)))
            state = self._hello_reply()
        except OSError as exc:
            self._line.close()
            raise ControllerLost("HELLO", f"cannot reach {self.address}") from exc
        except (ControllerLost, ControllerRefused):
            self._line.close()
            raise
        self.state: State = state
        self._q_arm = state.feedback.copy()  # the joints, once; Locs after (feedback="loc")
        self._q_before = self._q_arm.copy()  # the joints one state before
        self._q_cmd = self._q_arm.copy()
        self._last_good = self.clock.now()
        self._thread = threading.Thread(target=self._channel, name="rccl-channel", daemon=True)
        self._stop = threading.Event()
        self._attached = False
        self._t0 = self.clock.now()  # [s] the channel's start: setpoint k is for t0 + k P
        self._k = 0  # the newest sample's number
        self._sp = self._q_cmd.copy()  # the setpoint the next sample sends
        self._sent_seq = 0  # the newest setpoint's sequence number
        # the channel runs from HELLO on, as RCCL's control() starts it: the arm holds (and
        # counts no late sample) while the rig that takes the link is being made
        if not self.virtual:
            _fast_switch(self.period_s)
            self._thread.start()

    @property
    def virtual(self) -> bool:
        """Whether the link runs in lockstep on a virtual clock (no thread, no socket)."""
        return self.clock.virtual

    @property
    def lost(self) -> str | None:
        """Why the link was lost, or None while it holds."""
        return self._lost

    def observe(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` in the channel after every sample (and once when the link is lost).

        It runs within the sample's time: it must be quick (a channel's process publishes
        the sample with it).
        """
        self._observers.append(fn)

    def _hello_reply(self) -> State:
        deadline = self.clock.now() + self.timeout_s
        unreadable = 0
        while True:
            data = self._line.recv(deadline)
            if data is None:
                why = f"no answer from {self.address} within {self.timeout_s:g} s"
                if unreadable:
                    why = f"no readable answer ({unreadable} packets that were not states)"
                raise ControllerLost("HELLO", why)
            try:
                state = packets.decode_state(data)
            except BadInput:
                unreadable += 1
                continue
            if state.fault:
                raise ControllerRefused("HELLO", FAULTS[state.fault])
            if not state.joints:
                raise ControllerLost("HELLO", "the arm's answer to HELLO has no joints")
            return state

    # ------------------------------------------------------------------ Controller hooks
    def attach(self, robot: Robot) -> None:
        """Take the rig's :class:`Robot` (for the IK that recovers joints) and start the channel.

        :class:`~puma_head.rig.Rig` calls it when it is made, then reads the joints back. The
        channel has run since HELLO, holding the arm (on the wall clock a thread; on the
        virtual clock when time passes); from now on it recovers the joints of each Loc.
        """
        with self._cv:
            self.robot = robot
            self._attached = True

    def _recover(self, loc: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """(6,) [rad] the joints of the arm's Loc (T6 [mm, deg]): the branch nearest ``ref``."""
        assert self.robot is not None
        p = self.robot.ik_params
        T = matrix_from_loc(Loc(*loc.tolist()))
        # every branch (no limits: the arm is where it is), one pose in scalar floats, J4
        # at the wrist singularity where it was heading
        sols, _, _ = ik.solve(T.tolist(), *p.lengths, q4_ref=float(ref[3]), sense=p.sense)
        if not sols:
            raise ControllerLost("", f"the arm's Loc {loc.tolist()} has no joints")
        raw = np.array([q for q, _ in sols])
        cand = ref + np.remainder(raw - ref + math.pi, 2.0 * math.pi) - math.pi
        return cand[int(np.argmin(np.abs(cand - ref).max(axis=1)))]

    def _check(self, command: str) -> None:
        if self._closed:
            raise ControllerLost(command, "the link is closed")
        if self._lost is not None:
            raise ControllerLost(command, self._lost)
        if not self._attached:
            raise BadInput("the link has no robot yet: give it to a Rig (Rig(controller=link))")

    def where(self) -> JntAng:
        """The arm's joints [deg], from its newest state.

        Raises:
            ControllerLost: the link is lost or closed.
        """
        with self._cv:
            self._check("WHERE")
            return JntAng.from_radians(self._q_arm)

    @property
    def q_arm(self) -> np.ndarray:
        """(6,) [rad] the arm's joints as the link last recovered them (a copy)."""
        with self._cv:
            return self._q_arm.copy()

    @property
    def qd_arm(self) -> np.ndarray:
        """(6,) [rad/s] the arm's joint rates: its last two recovered states' difference."""
        with self._cv:
            return (self._q_arm - self._q_before) / self.period_s

    @property
    def state_age_s(self) -> float:
        """[s] how long ago the newest state came (for extrapolating ``q_arm`` by ``qd_arm``)."""
        with self._cv:
            return self.clock.now() - self._last_good

    @property
    def time_s(self) -> float:
        """[s] the link's clock: the time since the channel started (setpoint k is for k P)."""
        return self.clock.now() - self._t0

    @property
    def q_command(self) -> np.ndarray:
        """(6,) [rad] the setpoint the channel sent last (a copy)."""
        with self._cv:
            return self._q_cmd.copy()

    def refusal(self, command: str, start: np.ndarray) -> Exception:
        """The arm's fault as the exception a motion from ``start`` (6,) [rad] raises.

        :class:`~puma_head.exceptions.ControllerRefused` if the arm is still there, else
        :class:`~puma_head.exceptions.ControllerOutOfSync` caused by the refusal.
        """
        refused = ControllerRefused(command, FAULTS[self.state.fault])
        moved = np.degrees(np.abs(self._q_arm - start)).max()
        if moved <= START_DEG:
            return refused
        at = np.degrees(self._q_arm).round(3).tolist()
        out = ControllerOutOfSync(f"{refused.message}: the arm stopped part way, at {at} deg")
        out.__cause__ = refused
        return out

    def move_trajectory(self, traj: motion.Trajectory) -> None:
        """Stream a rig motion, sampled at the period, and wait until the arm is at its end.

        Raises:
            ControllerOutOfSync: it does not start where the arm is (``Rig.sync()`` first), or
                the arm faulted part way.
            ControllerRefused: the arm is faulted (power off ...) or a generator drives it.
            ControllerLost: the link was lost.
        """
        command = f"{traj.kind} motion of {traj.duration:.3f} s"
        self.stream(command, sample_rows(traj, self.period_s), traj.q[0], traj.duration)

    def stream(self, command: str, rows: np.ndarray, q0: np.ndarray, duration: float) -> None:
        """Stream setpoints ``rows`` (n, 6) [rad], one a sample, from ``q0`` (6,) [rad]; wait.

        :meth:`move_trajectory`'s body, for a motion already sampled at the period
        (:func:`sample_rows`) that lasts ``duration`` [s]; its exceptions are the same.
        """
        end = rows[-1]
        with self._cv:
            self._check(command)
            if self._source is not None:
                raise ControllerRefused(command, "an rccl.Manipulator drives the arm")
            self._fresh_state(command)
            if self.state.fault or not self.state.powered:
                raise ControllerRefused(command, FAULTS[self.state.fault] or "ARM POWER OFF")
            start = self._q_arm.copy()
            off = np.degrees(np.abs(q0 - start)).max()
            if off > START_DEG:
                raise ControllerOutOfSync(
                    f"the arm is at {np.degrees(start).round(3).tolist()} deg, {off:.3f} deg "
                    "from where the motion starts: Rig.sync() reads it back"
                )
            self._queue.extend(rows)
            give_up = self.clock.now() + duration * 2.0 + SETTLE_S + self.timeout_s
            while True:
                if self._lost is not None:
                    raise ControllerLost(command, self._lost)
                if self.state.fault:
                    self._queue.clear()
                    raise self.refusal(command, start)
                if not self._queue and np.degrees(np.abs(self._q_arm - end)).max() <= SETTLE_DEG:
                    return
                if self.clock.now() > give_up:
                    self._queue.clear()
                    raise ControllerOutOfSync(
                        f"the arm did not settle at the motion's end: it is at "
                        f"{np.degrees(self._q_arm).round(3).tolist()} deg"
                    )
                self._pass_time(give_up)

    def _fresh_state(self, command: str) -> None:
        """Wait (holding the condition) for the arm's answer to a setpoint sent after now."""
        after = self._sent_seq
        give_up = self.clock.now() + self.timeout_s
        while self.state.seq <= after and self._lost is None:
            if self.clock.now() > give_up:
                break  # the channel's own timeout says lost; the check below raises it
            self._pass_time(give_up)
        if self._lost is not None:
            raise ControllerLost(command, self._lost)

    def move_joints(self, q: np.ndarray) -> None:
        """One joint move to ``q`` (6,) [rad] from where the arm is, at VAL's full SPEED."""
        with self._cv:
            self._check("move")
            start = self.q_command
        assert self.robot is not None
        self.move_trajectory(motion.move(self.robot, start, JntAng.from_radians(q)))

    def move_head(self, head: np.ndarray) -> None:
        """The head has its own line, not this one: recorded only, (3,) [rad]."""
        self.head = np.array(head, dtype=float)

    def set_tool(self, tool: Loc) -> None:
        """The arm side has no TOOL (the host's equations hold it): recorded only [mm, deg]."""
        self.tool = tool

    def set_hand(self, hand: Hand) -> None:
        """The hand is not on the channel: recorded only."""
        self.hand = hand

    # ------------------------------------------------------------------ time passing
    def _pass_time(self, until: float) -> None:
        """Let at most a period pass (holding the condition), and no later than ``until`` [s].

        On the virtual clock one sample runs (or, once the channel has ended, the clock
        moves on a period); on the wall clock the channel's thread runs while this waits.
        """
        if self.virtual:
            if self._lost is None and not self._closed:
                self._cycle()
            else:
                self.clock.sleep_until(min(until, self.clock.now() + self.period_s))
            return
        left = until - self.clock.now()
        self._cv.wait(timeout=max(1e-4, min(self.period_s, left)))

    def run_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        """Let time pass until ``done()`` is true or ``timeout_s`` [s] have passed on the clock.

        On the virtual clock samples run meanwhile; on the wall clock it waits for the
        channel's thread. Returns whether ``done()`` came true.
        """
        give_up = self.clock.now() + float(timeout_s)
        with self._cv:
            while not done():
                if self.clock.now() >= give_up:
                    return False
                self._pass_time(give_up)
            return True

    def sleep(self, seconds: float) -> None:
        """Let ``seconds`` [s] pass on the link's clock: samples run for that long.

        On the wall clock it sleeps (the channel's thread runs meanwhile).

        Raises:
            BadInput: not a finite time >= 0.
        """
        s = float(seconds)
        if not (math.isfinite(s) and s >= 0.0):
            raise BadInput(f"sleep takes a time >= 0 [s], got {seconds!r}")
        if not self.virtual:
            time.sleep(s)
            return
        end = self.clock.now() + s
        with self._cv:
            P = self.period_s
            while self._t0 + (self._k + 1) * P <= end + 1e-12:
                if not (self._lost is None and not self._closed):
                    break
                self._cycle()
            self.clock.sleep_until(end)

    def delay(self, seconds: float, samples: int = 1) -> None:
        """Make the host late: each of the next ``samples`` samples goes ``seconds`` [s] late.

        A test of the arm's hold and of its power-off after ``MAX_LATE`` late samples: on the
        virtual clock the lateness is exact. A delay of a period or more skips samples, as a
        host that late would.

        Raises:
            BadInput: not a time >= 0, or not a whole number of samples >= 1.
        """
        s = float(seconds)
        if not (math.isfinite(s) and s >= 0.0) or int(samples) != samples or samples < 1:
            raise BadInput(f"delay takes a time >= 0 [s] and samples >= 1, got {seconds!r}, "
                           f"{samples!r}")  # fmt: skip
        with self._cv:
            self._delays.extend([s] * int(samples))

    # ------------------------------------------------------------------ the generator hook
    def drive(self, source: Callable[[float, np.ndarray], np.ndarray | None] | None) -> None:
        """Put a setpoint generator on the channel (None takes it off).

        ``source(t [s], q_last (6,) [rad]) -> (6,) [rad] or None`` is called in the channel
        (its thread on the wall clock) once a sample, a sample ahead: RCCL's second user hook,
        whose commands go out at the next sample. ``t`` is the time (on the link's clock,
        :attr:`time_s`) at which the arm is to be at the setpoint: it is sent at the next
        sample, and the servos reach it a period later. None holds the last setpoint. An
        exception from it stops the stream: the arm holds, and the exception is kept for the
        source (:meth:`failure`). A sample whose state says arm power is off, or a fault, is
        skipped: the source is not called.

        Raises:
            ControllerRefused: a rig motion is under way, or another source drives the arm.
        """
        with self._cv:
            self._check("drive")
            if source is not None and self._queue:
                raise ControllerRefused("drive", "a rig motion is under way")
            if source is not None and self._source is not None:
                raise ControllerRefused("drive", "another generator drives the arm")
            self._source = source
            self._failure = None

    def failure(self) -> BaseException | None:
        """The exception the generator raised in the channel's thread, if any."""
        with self._cv:
            return self._failure

    # ------------------------------------------------------------------ the channel
    def _channel(self) -> None:
        """The wall clock's driver: one sample each period until stopped or lost."""
        while not self._stop.is_set() and self._cycle():
            pass

    def _cycle(self) -> bool:
        """One sample: its setpoint at its time, the arm's state back, the next setpoint.

        Returns False once the channel has ended (the link lost).
        """
        going = self._one_sample()
        for fn in self._observers:
            fn()
        return going

    def _one_sample(self) -> bool:
        P = self.period_s
        self._k += 1
        deadline = self._t0 + self._k * P
        with self._cv:
            extra = self._delays.popleft() if self._delays else 0.0
        self.clock.sleep_until(deadline + extra)
        now = self.clock.now()
        if now - deadline > P:  # a whole period (or more) late: skip to the present
            behind = int((now - deadline) // P)
            self.stats.skipped += behind
            self._k += behind
            deadline = self._t0 + self._k * P
        k = self._k
        lateness = max(0.0, now - deadline)
        try:
            self._line.send(packets.encode_setpoint(SETPOINT, k, k * P, self._sp))
        except OSError as exc:
            self._lose(f"the port failed: {exc}")
            return False
        self.stats.sent += 1
        self._sent_seq = k
        self.stats.lateness_s.append(lateness)
        if lateness > 0.1 * P:
            self.stats.late += 1
        # the arm's answer is awaited until REPLY_SHARE of the period, less the time the
        # channel wakes early: so that after a missed answer the rest of the sample's work
        # and the wake-up for the next still fit (at 1 ms, 0.35 ms); a later answer is read
        # at the next sample
        wait = max(0.1 * P, REPLY_SHARE * P - self.clock.early_s)
        if not self._read_replies(k, deadline + wait):
            self.stats.missed += 1
        if self.clock.now() - self._last_good > self.timeout_s:
            self._lose(f"no reply from the arm for {self.timeout_s:.3f} s")
            return False
        self._sp = self._next(self._sp, (k + 2) * P)  # sent at k + 1, reached at k + 2
        return True

    def _read_replies(self, seq: int, until: float) -> bool:
        """Read states until the one for ``seq`` (True) or the time ``until`` (False)."""
        while True:
            data = self._line.recv(until)
            if data is None:
                return False
            try:
                state = packets.decode_state(data)
            except BadInput:
                self.stats.corrupt += 1
                continue
            self._take(state)
            if state.seq == seq:
                return True

    def _take(self, state: State) -> None:
        with self._cv:
            self.stats.replies += 1
            self._last_good = self.clock.now()
            self.state = state
            if state.joints != (self.feedback == "joints"):
                sends = "joints" if state.joints else "a Loc"
                self._lost = (
                    f"the arm sends {sends}, not what Link(feedback={self.feedback!r}) reads"
                )
            elif state.joints:
                self._q_before, self._q_arm = self._q_arm, state.feedback.copy()
            elif self.robot is None:
                pass  # no robot yet to recover joints with: the arm holds where HELLO had it
            else:
                # the arm moves on as it moved: the branch nearest that, by whole turns (a
                # branch that meets another at a singularity is told from it by its motion)
                ahead = 2.0 * self._q_arm - self._q_before
                try:
                    q = self._recover(state.feedback, ahead)
                except ControllerLost as exc:
                    self._lost = str(exc)
                else:
                    self._q_before, self._q_arm = self._q_arm, q
            self.log.append((state.seq, self._q_arm.copy()))
            self._cv.notify_all()

    def _next(self, sp: np.ndarray, t: float) -> np.ndarray:
        """The next setpoint, for the arm at ``t`` [s]: a queued row, the generator's, or ``sp``."""
        with self._cv:
            skipped = bool(self.state.fault) or not self.state.powered
            if skipped:
                self._queue.clear()
                nxt = self._q_arm.copy()  # the arm is stopped: hold where it stands
            elif self._queue:
                nxt = self._queue.popleft()
            else:
                nxt = sp
            source = self._source
        if source is not None and not skipped:
            try:
                got = source(t, sp)
            except Exception as exc:  # the generator's error is its caller's, not ours
                with self._cv:
                    self._failure, self._source = exc, None
                got = None
            if got is not None:
                nxt = np.array(got, dtype=float)
        with self._cv:
            self._q_cmd = nxt
            self._cv.notify_all()
        return nxt

    def _lose(self, why: str) -> None:
        with self._cv:
            self._lost = why
            self._cv.notify_all()

    def close(self) -> None:
        """RELEASE the arm (it holds where it is), stop the channel, close the port; idempotent."""
        if self._closed:
            return
        self._stop.set()
        if self._thread.ident is not None:  # it was started: its switch interval goes back
            self._thread.join(timeout=5.0)
            _restore_switch()
        try:
            self._line.send(packets.encode_setpoint(RELEASE, 0, 0.0, self._q_cmd))
        except OSError:
            pass
        self._line.close()
        with self._cv:
            self._closed = True
            self._cv.notify_all()

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
