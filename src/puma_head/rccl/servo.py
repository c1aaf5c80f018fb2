"""The arm's side of RCCL's real-time channel: its protocol, on the wall clock or a virtual one.

:class:`ServoEmulator` is the arm as the host's real-time channel saw it: it takes one
setpoint (:mod:`puma_head.rccl.packets`) a sample and answers each with the arm's state. The
arm itself, its joint servos on the URDF's dynamics, is a :class:`~puma_head.rccl.plant.ServoPlant`;
the emulator is the protocol around it, and the server that carries it:

- ``clock="wall"`` (the default): a UDP port on 127.0.0.1 served by a thread of its own, the
  arm's time the machine's (the emulator stands for the arm's controller, another machine:
  ``puma-head rccl-emulator`` runs it in a process of its own);
- ``clock="virtual"``: no thread and no socket. A :class:`~puma_head.rccl.Link` made with
  the emulator (``Link(emu)``) hands it each setpoint in memory, through the same encoder and
  decoder, and the arm's time moves only when the link's does, one period a sample.

Each sample is checked as RCCL's channel checked it; a failed check powers the arm off (the
brakes hold it where it is) and every state after says why (:class:`~puma_head.rccl.packets.Fault`):

- the packet's size and checksum (a bad one is dropped, as if lost);
- the setpoint within the joint limits, and its observed velocity (the step from the last
  setpoint over the time between them) within the URDF's velocity limit;
- the motor torques: the amplifiers saturate at the URDF's effort limits, and one saturated
  for :data:`~puma_head.rccl.plant.STALL_S` is a motor current fault;
- arm power;
- the host's timing: a setpoint not there by a period and a half after the last is a late
  sample, the last setpoint held; :data:`MAX_LATE` late samples in a row power the arm off.

Faults for tests are seeded or timed, so that each fires where it is told: ``drop_rate`` and
``corrupt_rate`` (setpoints lost, replies garbled, from ``seed``), ``power_off_after_s``,
``servo_fault_after_s`` and ``hang_after_s`` (timed on the emulator's clock from the first
setpoint that moves the arm, so that a test's fault lands part way through its motion however
long it took to start).

The answer to HELLO carries the joints whatever the feedback: the host learns the arm's
configuration once, when the channel opens, and follows it through the Locs after.
"""

from __future__ import annotations

import random
import socket
import threading
from collections import deque
from typing import Any

import numpy as np

from .._checks import as_array, choice
from .._window import Window
from ..clock import VirtualClock, WallClock, make_clock
from ..exceptions import BadInput
from ..model import Robot
from . import packets
from .packets import HELLO, RELEASE, Fault, State
from .plant import SERVO_DT_S, STALL_S, ServoPlant

__all__ = [
    "DEFAULT_PERIOD_S",
    "KEEP_STATES",
    "MAX_LATE",
    "SERVO_DT_S",
    "STALL_S",
    "START_DEG",
    "ServoEmulator",
]

#: [s] the sample period a link keeps by default. No source read gives RCCL's on the Unimate:
#: 28 ms is our choice (the docs' quick start says so).
DEFAULT_PERIOD_S = 0.028
#: Late samples in a row after which the arm is powered off.
MAX_LATE = 5
#: [deg] where the emulated arm stands when it starts: T6 about 1.1 m out and 0.3 m up, off
#: the wrist singularity (J5 = -30) and the shoulder one.
START_DEG = (10.0, -70.0, 190.0, 0.0, -30.0, 0.0)
#: The newest states :attr:`ServoEmulator.log` keeps (about half an hour at 28 ms).
KEEP_STATES = 60_000


