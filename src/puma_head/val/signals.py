"""VAL's input signals and its reactions to them (REACT, REACTI), as the machine watches them.

:class:`Inputs` are the signals a run sees (a callable of time [s], or a schedule of
``(t [s], channel, on)`` events); :class:`Reaction` is one REACT or REACTI armed, with what it
has latched. The machine (:mod:`puma_head.val.machine`) watches them continuously and answers
a latched change at the next instruction boundary (``docs/val.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from ..exceptions import BadInput
from .grammar import INPUT_SAMPLE_S

__all__ = ["Inputs", "Reaction", "check_inputs", "sample_times"]


class Inputs:
    """The input signals: a callable of time [s], a schedule of events, or nothing."""

    def __init__(self, inputs: Any) -> None:
        self.fn: Callable[[float], Any] | None = None
        self.events: list[tuple[float, int, bool]] = []
        if inputs is None:
            return
        if callable(inputs):
            self.fn = inputs
            return
        try:
            ev = sorted((float(t), int(c), bool(on)) for t, c, on in inputs)
        except (TypeError, ValueError):
            raise BadInput(
                "inputs must be a callable of time [s] or (t [s], channel, on) events"
            ) from None
        if any(not math.isfinite(t) or c <= 0 for t, c, _ in ev):
            raise BadInput("input events need finite times and positive channel numbers")
        self.events = ev

    def state(self, chan: int, t: float) -> bool | None:
        """Whether ``chan`` is on at ``t`` [s]; None where no input defines it."""
        if self.fn is not None:
            got = self.fn(t)
            if isinstance(got, Mapping):
                v = got.get(chan)
                return None if v is None else bool(v)
            return chan in set(got)
        last = None
        for te, c, on in self.events:
            if te > t:
                break
            if c == chan:
                last = on
        return last

    def times(self, chan: int, t0: float, t1: float) -> list[float]:
        """The times in (t0, t1] [s] at which ``chan`` may change, in order."""
        if self.fn is not None:
            n = max(1, math.ceil((t1 - t0) / INPUT_SAMPLE_S - 1e-9))
            return [t0 + (t1 - t0) * (k + 1) / n for k in range(n)]
        return [t for t, c, _ in self.events if c == chan and t0 < t <= t1]


def check_inputs(inputs: Any) -> None:
    """Check input signals: a callable of time [s], ``(t [s], channel, on)`` events, or None.

    Raises:
        BadInput: anything else, or an event with a time that is not finite or a channel
            that is not positive.
    """
    Inputs(inputs)


@dataclass
class Reaction:
    """One REACT or REACTI armed: its channel (negative: off), program and what it latched.

    Times in [s] on the run's clock; no other units.
    """

    chan: int
    program: str
    immediate: bool
    last: bool  # the signal's level when it was last looked at
    line: int
    always: bool = False  # REACT ..., ALWAYS: fire on every change, not once
    since: float = 0.0  # [s] the machine's time it was last looked at
    latched: bool = False  # a change it answers came, not answered yet
    frame: list[Any] | None = None  # the call of its program under way, if any


def sample_times(t0: float, t1: float) -> Iterator[float]:
    """The times in (t0, t1] [s] at which a callable input is sampled (every 10 ms)."""
    k = 1
    while t0 + k * INPUT_SAMPLE_S <= t1 + 1e-12:
        yield t0 + k * INPUT_SAMPLE_S
        k += 1
