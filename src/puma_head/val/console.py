"""The console mode of TR 259 §15: a real VAL controller on its terminal line, and its emulator.

:class:`ValConsole` is a :class:`~puma_head.rig.Controller` that speaks VAL over a serial line
through pyserial (``serial_for_url``: a device such as ``/dev/ttyUSB0``, a pty, or
``socket://127.0.0.1:PORT``). A rig motion is one VAL motion to its end, which VAL interpolates
at the rig's SPEED: ``DO MOVE #PPOINT(j1, ..., j6)`` for a joint motion, ``DO MOVES
#PPOINT(...)`` for a straight one, the joints in degrees to 3 decimals. SPEED is sent when it
changes, TOOL as ``TOOL TRANS(...)``. Each command waits for VAL's prompt (``.``); its echo is
checked, and a reply between asterisks (``*JOINT 3 LIMIT STOP*``) is a refusal. After every
motion the console reads WHERE and compares it with what it sent.

The wire, as the emulator speaks it and the console expects it (VAL's terminal habits; a
first session on a real controller must check each, see ``docs/quickstart/val.md``):

- the client sends a line and CR; the controller echoes what it receives, then CR LF;
- the reply, each line ending CR LF; then the prompt ``.``, with nothing after it (the client
  takes CR LF ``.`` followed by a quiet 50 ms read as the prompt: a reply's ``650.00`` may
  arrive as ``650.`` and ``00``);
- WHERE's reply is :func:`~puma_head.val.format_where`'s table.

:class:`Emulator` is that controller as a program: a pty (or a TCP port on 127.0.0.1) answered by
:class:`~puma_head.val.Monitor` on a simulated rig, with the faults a real line has, each
seeded or counted so that a test of it cannot fail at random. The head has no VAL:
:class:`HeadLink` is its own line, with a protocol of ours.
"""

from __future__ import annotations

import math
import re
from typing import Any, Protocol

import numpy as np

from .. import motion
from ..clock import VirtualClock, WallClock
from ..exceptions import (
    BadInput,
    ControllerLost,
    ControllerOutOfSync,
    ControllerRefused,
    MissingExtra,
)
from ..records import NULLTOOL, JntAng, Loc
from ..rig import Hand

__all__ = [
    "MOTION_COMMANDS",
    "READ_S",
    "WHERE_TOL_DEG",
    "HeadLink",
    "ValConsole",
    "VirtualLine",
    "parse_where",
    "path_rows",
]

#: The monitor lines that move the arm: the emulator counts them for its faults.
MOTION_COMMANDS = ("DO MOVE", "DO MOVES", "DO APPRO", "DO DEPART", "DO DRIVE", "DO DRAW",
                   "DO READY", "DO NEST", "DO ALIGN")  # fmt: skip
#: [deg] WHERE prints joints to 0.001 deg: a joint further than this from what was sent is out
#: of sync (half the last digit, and the float to text of the command).
WHERE_TOL_DEG = 0.0015
#: [s] How long CALIB (every joint to its index pulse) or ABORT (the motion's end) may take.
CALIB_WAIT_S = 120.0
#: What ends VAL's reply: CR LF and the prompt.
PROMPT = b"\r\n."


def _serial() -> Any:
    try:
        import serial
    except ImportError:  # pragma: no cover - pyserial is a core dependency
        raise MissingExtra("the console", "serial", "console") from None
    return serial


def parse_where(text: str) -> tuple[Loc, JntAng, float | None]:
    """Read WHERE's table: the TOOL Loc [mm, deg], the joints [deg] and the hand [mm] or None.

    Raises:
        BadInput: not a WHERE table (its two headers and their rows of numbers).
    """
    lines = [ln.strip() for ln in text.replace("\r", "").split("\n") if ln.strip()]
    try:
        i = next(k for k, ln in enumerate(lines) if ln.split()[:2] == ["X", "Y"])
        j = next(k for k, ln in enumerate(lines) if ln.split()[:2] == ["JT1", "JT2"])
        top, joints = lines[i + 1].split(), lines[j + 1].split()
        loc = Loc(*(float(v) for v in top[:6]))
        hand = None if len(top) < 7 or top[6] == "-" else float(top[6])
        q = JntAng(*(float(v) for v in joints[:6]))
    except (StopIteration, IndexError, ValueError, TypeError):
        raise BadInput(f"not a WHERE table: {text!r}") from None
    if len(joints) != 6 or not all(math.isfinite(v) for v in (*loc, *q)):
        raise BadInput(f"not a WHERE table: {text!r}")
    return loc, q, hand


