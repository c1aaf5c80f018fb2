"""Clocks for code that runs against time: the wall clock for the arm, a virtual one for tests.

A setpoint stream (``puma_head.rccl``), a serial line (``puma_head.val.console``) and a
servo take their clock as a parameter, with two members: ``now()`` [s] and
``sleep_until(t)`` [s]. :class:`WallClock` is the machine's monotonic clock; it sleeps to a
little before ``t`` and waits the rest out awake, so that a busy machine's wake-up delay is
spent before the deadline, not after it. :class:`VirtualClock` never sleeps: time moves only
when its owner says so, in lockstep, so that a run is the same at any load (Gazebo's
simulated time and ros2_control's mock hardware are the field's models).

Code that simulates something on a virtual clock (an emulated arm, a line at its baud rate)
watches it (:meth:`VirtualClock.watch`): each watcher is called with the new time whenever the
clock moves, and does what the world did up to then.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os
import time
from collections.abc import Callable
from typing import Protocol

from .exceptions import BadInput

__all__ = [
    "EARLY_S",
    "REALTIME_PRIORITY",
    "Clock",
    "VirtualClock",
    "WallClock",
    "make_clock",
    "take_realtime",
]

#: [s] how long before a deadline :class:`WallClock` stops sleeping and waits awake.
EARLY_S = 0.002
#: The SCHED_FIFO priority a real-time process takes (1-99; ros2_control's default is 50,
#: a PREEMPT_RT kernel's interrupt threads run at 50: ours is above them).
REALTIME_PRIORITY = 80
_MCL_CURRENT, _MCL_FUTURE = 1, 2


class Clock(Protocol):
    """What code that runs against time needs of its clock: its time [s], and a wait."""

    virtual: bool
    early_s: float  # [s] how long before a deadline it stops sleeping (0 on a virtual clock)

    def now(self) -> float:
        """[s] the clock's time."""
        ...

    def sleep_until(self, t: float) -> None:
        """Let time pass until ``t`` [s] (on a virtual clock: at once)."""
        ...


class WallClock:
    """The machine's monotonic clock [s], from when the clock was made.

    Args:
        early_s: [s] how long before a deadline :meth:`sleep_until` stops sleeping and waits
            awake (0: it only sleeps).
    """

    virtual = False

    def __init__(self, early_s: float = EARLY_S) -> None:
        self.early_s = float(early_s)
        self._t0 = time.monotonic()

    def now(self) -> float:
        """[s] since the clock was made."""
        return time.monotonic() - self._t0

    def sleep_until(self, t: float) -> None:
        """Sleep until ``early_s`` before ``t`` [s], then wait the rest out awake."""
        pause = t - self.early_s - self.now()
        if pause > 0.0:
            time.sleep(pause)
        while self.now() < t:
            pass

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds`` [s]."""
        self.sleep_until(self.now() + seconds)


class VirtualClock:
    """A clock [s] that moves only when told to: no thread, no sleep, the same at any load.

    It starts at 0. :meth:`sleep_until` moves it (never back) and calls each watcher with the
    new time, in the order they were added.
    """

    virtual = True
    early_s = 0.0  # it never sleeps

    def __init__(self) -> None:
        self._t = 0.0
        self._watchers: list[Callable[[float], None]] = []

    def now(self) -> float:
        """[s] the clock's time."""
        return self._t

    def watch(self, fn: Callable[[float], None]) -> None:
        """Call ``fn(t [s])`` each time the clock moves, with the time it moved to."""
        self._watchers.append(fn)

    def sleep_until(self, t: float) -> None:
        """Move the clock to ``t`` [s] at once (if it is later), and tell the watchers.

        Raises:
            BadInput: ``t`` is not a finite time.
        """
        if not math.isfinite(t):
            raise BadInput(f"a virtual clock moves to a finite time [s], got {t!r}")
        if t > self._t:
            self._t = float(t)
            for fn in self._watchers:
                fn(self._t)

    def sleep(self, seconds: float) -> None:
        """Move the clock ``seconds`` [s] on."""
        self.sleep_until(self._t + seconds)


def make_clock(clock: str) -> WallClock | VirtualClock:
    """A new clock by name: ``"wall"`` or ``"virtual"`` (its times in [s]).

    Raises:
        BadInput: another name.
    """
    if clock == "wall":
        return WallClock()
    if clock == "virtual":
        return VirtualClock()
    raise BadInput(f"clock is 'wall' or 'virtual', got {clock!r}")


def take_realtime(priority: int = REALTIME_PRIORITY) -> list[str]:
    """Real-time scheduling for this process, where the OS allows it.

    SCHED_FIFO at ``priority`` (1-99, no units) for the calling thread and the threads it
    starts after, and every page of the process locked in memory (``mlockall``), as ros2_control's
    controller manager takes them. Returns what was refused, one line each (empty: both
    taken); nothing is raised, since a process runs, only less punctually, without them.
    """
    refused = []
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (OSError, AttributeError, ValueError) as exc:
        refused.append(f"SCHED_FIFO at priority {priority} refused ({exc})")
    name = ctypes.util.find_library("c")
    libc = ctypes.CDLL(name, use_errno=True) if name else None
    if libc is None or libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) != 0:
        err = ctypes.get_errno() if libc is not None else 0
        refused.append(
            f"locking memory (mlockall) refused ({os.strerror(err) if err else 'no libc'})"
        )
    return refused
