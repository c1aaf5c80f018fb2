"""A VAL controller as a program: a pty (or a TCP port on 127.0.0.1) answered by the monitor.

:class:`Emulator` answers with :class:`~puma_head.val.monitor.Monitor` on a simulated rig,
speaking the wire that :class:`~puma_head.val.console.ValConsole` expects, with the faults a
real line has, each seeded or counted so that a test of it cannot fail at random.

On a virtual clock (``Emulator(clock="virtual")``) there is no pty, no port and no thread:
``ValConsole(emu)`` writes to it in memory, it answers at once, and each byte of its answer
is stamped with the virtual time it arrives at (the baud rate's ten bits a byte, a stall, a
motion's own duration), so that the console's waits and timeouts run on that clock.
"""

from __future__ import annotations

import os
import random
import re
import select
import socket
import threading
import time
import tty
from collections import deque

from .. import motion
from ..clock import VirtualClock, WallClock, make_clock
from ..exceptions import BadInput
from ..records import JntAng
from ..rig import Rig
from .console import MOTION_COMMANDS, PROMPT
from .files import format_where
from .monitor import Monitor

__all__ = ["Emulator"]


class Emulator:
    """A VAL controller's terminal as a program: a pty (or TCP port) answered by the monitor.

    A thread reads what the client sends, echoes it, runs each line through
    :class:`~puma_head.val.Monitor` on a simulated rig, and answers as VAL does (the module
    docstring has the wire). Faults, each deterministic:

    Args:
        arm: the emulated Puma's preset.
        realtime: a motion takes its real time [s] before the prompt comes back.
        baudrate: [bit/s] model the line's speed (10 bits a byte); None: as fast as it goes.
        refuse: {n: "*MESSAGE*"}: the n-th motion command (1-based, :data:`MOTION_COMMANDS`) is
            answered with that message and not run.
        drop_rate: the fraction of bytes sent back that are dropped (seeded).
        garble_rate: the fraction of bytes sent back that are replaced by others (seeded).
        seed: the seed of the drops and garbles.
        stall_s: [s] each motion command's reply is held back this long.
        hangup_after: the line hangs up during the n-th motion command.
        power_off_after: the n-th motion command stops half-way with ``*ARM POWER OFF*``.
        where_offset_deg: [deg] WHERE reports every joint this much off what the arm did.
        tcp_port: serve on 127.0.0.1:tcp_port (0: any free one) instead of a pty.
        clock: ``"wall"`` (a pty or a port, and a thread) or ``"virtual"`` (in memory, for
            ``ValConsole(emu)``; a motion then takes its duration in virtual time, whatever
            ``realtime`` says, and the baud rate, a stall and every wait are virtual too).
        inputs: the controller's input signals, on its monitor's session clock [s]
            (:class:`~puma_head.val.Monitor`'s ``inputs``).

    Attributes:
        port: the client's URL: the pty's device path, or ``socket://127.0.0.1:N``; None on
            the virtual clock.
        clock: its clock.
        received: every line the client sent, in order.
        rig: the emulated arm (a :class:`~puma_head.rig.Rig`).
    """

    def __init__(
        self,
        arm: str = "puma761",
        *,
        realtime: bool = False,
        baudrate: int | None = None,
        refuse: dict[int, str] | None = None,
        drop_rate: float = 0.0,
        garble_rate: float = 0.0,
        seed: int = 0,
        stall_s: float | None = None,
        hangup_after: int | None = None,
        power_off_after: int | None = None,
        where_offset_deg: float | None = None,
        tcp_port: int | None = None,
        clock: str = "wall",
        inputs: object = None,
    ) -> None:
        for name, rate in (("drop_rate", drop_rate), ("garble_rate", garble_rate)):
            if not 0.0 <= rate < 1.0:
                raise BadInput(f"{name} is a fraction in [0, 1), got {rate!r}")
        self.rig = Rig(arm)
        self.monitor = Monitor(self.rig, inputs=inputs)
        self.realtime, self.baudrate = realtime, baudrate
        self.refuse = dict(refuse or {})
        self.drop_rate, self.garble_rate = drop_rate, garble_rate
        self._rng = random.Random(seed)
        self.stall_s, self.hangup_after, self.power_off_after = (
            stall_s,
            hangup_after,
            power_off_after,
        )
        self.where_offset_deg = where_offset_deg
        self.received: list[str] = []
        self.motions = 0
        self.clock: WallClock | VirtualClock = make_clock(clock)
        self._stop = threading.Event()
        self._server: socket.socket | None = None
        self._conn: socket.socket | None = None
        self._master = self._slave = -1
        self._pending = b""
        # the virtual line: (arrival time [s], byte) of what the controller sent, and when the
        # controller is done with what it was told (its answers queue behind each other)
        self._outbox: deque[tuple[float, int]] = deque()
        self._busy_until = 0.0
        self._hung_up = False
        self.port: str | None = None
        if isinstance(self.clock, VirtualClock):
            if tcp_port is not None:
                raise BadInput("a virtual-clock emulator has no TCP port: give it to ValConsole")
            self._send(b"VAL EMULATOR (puma-head)" + PROMPT)
            return
        if tcp_port is None:
            self._master, self._slave = os.openpty()
            tty.setraw(self._slave)
            self.port = os.ttyname(self._slave)
        else:
            self._server = socket.create_server(("127.0.0.1", tcp_port))
            self._server.settimeout(0.05)
            self.port = f"socket://127.0.0.1:{self._server.getsockname()[1]}"
        self._thread = threading.Thread(target=self._serve, name="val-emulator", daemon=True)
        self._thread.start()

    # -- the line
    def _recv(self) -> bytes | None:
        """What the client sent, b"" if nothing yet, None if it went away."""
        if self._server is not None:
            if self._conn is None:
                try:
                    self._conn, _ = self._server.accept()
                except (TimeoutError, OSError):
                    return b""
                self._conn.settimeout(0.05)
                self._send(b"VAL EMULATOR (puma-head)" + PROMPT)
            try:
                data = self._conn.recv(4096)
            except TimeoutError:
                return b""
            except OSError:
                return None
            if not data:
                self._conn.close()
                self._conn = None
            return data
        ready, _, _ = select.select([self._master], [], [], 0.05)
        if not ready:
            return b""
        try:
            return os.read(self._master, 4096)
        except OSError:
            return None

    @property
    def virtual(self) -> bool:
        """Whether it runs in memory on a virtual clock."""
        return isinstance(self.clock, VirtualClock)

    def _pause(self, seconds: float) -> None:
        """The controller takes ``seconds`` [s] before it goes on (a stall, a motion)."""
        if self.virtual:
            self._busy_until = max(self._busy_until, self.clock.now()) + seconds
        else:
            time.sleep(seconds)

    def _send(self, data: bytes) -> None:
        out = bytearray()
        for b in data:  # the faults of a real line, seeded
            if self.drop_rate and self._rng.random() < self.drop_rate:
                continue
            if self.garble_rate and self._rng.random() < self.garble_rate:
                b = self._rng.randrange(32, 127)
            out.append(b)
        if self.virtual:
            t = max(self._busy_until, self.clock.now())
            per_byte = 10.0 / self.baudrate if self.baudrate else 0.0
            for b in out:
                t += per_byte
                self._outbox.append((t, b))
            self._busy_until = t
            return
        if self.baudrate:
            time.sleep(10.0 * len(out) / self.baudrate)
        try:
            if self._server is not None:
                if self._conn is not None:
                    self._conn.sendall(bytes(out))
            elif self._master >= 0:
                os.write(self._master, bytes(out))
        except OSError:
            pass

    def _hang_up(self) -> None:
        if self.virtual:
            self._hung_up = True
        elif self._server is not None and self._conn is not None:
            self._conn.close()
            self._conn = None
        elif self._master >= 0:
            os.close(self._master)
            self._master = -1

    def _serve(self) -> None:
        if self._server is None:
            self._send(b"VAL EMULATOR (puma-head)" + PROMPT)
        while not self._stop.is_set():
            if self._server is None and self._master < 0:
                return  # hung up
            data = self._recv()
            if data is None or not self._feed(data):
                return

    def _feed(self, data: bytes) -> bool:
        """Take what the client sent, byte by byte; False once the line has hung up."""
        for ch in data:
            c = bytes([ch])
            if c in (b"\r", b"\n"):
                if c == b"\n" and not self._pending:
                    continue  # the LF of a CR LF
                line = self._pending.decode("ascii", "replace")
                self._pending = b""
                self._send(b"\r\n")
                self._answer(line)
                if self._hung_up or (not self.virtual and self._server is None
                                     and self._master < 0):  # fmt: skip
                    return False
            else:
                self._pending += c
                self._send(c)  # VAL echoes as it receives
        return True

    # -- the virtual line, for ValConsole(emu)
    def write(self, data: bytes) -> None:
        """The client's bytes, in memory, now on the virtual clock (the answer is queued).

        Raises:
            BadInput: not a virtual-clock emulator, or closed.
            OSError: the line has hung up.
        """
        if not self.virtual or self._stop.is_set():
            raise BadInput("write() is the virtual line's: this emulator is not on one")
        if self._hung_up:
            raise OSError("the line has hung up")
        self._feed(data)

    def read(self, n: int) -> bytes:
        """Up to ``n`` bytes that have arrived by now on the virtual clock (b"" if none).

        Raises:
            OSError: nothing is left to read and the line has hung up.
        """
        now = self.clock.now()
        out = bytearray()
        while self._outbox and len(out) < n and self._outbox[0][0] <= now + 1e-12:
            out.append(self._outbox.popleft()[1])
        if not out and not self._outbox and self._hung_up:
            raise OSError("the line has hung up")
        return bytes(out)

    def waiting(self) -> int:
        """How many bytes have arrived by now on the virtual clock."""
        now = self.clock.now()
        return sum(1 for t, _ in self._outbox if t <= now + 1e-12)

    def next_arrival(self) -> float | None:
        """[s] when the next byte not yet read arrives, or None."""
        return self._outbox[0][0] if self._outbox else None

    def _answer(self, line: str) -> None:
        self.received.append(line)
        text = line.strip()
        upper = " ".join(text.upper().split())
        reply = ""
        if any(upper == m or upper.startswith(m + " ") for m in MOTION_COMMANDS):
            self.motions += 1
            n = self.motions
            if self.stall_s:
                self._pause(self.stall_s)
            if n == self.hangup_after:
                self._half_move(text)
                self._hang_up()
                return
            if n == self.power_off_after:
                self._half_move(text)
                reply = "*ARM POWER OFF*"
            elif n in self.refuse:
                reply = self.refuse[n]
            else:
                before = self.rig.history.total
                reply = self.monitor.execute(text)
                if (self.realtime or self.virtual) and self.rig.history.total > before:
                    self._pause(self.rig.history[-1].duration)
        elif upper == "WHERE" and self.where_offset_deg:
            # as if the arm stood that far off: VAL prints the Loc of the joints it prints
            q = JntAng(*(v + self.where_offset_deg for v in self.rig.jntang))
            loc = self.rig.robot.loc(q.radians)
            reply = format_where(loc, q, self.rig.hand.opening_mm)
        else:
            reply = self.monitor.execute(text)
        body = (reply.replace("\n", "\r\n") + "\r\n") if reply else ""
        self._send(body.encode("ascii", "replace") + b".")

    def _half_move(self, text: str) -> None:
        """The arm goes half the way of the motion it was sent, then stops (power, hang-up)."""
        m = re.search(r"#PPOINT\(([^)]*)\)", text)
        if m is None:
            return
        try:
            goal = JntAng(*(float(v) for v in m.group(1).split(",")))
            path = motion.move(self.rig.robot, self.rig.q, goal, speed=self.rig.speed)
            half = path.at([path.duration / 2])[0][0]
            self.rig.follow(motion.move(self.rig.robot, self.rig.q, half))
        except Exception:  # a motion that cannot go half-way does not go
            return

    # -- life
    def close(self) -> None:
        """Stop the thread and close the line (no units)."""
        self._stop.set()
        if self.virtual:
            return
        self._thread.join(timeout=5.0)
        for fd in (self._master, self._slave):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._master = self._slave = -1
        for s in (self._conn, self._server):
            if s is not None:
                s.close()

    def __enter__(self) -> Emulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