def path_rows(q: np.ndarray, tol_deg: float) -> list[int]:
    """The rows of a joint path (M, 6) [rad] that VAL's joint moves must pass, in order.

    One row (the end) when the path is the joint line between its ends, as every joint
    motion of :mod:`puma_head.motion` is; else the fewest rows, chosen greedily, such that
    between two of them the joint line strays at most ``tol_deg`` [deg] from the path's
    samples. VAL stops at each row: the arm goes exactly through them, and between them within
    ``tol_deg`` of the path.
    """
    tol = math.radians(tol_deg)
    if not tol > 0:
        raise BadInput(f"tol_deg is positive [deg], got {tol_deg!r}")
    m = len(q) - 1
    if m <= 0 or _strays(q, 0, m) <= 1e-9:  # a motion's own joint line, however it is timed
        return [max(m, 0)]
    rows, i = [], 0
    while i < m:
        j = i + 1
        while j < m and _strays(q, i, j + 1) <= tol:
            j += 1
        rows.append(j)
        i = j
    return rows


def _strays(q: np.ndarray, a: int, b: int) -> float:
    """[rad] How far the samples between rows a and b of q stray from the joint line a-b."""
    chord = q[b] - q[a]
    seg = q[a : b + 1] - q[a]
    along = np.clip(seg @ chord / max(float(chord @ chord), 1e-300), 0.0, 1.0)
    return float(np.abs(seg - along[:, None] * chord).max())


def _ppoint(q: np.ndarray) -> str:
    """``#PPOINT(j1, ..., j6)`` of joints q (6,) [rad], each to 3 decimals [deg]."""
    return "#PPOINT(" + ", ".join(f"{round(v, 3) + 0.0:.3f}" for v in np.degrees(q)) + ")"


#: [s] how long one read waits for a byte: a read that brings nothing is a quiet line.
READ_S = 0.05


class VirtualLine(Protocol):
    """A VAL controller's terminal in memory, on a virtual clock [s] (a virtual Emulator)."""

    clock: VirtualClock

    def write(self, data: bytes) -> None:
        """Take the client's bytes now (OSError once the line has hung up)."""
        ...

    def read(self, n: int) -> bytes:
        """Up to ``n`` bytes that have arrived by now (OSError once hung up and empty)."""
        ...

    def waiting(self) -> int:
        """How many bytes have arrived by now."""
        ...

    def next_arrival(self) -> float | None:
        """[s] when the next byte not yet read arrives, or None."""
        ...


class _MemoryPort:
    """What ``_Line`` reads and writes on a virtual line: pyserial's few members, in memory.

    A read waits (on the virtual clock) up to :data:`READ_S` for a byte, as pyserial's does on
    the wall clock.
    """

    def __init__(self, line: VirtualLine) -> None:
        self.line = line
        self.clock = line.clock

    @property
    def in_waiting(self) -> int:
        return self.line.waiting()

    def write(self, data: bytes) -> None:
        self.line.write(data)

    def read(self, n: int) -> bytes:
        got = self.line.read(n)
        if got:
            return got
        until = self.clock.now() + READ_S
        nxt = self.line.next_arrival()
        self.clock.sleep_until(until if nxt is None else min(until, nxt))
        return self.line.read(n)

    def close(self) -> None:
        pass


