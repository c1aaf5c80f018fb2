"""What carries the real-time channel's packets: a UDP port, or memory on a virtual clock.

Both have the same two members that :class:`~puma_head.rccl.Link` uses:

- ``send(data)``: one packet to the arm;
- ``recv(until)``: the arm's next packet, waiting at most until ``until`` [s] on the link's
  clock; None if none came by then.

:class:`UdpLine` is a connected UDP socket on the wall clock. :class:`MemoryLine` hands each
packet to a virtual-clock :class:`~puma_head.rccl.ServoEmulator` and takes its answers from
the emulator's outbox; waiting moves the virtual clock, so an arm that does not answer (a
dropped setpoint, a hang-up) costs the wait in virtual time and nothing on the wall clock.
"""

from __future__ import annotations

import socket
import time
from typing import Protocol

from ..clock import VirtualClock, WallClock
from .servo import ServoEmulator

__all__ = ["MemoryLine", "Transport", "UdpLine"]


class Transport(Protocol):
    """A packet line to the arm: packets of bytes, waits until a time [s] on its clock."""

    def send(self, data: bytes) -> None:
        """Send one packet (raises OSError if the line failed)."""
        ...

    def recv(self, until: float) -> bytes | None:
        """The next packet, or None if none came by ``until`` [s] on the link's clock."""
        ...

    def close(self) -> None:
        """Close the line."""
        ...


class UdpLine:
    """A UDP socket connected to ``(host, port)``, on the wall clock ``clock`` (times [s])."""

    def __init__(self, host: str, port: int, clock: WallClock) -> None:
        self.clock = clock
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.connect((host, port))
        except OSError:
            self._sock.close()
            raise

    def send(self, data: bytes) -> None:
        """Send one datagram."""
        self._sock.send(data)

    def recv(self, until: float) -> bytes | None:
        """The next datagram, or None by ``until`` [s] (an ICMP refusal waits it out too)."""
        left = until - self.clock.now()
        if left <= 0.0:
            return None
        self._sock.settimeout(left)
        try:
            return self._sock.recv(4096)
        except TimeoutError:
            return None
        except OSError:  # ICMP port unreachable: nobody listens; as good as no reply
            time.sleep(max(0.0, until - self.clock.now()))
            return None

    def close(self) -> None:
        """Close the socket."""
        self._sock.close()


class MemoryLine:
    """The channel in memory, to a virtual-clock :class:`~puma_head.rccl.ServoEmulator` [s]."""

    def __init__(self, emu: ServoEmulator) -> None:
        assert isinstance(emu.clock, VirtualClock)
        self.emu = emu
        self.clock: VirtualClock = emu.clock

    def send(self, data: bytes) -> None:
        """The emulator takes the packet now, on the shared virtual clock."""
        self.emu.receive(data)

    def recv(self, until: float) -> bytes | None:
        """The emulator's oldest answer; if none, the clock moves to ``until`` [s] for one."""
        data = self.emu.reply()
        if data is None:
            self.clock.sleep_until(until)
            data = self.emu.reply()
        return data

    def close(self) -> None:
        """Nothing to close: the emulator stays the caller's."""
