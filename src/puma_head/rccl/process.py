"""The real-time channel in a process of its own: a stream that the user's Python cannot make late.

A :class:`~puma_head.rccl.Link`'s channel is a thread of the user's process: any pure-Python
thread of the user's holds it up through the interpreter lock. :class:`ProcessLink` runs the
channel (the socket, the setpoints of rig motions, and a
:class:`~puma_head.rccl.Manipulator`'s generator with its position equations and ``func``
terms) in a Python process of its own, started for the link, at SCHED_FIFO with its memory
locked where the OS allows it (:func:`~puma_head.clock.take_realtime`; one warning line on
stderr where it does not), as ros2_control's controller manager runs. So it keeps its period
whatever the user's threads do, and on a busy machine ahead of every ordinary process.

The user's side is a mirror: every sample the channel's process publishes what it saw (the
arm's state and recovered joints, the setpoint, the stats, the log, each request's status),
and the :class:`ProcessLink` here holds it, so that it reads as a :class:`Link` reads and is
one (a subclass). Commands go the other way over the same pipe. What crosses is pickled:

- a rig motion crosses as its setpoints, sampled at the period;
- a position equation crosses with :meth:`~puma_head.rccl.Manipulator.move`; a ``func`` term
  must pickle (a module-level function, or a callable object of one): one that does not is
  refused with :class:`~puma_head.exceptions.BadInput`, naming the term. A ``varb`` or
  ``hold`` set here is set there too (:meth:`~puma_head.rccl.Term.set`, by the term's key). A
  ``func`` term's counts (``evaluations``, ``overruns``) are the channel's process's: the
  manipulator's ``stats`` carry them back;
- the arm's errors come back as the same exceptions.

If the user's process dies, the channel's process sees its pipe close, RELEASEs the arm and
ends; if the channel's process dies, the link is lost (the rig untrusted).
"""

from __future__ import annotations

import importlib
import itertools
import multiprocessing.spawn
import os
import pickle
import socket
import subprocess
import sys
import threading
import time
from collections import deque
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from .._window import Window
from ..clock import REALTIME_PRIORITY, WallClock, take_realtime
from ..exceptions import (
    BadInput,
    ControllerLost,
    ControllerOutOfSync,
    ControllerRefused,
    PumaHeadError,
)
from ..model import Robot
from ..rig import Rig
from .equations import Position, Term
from .link import DEFAULT_TIMEOUT_S, KEEP_SAMPLES, Link, LinkStats
from .manipulator import DEFAULT_TRANSITION_S, Manipulator, ManipulatorStats, Request
from .servo import DEFAULT_PERIOD_S, ServoEmulator

__all__ = ["BELOW_CHANNEL", "PUBLISH_S", "START_S", "ProcessLink", "ProcessManipulator", "main"]

#: [s] how long the channel's process may take to start and hear the arm's HELLO.
START_S = 60.0
#: [s] the channel's process publishes what it saw at most this often (every sample at 28 ms;
#: several samples in one message at 1 ms), so that publishing costs the channel little.
PUBLISH_S = 0.005
#: how far below the channel's priority the process's other threads run (its publisher and
#: the thread that takes the user's calls), so that the channel preempts them
BELOW_CHANNEL = 5
_FD_ENV = "PUMA_HEAD_CHANNEL_FD"


def _preparation() -> dict[str, Any]:
    """What multiprocessing's spawn hands a child of the user's main module and path."""
    data = multiprocessing.spawn.get_preparation_data("rccl-channel")
    data.pop("authkey", None)  # the pipe is a private socket pair: no key is needed
    return dict(data)