class _Line:
    """One VAL terminal line: send a command, read to the prompt, check the echo.

    ``port`` is a pyserial URL (the wall clock), or a :class:`VirtualLine` (its clock).
    """

    def __init__(self, port: str | VirtualLine, baudrate: int, timeout: float) -> None:
        if not (isinstance(timeout, (int, float)) and timeout > 0):
            raise BadInput(f"timeout is positive [s], got {timeout!r}")
        self.timeout = float(timeout)
        self.port: Any
        self.clock: WallClock | VirtualClock
        if not isinstance(port, str):
            self.port, self.clock = _MemoryPort(port), port.clock
            self.errors: tuple[type[BaseException], ...] = (OSError,)
            self.name = "memory"
            return
        serial = _serial()
        self.clock = WallClock(early_s=0.0)
        self.errors = (serial.SerialException, OSError)
        try:
            self.port = serial.serial_for_url(port, baudrate=baudrate, timeout=READ_S)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise ControllerLost("", f"cannot open {port}: {exc}") from None
        self.name = port

    def close(self) -> None:
        self.port.close()

    def greet(self) -> None:
        """An empty line, and everything read back until the line is quiet at a prompt.

        A banner sent before the port was opened may or may not be there (opening may flush
        it); either way the next command then starts on a clean line.
        """
        try:
            self.port.write(b"\r")
        except self.errors as exc:
            raise ControllerLost("", f"the line went down: {exc}") from None
        data, quiet_since = b"", self.clock.now()
        deadline = quiet_since + self.timeout
        while True:
            try:
                chunk = self.port.read(self.port.in_waiting or 1)
            except self.errors as exc:
                raise ControllerLost("", f"the line went down: {exc}") from None
            now = self.clock.now()
            if chunk:
                data, quiet_since = data + chunk, now
            elif data.endswith(b".") and now - quiet_since > 0.2:
                return
            if now > deadline:
                raise ControllerLost("", f"no VAL prompt within {self.timeout:g} s ({data!r})")

    def read_until(self, command: str, wait_s: float, end: bytes, what: str) -> bytes:
        """Bytes up to ``end`` and then a quiet read, within ``wait_s`` [s] (or lost)."""
        data = b""
        deadline = self.clock.now() + wait_s
        while True:
            if self.clock.now() > deadline:
                raise ControllerLost(command, f"no {what} within {wait_s:.3g} s (got {data!r})")
            try:
                chunk = self.port.read(self.port.in_waiting or 1)
            except self.errors as exc:
                raise ControllerLost(command, f"the line went down: {exc}") from None
            if data.endswith(end) and not chunk:
                return data  # the end, and then nothing: the line is ours again
            data += chunk

    def read_prompt(self, command: str, wait_s: float) -> bytes:
        """Bytes up to and including the first prompt, within ``wait_s`` [s] (or lost)."""
        return self.read_until(command, wait_s, PROMPT, "prompt")

    def command(self, line: str, wait_s: float = 0.0) -> str:
        """Send one line; return the reply (without echo and prompt), after checking the echo.

        Raises:
            ControllerRefused: a reply between asterisks (VAL's error messages).
            ControllerLost: no prompt within the timeout plus ``wait_s`` [s], the line down, a
                garbled echo.
        """
        try:
            self.port.write(line.encode("ascii") + b"\r")
        except self.errors as exc:
            raise ControllerLost(line, f"cannot write: {exc}") from None
        data = self.read_prompt(line, self.timeout + wait_s)
        echo = line.encode("ascii") + b"\r\n"
        if not data.startswith(echo):
            raise ControllerLost(line, f"the echo came back as {data[: len(echo) + 20]!r}")
        body = data[len(echo) : -1]
        try:
            reply = body.decode("ascii").replace("\r\n", "\n").strip("\n")
        except UnicodeDecodeError:
            raise ControllerLost(line, f"a reply that is not text: {body!r}") from None
        if body and not body.endswith(b"\r\n"):
            raise ControllerLost(line, f"a reply cut short: {body!r}")
        errors = [ln for ln in reply.splitlines() if re.fullmatch(r"\*[^*]+\*.*", ln.strip())]
        if errors:
            raise ControllerRefused(line, errors[0].strip())
        return reply