class ServoEmulator:
    """The arm's servo side, on UDP (the wall clock) or in memory (a virtual clock).

    Args:
        arm: the arm preset (``"puma761"``, the Rochester arm, or ``"puma560"``).
        clock: ``"wall"`` (a UDP port on 127.0.0.1 and a thread) or ``"virtual"`` (neither:
            a lockstep :class:`~puma_head.rccl.Link` drives it).
        period_s: [s] the sample period the arm expects; None takes the host's, from its
            HELLO. A HELLO with another period is refused (``NOT UNDER CONTROL``).
        feedback: ``"loc"`` (T6's Loc in the arm's base frame [mm, deg], as TR 259 §7 says
            the lab's Purdue software returned) or ``"joints"`` [rad].
        drop_rate: the share of setpoints lost on the way (seeded by ``seed``).
        seed: the seed of the drops and corruptions.
        power_off_after_s: [s] arm power goes off this long after the arm first moves.
        corrupt_rate: the share of replies sent with a bad checksum (seeded).
        servo_fault_after_s: [s] a servo faults this long after the arm first moves.
        hang_after_s: [s] the arm stops answering (a dead link) this long after it first moves.
        start_deg: (6,) [deg] the joints it starts at (default :data:`START_DEG`).
        port: the UDP port (0: any free one; :attr:`address` says which); wall clock only.

    Attributes:
        clock: its clock (a :class:`~puma_head.clock.WallClock` or
            :class:`~puma_head.clock.VirtualClock`).
        address: ``"udp://127.0.0.1:PORT"`` for :class:`~puma_head.rccl.Link`; None on the
            virtual clock (give the link the emulator itself).
        plant: the arm (:class:`~puma_head.rccl.plant.ServoPlant`).
        received, answered, dropped, bad: packets in, replies out, setpoints dropped on
            purpose, and packets that were not packets.
        late: late samples in all.
        log: the newest :data:`KEEP_STATES` states it sent, as ``(seq, t [s], q (6,) [rad],
            qd (6,) [rad/s])``: what the arm really did, for a test or a plot (a ``Window``).

    Raises:
        BadInput: an unknown arm, clock or feedback, a rate outside [0, 1], a bad start.
    """

    def __init__(
        self,
        arm: str = "puma761",
        *,
        clock: str = "wall",
        period_s: float | None = None,
        feedback: str = "loc",
        drop_rate: float = 0.0,
        seed: int = 0,
        power_off_after_s: float | None = None,
        corrupt_rate: float = 0.0,
        servo_fault_after_s: float | None = None,
        hang_after_s: float | None = None,
        start_deg: Any = START_DEG,
        port: int = 0,
    ) -> None:
        self.feedback = choice(feedback, "feedback", ("loc", "joints"))
        self.clock: WallClock | VirtualClock = make_clock(clock)
        for name, rate in (("drop_rate", drop_rate), ("corrupt_rate", corrupt_rate)):
            if not 0.0 <= float(rate) <= 1.0:
                raise BadInput(f"{name} is a share in [0, 1], got {rate!r}")
        if period_s is not None and not 0.0 < float(period_s) <= 1.0:
            raise BadInput(f"period_s must be in (0, 1] s, got {period_s!r}")
        robot = Robot(arm)
        self.robot = robot
        self.period_s = None if period_s is None else float(period_s)
        self.drop_rate, self.corrupt_rate = float(drop_rate), float(corrupt_rate)
        self._rng = random.Random(seed)
        self.power_off_after_s = power_off_after_s
        self.servo_fault_after_s = servo_fault_after_s
        self.hang_after_s = hang_after_s
        q0 = np.radians(as_array(start_deg, "start_deg", (6,)))
        robot.check_limits(q0)
        self.plant = ServoPlant(robot, q0)
        self._sp_t: float | None = None  # [s] the host's time of the newest setpoint
        self._seg_t0 = 0.0  # [s] when the servos' segment under way started, on the clock
        self._lock = threading.RLock()
        self.late = 0
        self._late_run = 0
        self.received = self.answered = self.dropped = self.bad = 0
        self.log: Window[tuple[int, float, np.ndarray, np.ndarray]] = Window(KEEP_STATES)
        self._controlled = False
        self._host_period: float | None = None
        self._moved_at: float | None = None  # [s] when a setpoint first moved the arm
        self._last_at = 0.0
        self._seq = 0
        self._peer: Any = None
        self._outbox: deque[bytes] = deque()
        self._closed = False
        self.address: str | None = None
        if isinstance(self.clock, VirtualClock):
            self.clock.watch(self._time_passes)
            return
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(("127.0.0.1", int(port)))
        self.address = f"udp://127.0.0.1:{self._sock.getsockname()[1]}"
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="rccl-servo", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ the user's side
    @property
    def virtual(self) -> bool:
        """Whether it runs on a virtual clock (no thread, no socket)."""
        return isinstance(self.clock, VirtualClock)

    @property
    def q(self) -> np.ndarray:
        """(6,) [rad] the arm's actual joints now (a copy)."""
        with self._lock:
            return self.plant.q.copy()

    @property
    def qd(self) -> np.ndarray:
        """(6,) [rad/s] the arm's actual joint rates now (a copy)."""
        with self._lock:
            return self.plant.qd.copy()

    @property
    def powered(self) -> bool:
        """Whether arm power is on."""
        return self.plant.powered

    @property
    def fault(self) -> Fault:
        """The fault that powered the arm off (:class:`~puma_head.rccl.packets.Fault`), or NONE."""
        return self.plant.fault

    def t6(self) -> np.ndarray:
        """(4, 4) [mm] the arm's T6 now, in its base frame."""
        with self._lock:
            return self.plant.t6()

    def power_on(self) -> None:
        """The operator's ARM POWER ON: clears a fault; the arm holds where it stands."""
        with self._lock:
            self.plant.power_on()
            self._late_run = 0
            self._last_at = self.clock.now()

    def close(self) -> None:
        """Stop serving and close the port (no units); idempotent."""
        if self._closed:
            return
        self._closed = True
        if not self.virtual:
            self._stop.set()
            self._thread.join(timeout=5.0)
            self._sock.close()

    def __enter__(self) -> ServoEmulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ in memory
    def receive(self, data: bytes) -> None:
        """Take one packet from the host, now on the emulator's clock (the virtual clock's path).

        Its answer, if any, waits in the emulator's outbox for :meth:`reply`. A closed
        emulator hears nothing, as a port that nobody listens on.
        """
        if self._closed:
            return
        with self._lock:
            now = self.clock.now()
            self._timed_faults(now)
            self._take(data, "memory", now)

    def reply(self) -> bytes | None:
        """The oldest answer not yet read, or None (the virtual clock's path)."""
        with self._lock:
            return self._outbox.popleft() if self._outbox else None

    def _time_passes(self, t: float) -> None:
        """The virtual clock moved to ``t`` [s]: the late samples and timed faults up to then."""
        if self._closed:
            return
        with self._lock:
            while self._controlled and self.plant.powered and self._period() is not None:
                p = self._period()
                assert p is not None
                due = self._last_at + 1.5 * p
                if due >= t - 1e-12:  # a setpoint that comes at the due time is in time
                    break
                self._timed_faults(due)
                self._late_sample(p, due)
            self._timed_faults(t)
            self.plant.advance(t - self._seg_t0)  # where the arm is now, between samples

    # ------------------------------------------------------------------ on UDP
    def _serve(self) -> None:
        self._sock.settimeout(0.002)
        while not self._stop.is_set():
            data: bytes | None
            try:
                data, peer = self._sock.recvfrom(4096)
            except TimeoutError:
                data, peer = None, None
            except OSError:  # pragma: no cover - closed
                return
            now = self.clock.now()
            with self._lock:
                self._timed_faults(now)
                if data is not None:  # an empty datagram is a packet too (a bad one)
                    self._take(data, peer, now)
                elif self._controlled and self.plant.powered and self._period() is not None:
                    self._maybe_late(now)
                    self.plant.advance(now - self._seg_t0)  # the arm between samples

    # ------------------------------------------------------------------ the protocol
    def _timed_faults(self, now: float) -> None:
        if self._moved_at is None:
            return
        age = now - self._moved_at
        if self.power_off_after_s is not None and age >= self.power_off_after_s:
            self.power_off_after_s = None  # once
            self.plant.power_off(Fault.ARM_POWER_OFF)
        if self.servo_fault_after_s is not None and age >= self.servo_fault_after_s:
            self.servo_fault_after_s = None
            self.plant.power_off(Fault.SERVO_FAULT)

    def _state(self, now: float, joints: bool = False) -> bytes:
        joints = joints or self.feedback == "joints"
        plant = self.plant
        fb = plant.q.copy() if joints else plant.loc()
        st = State(
            self._seq, now, plant.powered, self._late_run > 0, self._late_run, plant.fault,
            joints, fb, plant.tau.copy(),
        )  # fmt: skip
        data = packets.encode_state(st)
        if self.corrupt_rate and self._rng.random() < self.corrupt_rate:
            data = data[:-1] + bytes([data[-1] ^ 0xFF])
        return data

    def _reply(self, now: float, joints: bool = False) -> None:
        if self._peer is None:
            return
        if self.hang_after_s is not None and self._moved_at is not None:
            if now - self._moved_at >= self.hang_after_s:
                return
        data = self._state(now, joints)
        if self._peer == "memory":
            self._outbox.append(data)
        else:
            try:
                self._sock.sendto(data, self._peer)
            except OSError:  # pragma: no cover - the host's port closed under us
                return
        self.answered += 1
        self.log.append((self._seq, now, self.plant.q.copy(), self.plant.qd.copy()))

    def _period(self) -> float | None:
        return self.period_s if self.period_s is not None else self._host_period

    def _maybe_late(self, now: float) -> None:
        p = self._period()
        assert p is not None
        if now - self._last_at >= 1.5 * p:
            self._late_sample(p, now)

    def _late_sample(self, p: float, now: float) -> None:
        # a late sample: the servos finish the last segment, then hold its end for a period
        self.late += 1
        self._late_run += 1
        self._last_at += p
        self.plant.hold(p)
        self._seg_t0 = now
        if self._late_run >= MAX_LATE:
            self.plant.power_off(Fault.TOO_MANY_LATE_SAMPLES)
        self._reply(now)

    def _take(self, data: bytes, peer: Any, now: float) -> None:
        self.received += 1
        try:
            sp = packets.decode_setpoint(data)
        except BadInput:
            self.bad += 1
            return
        if sp.command != HELLO and self.drop_rate and self._rng.random() < self.drop_rate:
            self.dropped += 1
            return
        plant = self.plant
        self._peer = peer
        self._seq = sp.seq
        if sp.command == HELLO:
            p = sp.t  # HELLO's time field carries the host's period [s]
            if self.period_s is not None and abs(p - self.period_s) > 1e-9:
                self._controlled = False
                if plant.powered:
                    plant.fault = Fault.NOT_UNDER_CONTROL
            else:
                self._host_period = p
                self._controlled = plant.powered
            self._last_at = now
            plant.hold_here()
            self._sp_t = None
            self._reply(now, joints=True)  # the joints once, so the host knows the configuration
            return
        if sp.command == RELEASE:
            self._controlled = False
            self._reply(now)
            return
        if not (self._controlled and plant.powered):
            self._reply(now)  # not under control: the state says why (powered, fault)
            return
        span = sp.t - self._sp_t if self._sp_t is not None else (self._period() or 0.0)
        fault = plant.check(sp.q, span)
        if fault:
            plant.power_off(fault)
            self._reply(now)
            return
        # the servos finish the segment they were on (to the last setpoint), the state is
        # read there, and the new segment (to this setpoint) is the next period's
        if self._moved_at is None and np.any(sp.q != plant.setpoint):
            self._moved_at = now
        plant.follow(sp.q, span)
        self._seg_t0 = now
        self._sp_t = sp.t
        self._late_run = 0
        self._last_at = now
        self._reply(now)