def _safe(exc: BaseException, op: str) -> BaseException:
    """An exception that pickles: the package's as they are, anything else as a lost link."""
    if isinstance(exc, PumaHeadError):
        return exc
    return ControllerLost(op, f"the channel's process failed: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------------------- the user's side
class ProcessLink(Link):
    """A :class:`~puma_head.rccl.Link` whose channel runs in a process of its own.

    Args:
        address: the arm's ``udp://HOST:PORT``, or a wall-clock
            :class:`~puma_head.rccl.ServoEmulator` (its address).
        feedback: ``"loc"`` or ``"joints"``, as :class:`~puma_head.rccl.Link`'s.
        timeout_s: [s] how long without a usable reply before the link is lost.
        period_s: [s] the sample period (default 28 ms).
        priority: the channel process's SCHED_FIFO priority (1-99), or None for none.
        preload: modules the channel's process imports before its channel starts: those
            that hold ``func`` terms' functions and that the user's main module does not
            import itself (the process runs the main module's top level first, as
            multiprocessing's spawn does). A module first imported while the channel runs
            holds it up for as long as the import takes (hundreds of ms for a large one).

    Attributes:
        pid: the channel's process.
        realtime_refused: what the OS refused of real-time scheduling (empty: none).

    Raises:
        BadInput: a bad address, feedback or period; a virtual-clock emulator (its lockstep
            :class:`~puma_head.rccl.Link` is already immune).
        ControllerLost: the arm does not answer HELLO, or the process does not start.
        ControllerRefused: the arm answers with a fault.
    """

    def __init__(
        self,
        address: str | ServoEmulator,
        *,
        feedback: str = "loc",
        timeout_s: float | None = None,
        period_s: float | None = None,
        priority: int | None = REALTIME_PRIORITY,
        preload: tuple[str, ...] = (),
    ) -> None:
        if isinstance(address, ServoEmulator):
            if address.virtual:
                raise BadInput("a virtual-clock emulator runs in lockstep: rccl.Link(emu)")
            address = str(address.address)
        period = DEFAULT_PERIOD_S if period_s is None else float(period_s)
        wait = DEFAULT_TIMEOUT_S if timeout_s is None else float(timeout_s)
        cfg = {"address": str(address), "feedback": feedback, "timeout_s": wait,
               "period_s": period, "priority": priority, "preload": tuple(preload),
               # the user's main module and path, as multiprocessing's spawn hands them on,
               # so that a func term of the user's script unpickles there
               "prepare": _preparation()}  # fmt: skip
        self.clock = WallClock()
        self._cv = threading.Condition()
        mine, theirs = socket.socketpair()
        env = dict(os.environ, **{_FD_ENV: str(theirs.fileno())})
        self._proc = subprocess.Popen(
            [sys.executable, "-c", "from puma_head.rccl.process import main; main()"],
            env=env, pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
        )  # fmt: skip
        theirs.close()
        self._conn = Connection(mine.detach())
        self._send_lock = threading.Lock()
        self.pid = self._proc.pid
        try:
            self._conn.send(("open", cfg))
            msg: tuple[Any, ...] = ("sample",)
            while msg[0] == "sample":  # nothing but "ready" or "failed" comes first; still
                if not self._conn.poll(START_S):
                    raise ControllerLost(
                        "HELLO", f"the channel's process did not start in {START_S} s"
                    )
                msg = self._conn.recv()
        except (EOFError, OSError):
            self._end_process()
            raise ControllerLost("HELLO", "the channel's process ended on starting") from None
        except ControllerLost:
            self._end_process()
            raise
        if msg[0] == "failed":
            self._end_process()
            raise msg[1]
        _, state, self.realtime_refused, ident = msg
        if self.realtime_refused:
            sys.stderr.write(
                "puma-head: the real-time channel runs without "
                + "; ".join(self.realtime_refused)
                + " (docs/quickstart/rccl.md, 'Real-time scheduling')\n"
            )
        self.feedback, self.period_s, self.timeout_s = ident
        self.host, self.port, self.address = "", 0, str(address)
        self.stats = LinkStats(self.period_s)
        self.log = Window(KEEP_SAMPLES)
        self.robot: Robot | None = None
        self._queue: deque[np.ndarray] = deque()
        self._source = None
        self._lost: str | None = None
        self._failure: BaseException | None = None
        self._closed = False
        self._attached = False
        self._delays: deque[float] = deque()
        self._observers: list[Any] = []
        self.head = np.zeros(3)
        self.tool = None
        self.hand = None
        self.state = state
        self._q_arm = state.feedback.copy()
        self._q_before = self._q_arm.copy()
        self._q_cmd = self._q_arm.copy()
        self._age = (0.0, time.monotonic())  # (the newest state's age there, when told)
        self._time = (0.0, time.monotonic())  # (the link's clock there, when told)
        self._ids = itertools.count(1)
        self._replies: dict[int, tuple[bool, Any]] = {}
        #: the ProcessManipulator that drives the arm, if any
        self.generator: ProcessManipulator | None = None
        self._ended: str | None = None
        self._receiver = threading.Thread(target=self._receive, name="rccl-receiver", daemon=True)
        self._receiver.start()

    #: the Manipulator a rig on this link gets (its generator runs in the channel's process)
    manipulator_class: type[Manipulator] | None = None  # set below, once the class exists

    # -- the pipe
    def _send(self, msg: tuple[Any, ...]) -> None:
        with self._send_lock:
            self._conn.send(msg)

    def call(self, op: str, *args: Any) -> Any:
        """Run ``op`` in the channel's process and wait for its answer (or its exception).

        Raises:
            ControllerLost: the channel's process is gone.
        """
        cid = next(self._ids)
        try:
            self._send(("call", cid, op, args))
        except (OSError, ValueError):
            raise ControllerLost(op, self._ended or "the channel's process is gone") from None
        with self._cv:
            while cid not in self._replies:
                if self._ended is not None:
                    raise ControllerLost(op, self._ended)
                self._cv.wait(0.1)
            ok, value = self._replies.pop(cid)
        if not ok:
            raise value
        return value

    def _receive(self) -> None:
        while True:
            try:
                msg = self._conn.recv()
            except (EOFError, OSError):
                with self._cv:
                    self._ended = "the channel's process ended"
                    if self._lost is None and not self._closed:
                        self._lost = self._ended
                    self._cv.notify_all()
                return
            if msg[0] == "reply":
                _, cid, ok, value = msg
                with self._cv:
                    self._replies[cid] = (ok, value)
                    self._cv.notify_all()
            elif msg[0] == "sample":
                self._mirror(msg[1])

    def _mirror(self, snap: dict[str, Any]) -> None:
        now = time.monotonic()
        with self._cv:
            self.state = snap["state"]
            self._q_arm, self._q_before, self._q_cmd = snap["q"]
            self._age, self._time = (snap["age"], now), (snap["time"], now)
            st = self.stats
            (st.sent, st.late, st.replies, st.missed, st.corrupt, st.skipped) = snap["counts"]
            st.lateness_s.extend(snap["lateness"])
            self.log.extend(snap["log"])
            if snap["lost"] is not None:
                self._lost = snap["lost"]
            if snap["failure"] is not None:
                self._failure = snap["failure"]
            m = self.generator
            if m is not None and snap["manipulator"] is not None:
                m.take(snap["manipulator"])
            self._cv.notify_all()

    # -- the Link's members that live in the other process
    def attach(self, robot: Robot) -> None:
        """Take the rig's robot, and start the channel in its process (the rig calls it)."""
        with self._cv:
            self.robot = robot
            if self._attached:
                return
        self.call("attach", robot.arm, robot.head_config_path, np.array(robot.base))
        with self._cv:
            self._attached = True

    @property
    def state_age_s(self) -> float:
        """[s] how long ago the newest state came."""
        with self._cv:
            age, told = self._age
            return age + (time.monotonic() - told)

    @property
    def time_s(self) -> float:
        """[s] the link's clock: the time since the channel started."""
        with self._cv:
            t, told = self._time
            return t + (time.monotonic() - told)

    def stream(self, command: str, rows: np.ndarray, q0: np.ndarray, duration: float) -> None:
        """Stream a sampled rig motion from the channel's process; wait for its end."""
        with self._cv:
            self._check(command)
            if self.generator is not None and not self.generator.closed:
                raise ControllerRefused(command, "an rccl.Manipulator drives the arm")
        self.call("stream", command, np.asarray(rows, float), np.asarray(q0, float),
                   float(duration))  # fmt: skip

    def delay(self, seconds: float, samples: int = 1) -> None:
        """Make the channel late for the next ``samples`` samples by ``seconds`` [s] each."""
        self.call("delay", float(seconds), int(samples))

    def drive(self, source: Any) -> None:
        """Refused: the generator of a process link is a Manipulator (its process runs it).

        Raises:
            BadInput: always.
        """
        raise BadInput("a ProcessLink's generator is an rccl.Manipulator(rig) on it")

    def observe(self, fn: Any) -> None:
        """Refused: the samples are in the channel's process.

        Raises:
            BadInput: always.
        """
        raise BadInput("a ProcessLink's samples are in its process; read its stats and log")

    def _end_process(self) -> None:
        try:
            self._proc.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait(timeout=10.0)
        self._conn.close()

    def close(self) -> None:
        """RELEASE the arm, end the channel's process, close the pipe; idempotent."""
        if self._closed:
            return
        if self._ended is None:
            try:
                self.call("close")
            except ControllerLost:
                pass
        with self._cv:
            self._closed = True
            self._cv.notify_all()
        self._end_process()
        self._receiver.join(timeout=10.0)


class ProcessManipulator(Manipulator):
    """A :class:`~puma_head.rccl.Manipulator` whose generator runs in a ProcessLink's process.

    ``rccl.Manipulator(rig)`` on a rig whose controller is a :class:`ProcessLink` makes one;
    its members and their meaning (times [s], transforms [mm]) are the Manipulator's.
    """

    def __init__(self, rig: Rig, *, period_s: float | None = None) -> None:
        link = rig.controller
        assert isinstance(link, ProcessLink)
        if period_s is not None and abs(float(period_s) - link.period_s) > 1e-12:
            raise BadInput(f"the link samples every {link.period_s} s; a period is chosen when "
                           "the link is opened")  # fmt: skip
        if not rig.trusted:
            raise ControllerOutOfSync("the rig does not know where the arm is: Rig.sync() first")
        if link.generator is not None and not link.generator.closed:
            raise ControllerRefused("drive", "another generator drives the arm")
        self.rig, self.robot = rig, rig.robot
        self.link: ProcessLink = link
        self.period_s = link.period_s
        self.stats = ManipulatorStats(link)
        self._lock = threading.Lock()
        self._requests: dict[int, Request] = {}
        self._ids = itertools.count(1)
        self._listened: set[str] = set()
        self._q_prev = link.q_command
        self._t = (0.0, None)  # (the manipulator's clock, its t0 on the link's clock)
        self.error: BaseException | None = None
        self._closed = False
        self._queue: deque[Request] = deque()
        link.call("manipulator")
        link.generator = self

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has handed the arm back."""
        return self._closed

    def take(self, snap: dict[str, Any]) -> None:
        """A sample's news from the channel's process (the link's receiver calls it)."""
        self.stats.samples, self.stats.overruns = snap["samples"], snap["overruns"]
        self._t = (snap["t"], snap["t0_s"])
        self._q_prev = self.link.q_command
        if snap["error"] is not None:
            self.error = snap["error"]
        for rid, (status, started, duration, ended, error, config) in snap["requests"].items():
            req = self._requests.get(rid)
            if req is None:
                continue
            req.status, req.started_s, req.duration_s = status, started, duration
            req.config = config
            if status in ("done", "failed", "stopped"):
                req.finish(status, ended, error)

    def move(self, position: Position, *, mode: str = "joint", tseg_s: float | None = None,
             velocity: Any = None, ta_s: float = DEFAULT_TRANSITION_S,
             config: str | None = None) -> Request:  # fmt: skip
        """Queue a motion to ``position`` in the channel's process (as :meth:`Manipulator.move`).

        Raises:
            BadInput: as :meth:`Manipulator.move`'s, and a ``func`` term that does not pickle
                (it must run in the channel's process), named.
        """
        ta = DEFAULT_TRANSITION_S if ta_s is None else ta_s
        req = self._request(position, mode, tseg_s, velocity, ta, config)
        for term in position.terms:
            if term.kind == "func":
                try:
                    pickle.dumps(term)
                except Exception as exc:
                    raise BadInput(
                        f"the func term {term.name!r} runs in the channel's process, so its "
                        f"function must pickle (a module-level function): {exc}"
                    ) from None
        data = pickle.dumps(position)
        rid = next(self._ids)
        self._requests[rid] = req
        kw = {"mode": mode, "tseg_s": tseg_s, "velocity": req.velocity, "ta_s": ta,
              "config": config}  # fmt: skip
        self.link.call("move", rid, data, kw)
        for term in position.terms:
            if term.kind in ("varb", "hold") and term.key not in self._listened:
                self._listened.add(term.key)
                term.listen(self._forward)
        return req

    def _forward(self, term: Term, T: np.ndarray) -> None:
        if not self._closed:
            self.link.call("set", term.key, T)

    def stop(self) -> None:
        """Stop: every request dropped (``"stopped"``); the arm decelerates and holds."""
        self.link.call("stop")
        t = self.t
        for req in self._requests.values():
            req.finish("stopped", t)

    @property
    def t(self) -> float:
        """[s] the manipulator's clock (in the channel's process)."""
        return self._t[0]

    @property
    def t0_s(self) -> float | None:
        """[s] when its clock reads 0, on the link's clock; None before its first sample."""
        return self._t[1]

    def close(self) -> None:
        """Stop, hand the arm back once it has settled, and sync the rig."""
        if self._closed:
            return
        try:
            self.link.call("close_manipulator")
        finally:
            self._closed = True
        self.rig.sync()


ProcessLink.manipulator_class = ProcessManipulator


# ---------------------------------------------------------------------------- the channel's side
class _Channel:
    """The channel's process: a Link on the wall clock, its rig and manipulator, the pipe."""

    def __init__(self, conn: Connection, link: Link) -> None:
        self.conn, self.link = conn, link
        self.send_lock = threading.Lock()
        self.rig: Rig | None = None
        self.manip: Manipulator | None = None
        self.terms: dict[str, Term] = {}
        self.requests: dict[int, Request] = {}
        self.told: dict[int, str] = {}
        self.log_total = link.log.total
        self.lat_total = link.stats.lateness_s.total
        self.wake = threading.Event()
        self.idle = threading.Event()  # the newest news has gone
        link.observe(self.sampled)
        self.publisher = threading.Thread(target=self.publish, name="rccl-publish", daemon=True)
        self.publisher.start()

    def send(self, msg: tuple[Any, ...]) -> None:
        with self.send_lock:
            self.conn.send(msg)

    def sampled(self) -> None:
        """After each sample, in the channel's thread: wake the publisher, nothing more."""
        self.wake.set()

    def news(self) -> dict[str, Any]:
        """What the user's side must hear since the last news (the publisher's thread)."""
        link = self.link
        st = link.stats
        n_log = link.log.total - self.log_total
        n_lat = st.lateness_s.total - self.lat_total
        self.log_total, self.lat_total = link.log.total, st.lateness_s.total
        snap: dict[str, Any] = {
            "state": link.state,
            "q": (link.q_arm, link.q_arm - link.qd_arm * link.period_s, link.q_command),
            "age": link.state_age_s, "time": link.time_s,
            "counts": (st.sent, st.late, st.replies, st.missed, st.corrupt, st.skipped),
            "lateness": list(st.lateness_s[-n_lat:]) if n_lat > 0 else [],
            "log": list(link.log[-n_log:]) if n_log > 0 else [],
            "lost": link.lost, "failure": link.failure(), "manipulator": None,
        }  # fmt: skip
        m = self.manip
        if m is not None:
            changed = {}
            for rid, req in list(self.requests.items()):
                if self.told.get(rid) != req.status:
                    self.told[rid] = req.status
                    err = None if req.error is None else _safe(req.error, "move")
                    changed[rid] = (req.status, req.started_s, req.duration_s, req.ended_s,
                                    err, req.config)  # fmt: skip
            snap["manipulator"] = {
                "samples": m.stats.samples, "overruns": m.stats.overruns, "t": m.t,
                "t0_s": m.t0_s, "requests": changed,
                "error": None if m.error is None else _safe(m.error, "move"),
            }  # fmt: skip
        return snap

    def publish(self) -> None:
        """Send the news, in a thread of its own, at most every :data:`PUBLISH_S`.

        The channel's thread only wakes it; a slow reader on the user's side holds up this
        thread, never the channel.
        """
        while True:
            self.wake.wait(1.0)
            self.wake.clear()
            self.idle.clear()
            try:
                self.send(("sample", self.news()))
            except (OSError, ValueError):
                return
            self.idle.set()
            time.sleep(PUBLISH_S)

    # -- the user's calls
    def op_attach(self, arm: str, head_config: str, base: np.ndarray) -> None:
        robot = Robot(arm, head_config=head_config)
        robot.set_base(base)
        self.rig = Rig(robot=robot, controller=self.link)

    def op_stream(self, command: str, rows: np.ndarray, q0: np.ndarray, duration: float) -> None:
        self.link.stream(command, rows, q0, duration)

    def op_delay(self, seconds: float, samples: int) -> None:
        self.link.delay(seconds, samples)

    def op_manipulator(self) -> None:
        assert self.rig is not None
        self.manip = Manipulator(self.rig)
        self.requests, self.told = {}, {}

    def _canonical(self, term: Term) -> Term:
        return term if term.kind == "t6" else self.terms.setdefault(term.key, term)

    def op_move(self, rid: int, data: bytes, kw: dict[str, Any]) -> None:
        assert self.manip is not None
        position: Position = pickle.loads(data)
        position.lhs = [self._canonical(t) for t in position.lhs]
        position.rhs = [self._canonical(t) for t in position.rhs]
        self.requests[rid] = self.manip.move(position, **kw)

    def op_set(self, key: str, T: np.ndarray) -> None:
        term = self.terms.get(key)
        if term is not None:
            term.set(T)

    def op_stop(self) -> None:
        if self.manip is not None:
            self.manip.stop()

    def op_close_manipulator(self) -> None:
        if self.manip is not None:
            self.manip.close()
            self.wake.set()  # its last news goes before the answer
            self.idle.clear()
            self.idle.wait(1.0)

    def serve(self) -> None:
        while True:
            try:
                msg = self.conn.recv()
            except (EOFError, OSError):
                break  # the user's process is gone: release the arm
            _, cid, op, args = msg
            if op == "close":
                self.link.close()
                self.send(("reply", cid, True, None))
                break
            try:
                value, ok = getattr(self, f"op_{op}")(*args), True
            except BaseException as exc:  # the user's, as it was raised here
                value, ok = _safe(exc, op), False
            self.send(("reply", cid, ok, value))
        self.link.close()


def main() -> None:
    """The channel's process, which ``ProcessLink`` starts: the link, then the pipe (no units)."""
    conn = Connection(int(os.environ[_FD_ENV]))
    try:
        _, cfg = conn.recv()
    except (EOFError, OSError):
        return
    try:
        multiprocessing.spawn.prepare(cfg["prepare"])
        for name in cfg["preload"]:
            importlib.import_module(name)
    except BaseException as exc:
        conn.send(("failed", BadInput(f"the channel's process could not import: {exc}")))
        return
    refused = take_realtime(cfg["priority"]) if cfg["priority"] else []
    try:
        link = Link(cfg["address"], feedback=cfg["feedback"], timeout_s=cfg["timeout_s"],
                    period_s=cfg["period_s"])  # fmt: skip
    except BaseException as exc:
        conn.send(("failed", _safe(exc, "HELLO")))
        return
    if cfg["priority"] and not refused:  # the channel's thread keeps the priority; the rest
        lower = max(1, int(cfg["priority"]) - BELOW_CHANNEL)  # (started from here) run below
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(lower))
    # "ready" goes before the first sample's news (the channel has run since HELLO)
    conn.send(("ready", link.state, refused, (link.feedback, link.period_s, link.timeout_s)))
    _Channel(conn, link).serve()