class HeadLink:
    """The head's controller link: a serial line, or none (then moves are only recorded).

    The lab's head was driven by its own motor controller, not by VAL (TR 259 §15's
    ``Head_Move``); its protocol is not in the report. Ours: the client sends ``HEAD alt azl
    azr`` [deg, 3 decimals] and CR, and the head answers ``OK`` and CR LF, or ``*MESSAGE*``.

    Args:
        port: a pyserial URL, or None for no line.
        baudrate: the line's speed [bit/s].
        timeout: [s] how long to wait for the answer.

    Attributes:
        log: every head move sent, (3,) [rad], in order.
    """

    def __init__(
        self, port: str | None = None, *, baudrate: int = 9600, timeout: float = 2.0
    ) -> None:
        self.log: list[np.ndarray] = []
        self._line = None if port is None else _Line(port, baudrate, timeout)

    def move(self, head: np.ndarray) -> None:
        """Move the head to (phi, theta_L, theta_R) (3,) [rad], or raise as the console does."""
        if self._line is not None:
            deg = ", ".join(f"{round(v, 3) + 0.0:.3f}" for v in np.degrees(head))
            cmd = f"HEAD {deg}"
            self._line.port.write(cmd.encode("ascii") + b"\r")
            data = self._line.read_until(cmd, self._line.timeout, b"\r\n", "answer")
            answer = data.decode("ascii", "replace").strip()
            if answer != "OK":
                if answer.startswith("*"):
                    raise ControllerRefused(cmd, answer)
                raise ControllerLost(cmd, f"an answer that is not OK: {answer!r}")
        self.log.append(np.array(head, dtype=float))

    def close(self) -> None:
        """Close the line, if there is one (no units)."""
        if self._line is not None:
            self._line.close()


class ValConsole:
    """A :class:`~puma_head.rig.Controller` that drives a VAL controller over its terminal line.

    Args:
        port: a pyserial URL: a device (``/dev/ttyUSB0``), a pty, ``socket://host:port``; or
            an :class:`~puma_head.val.Emulator`: on a virtual clock the console speaks to it in
            memory and every wait, timeout and quiet read runs on that clock (nothing sleeps);
            on the wall clock, over its pty or port.
        baudrate: [bit/s] the line's speed (VAL's terminal: 9600).
        timeout: [s] how long to wait for VAL's prompt after a command, beyond the motion's own
            time at its SPEED.
        head: the head's :class:`HeadLink` (default: none, head moves recorded only).
        path_tol_deg: [deg] a joint path that is not one VAL motion (not the straight line in
            joint space between its ends) is sent as ``DO MOVE`` rows, each a motion from rest
            to rest, chosen so that the joint line between two rows strays at most this far
            from the path (:func:`path_rows`).

    Raises:
        ControllerLost: the port cannot be opened, or VAL does not answer.
    """

    mode = "console"

    def __init__(
        self,
        port: Any,
        *,
        baudrate: int = 9600,
        timeout: float = 5.0,
        head: HeadLink | None = None,
        path_tol_deg: float = 0.5,
    ) -> None:
        self.path_tol_deg = float(path_tol_deg)
        if not isinstance(port, str) and not port.clock.virtual:
            port = port.port  # a wall-clock Emulator: its pty or TCP URL
        self._line = _Line(port, baudrate, timeout)
        #: the console's clock (the emulator's, on a virtual line)
        self.clock = self._line.clock
        self.head = head if head is not None else HeadLink()
        self.sent: list[str] = []
        self._speed: float | None = None
        try:
            self._line.greet()
            #: WHERE as it stood on connecting: (Loc [mm, deg], JntAng [deg]); a Rig checks
            #: that its arm's kinematics give this Loc from these joints before it sends a move
            self.connected_where: tuple[Loc, JntAng] = self._where()
        except ControllerLost:
            self._line.close()
            raise

    def close(self) -> None:
        """Close the line (and the head's) (no units)."""
        self._line.close()
        self.head.close()

    def __enter__(self) -> ValConsole:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def command(self, line: str, wait_s: float = 0.0) -> str:
        """Send one monitor line and return VAL's reply; ``wait_s`` [s] of motion to wait for.

        Raises:
            ControllerRefused: VAL's error message.
            ControllerLost: the line or its reply lost.
        """
        self.sent.append(line)
        return self._line.command(line, wait_s)

    def abort(self) -> str:
        """VAL's ``ABORT``: a program the controller runs stops after its current motion.

        The monitor sends it when Ctrl-C aborts a program; VAL's prompt comes back when the
        arm is still. Returns VAL's reply (no units).
        """
        return self.command("ABORT", wait_s=CALIB_WAIT_S)

    def calibrate(self) -> str:
        """VAL's ``CALIB``, answered Y: the arm moves to find its encoders' index pulses.

        Afterwards the arm is not where the rig last sent it: the rig must ``sync()``
        (:class:`~puma_head.val.Monitor` does). VAL's question is answered as the emulator
        asks it (``ARE YOU SURE (Y/N)?``, then the prompt); a first session with a real
        controller must check that. Returns VAL's reply to the Y (no units).
        """
        self.command("CALIB")
        return self.command("Y", wait_s=CALIB_WAIT_S)

    def where(self) -> JntAng:
        """The joints WHERE reports [deg].

        Raises:
            ControllerLost: no WHERE table in the reply.
        """
        return self._where()[1]

    def _where(self) -> tuple[Loc, JntAng]:
        reply = self.command("WHERE")
        try:
            loc, joints, _ = parse_where(reply)
        except BadInput as exc:
            raise ControllerLost("WHERE", str(exc)) from None
        return loc, joints

    def set_speed(self, percent: float) -> None:
        """VAL's ``SPEED n`` [percent], sent only when it changes."""
        if self._speed is None or abs(percent - self._speed) > 1e-9:
            self.command(f"SPEED {percent:g}")
            self._speed = float(percent)

    def move_trajectory(self, traj: motion.Trajectory) -> None:
        """One VAL motion to the path's end, interpolated by VAL at the path's SPEED.

        ``DO MOVE`` for a joint path, ``DO MOVES`` for a straight one, the end's joints as a
        precision point. Then WHERE must agree with them to :data:`WHERE_TOL_DEG`.

        Raises:
            ControllerRefused: VAL refused it, and WHERE shows the arm did not move.
            ControllerOutOfSync: the arm is not where it was sent (WHERE disagrees, or a
                refusal came after the arm had moved, as after ``*ARM POWER OFF*``).
            ControllerLost: the line or its reply lost: the arm's state is unknown.
        """
        q1 = traj.q[-1]
        self.set_speed(traj.speed)
        verb = "MOVES" if traj.kind == "straight" else "MOVE"
        rows = [len(traj) - 1] if verb == "MOVES" else path_rows(traj.q, self.path_tol_deg)
        before = None
        try:
            for k in rows:  # one VAL motion, or rows of a path that is not one
                self.command(f"DO {verb} {_ppoint(traj.q[k])}", wait_s=2.0 * traj.duration)
        except ControllerRefused as refused:
            before = refused
        got = np.array(self.where(), dtype=float)
        sent_deg = np.round(np.degrees(q1), 3)
        start_deg = np.round(np.degrees(traj.q[0]), 3)
        if before is not None:
            if np.abs(got - start_deg).max() > WHERE_TOL_DEG:
                raise ControllerOutOfSync(
                    f"{before.message} after the arm had moved: WHERE reads {got.tolist()} deg, "
                    f"it started at {start_deg.tolist()}"
                ) from before
            raise before
        if np.abs(got - sent_deg).max() > WHERE_TOL_DEG:
            raise ControllerOutOfSync(
                f"WHERE reads {got.tolist()} deg after {verb} to {sent_deg.tolist()} deg "
                f"(off by {np.abs(got - sent_deg).max():.4f} deg)"
            )

    def move_joints(self, q: np.ndarray) -> None:
        """One joint move to q (6,) [rad] (a path's row, or an orbit's step)."""
        self.command(f"DO MOVE {_ppoint(q)}", wait_s=self._line.timeout)

    def move_head(self, head: np.ndarray) -> None:
        """The head, through its :class:`HeadLink`, (3,) [rad]."""
        self.head.move(head)

    def set_tool(self, tool: Loc) -> None:
        """VAL's TOOL [mm, deg], as ``TOOL TRANS(...)``."""
        self.command(f"TOOL {tool}" if tuple(tool) != tuple(NULLTOOL) else "TOOL")

    def set_hand(self, hand: Hand) -> None:
        """VAL's OPENI, CLOSEI or RELAX (with a servo hand's opening [mm])."""
        word = {"open": "OPENI", "closed": "CLOSEI", "relaxed": "RELAX"}[hand.state]
        arg = f" {hand.opening_mm:g}" if hand.opening_mm is not None and word != "RELAX" else ""
        self.command(f"DO {word}{arg}")
