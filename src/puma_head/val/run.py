"""What a VAL run did: its steps, its memory, and what VAL prints for an error.

:class:`Run` is what :meth:`~puma_head.val.Program.run` returns and the monitor keeps: the
steps executed, the lines printed, the locations and variables after, the signals and the
hand's changes, with PROCEED, RETRY and NEXT to go on. :class:`Store` is VAL's memory of
locations and variables; :func:`message_of` is VAL's message for an error of the motion, the
rig or the controller. Units are VAL's (mm, deg, s).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import motion
from .._window import Window
from ..exceptions import (
    BadInput,
    ControllerLost,
    ControllerOutOfSync,
    ControllerRefused,
    OutsideLimits,
    SelfCollision,
    Unreachable,
    ValError,
)
from ..records import JntAng, Loc
from .files import read_locations
from .grammar import MESSAGES
from .parser import Routine

__all__ = ["KEEP_STEPS", "Run", "Step", "Store", "message_of"]


#: The newest steps (and TYPE lines, signal and hand changes) a run keeps: memory stays flat
#: over a run of any length; ``Run.steps.total`` counts them all.
KEEP_STEPS = 10_000


# ----------------------------------------------------------------------------- a run
@dataclass(frozen=True)
class Step:
    """One executed statement.

    Attributes:
        program: the program it is in.
        line: its line in the text (1-based).
        instruction: its text as listed.
        did: what it did, in a few words.
        t: [s] the run's clock when it started.
        trajectory: the path the arm followed (a :class:`~puma_head.motion.Trajectory`),
            or None.
        step: the step as LISTP numbers it in ``program`` (None: a reaction's call).
    """

    program: str
    line: int
    instruction: str
    did: str
    t: float
    trajectory: motion.Trajectory | None = None
    step: int | None = None


@dataclass
class Store:
    """What VAL keeps between commands: locations, variables and programs.

    Attributes:
        locations: {name: Loc [mm, deg] or JntAng [deg]}.
        values: {name: value} real and integer variables (VAL's units).
        programs: {name: its compiled routine}.
    """

    locations: dict[str, Loc | JntAng] = field(default_factory=dict)
    values: dict[str, float] = field(default_factory=dict)
    programs: dict[str, Routine] = field(default_factory=dict)

    @classmethod
    def of(cls, locations: Any) -> Store:
        """A store of ``locations`` ({name: Loc [mm, deg] or JntAng [deg]}, or a ``.LC`` path)."""
        if locations is None:
            return cls()
        if isinstance(locations, (str, Path)):
            return cls(read_locations(locations))
        if not isinstance(locations, Mapping):
            raise BadInput(
                f"locations must be a mapping or a .LC path, got {type(locations).__name__}"
            )
        out: dict[str, Loc | JntAng] = {}
        for k, v in locations.items():
            name = str(k).upper()
            if name.startswith("#"):
                out[name] = v if isinstance(v, JntAng) else JntAng(*(float(x) for x in v))
            else:
                out[name] = v if isinstance(v, Loc) else Loc(*(float(x) for x in v))
        return cls(out)


class Run:
    """What a :meth:`Program.run` did.

    Attributes:
        steps: every executed :class:`Step`, in order.
        output: the lines TYPE, TYPEI, PAUSE and PROMPT printed.
        locations: {name: :class:`Loc` [mm, deg] or :class:`JntAng` [deg]} after the run.
        values: {name: value} the real and integer variables after the run.
        signals: {channel: on} the output channels after the run.
        signal_log: ``(t [s], channel, on)`` for every output change (SIGNAL).
        hand: ``(t [s], Hand)`` for every hand change.
        error: None, or the first :class:`~puma_head.exceptions.ValError` (VAL's message,
            ``.line``); the instruction it names moved nothing.
        state: ``"done"``, ``"error"``, ``"paused"`` (PAUSE: :meth:`proceed` goes on),
            ``"input"`` (PROMPT with no answer left) or ``"aborted"`` (:meth:`abort`, or
            Ctrl-C at the monitor: stopped after the step in progress). A run stopped by
            an error, ABORT or NEXT goes on with :meth:`proceed`, :meth:`retry` or
            :meth:`next`, as VAL's PROCEED, RETRY and NEXT do.
    """

    def __init__(self, machine: Any) -> None:  # the val.machine.Machine that runs it
        self._m = machine
        self.steps: Window[Step] = machine.steps
        self.output: Window[str] = machine.output
        self.locations = machine.store.locations
        self.values = machine.store.values
        self.signals: dict[int, bool] = machine.outputs
        self.signal_log: Window[tuple[float, int, bool]] = machine.signal_log
        self.hand = machine.hand_log
        self.error: ValError | None = None
        self.state = "done"

    @property
    def duration(self) -> float:
        """[s] the time the arm spent moving, at VAL's timing of each motion (all of them)."""
        return self._m.motion_time

    @property
    def motions(self) -> int:
        """How many motions the run made, kept in :attr:`trajectories` or not (no units)."""
        return self._m.motions.total

    @property
    def clock(self) -> float:
        """[s] the run's time: the motions plus DELAY and WAIT."""
        return self._m.t

    @property
    def trajectories(self) -> list[motion.Trajectory]:
        """The paths the arm followed, in order: the last ``rig.KEEP_MOTIONS`` (100) of them.

        The same objects the rig's history took. A longer run keeps its newest motions only
        (and their steps' ``trajectory``), so that its memory stays flat; :attr:`motions` and
        :attr:`duration` count them all.
        """
        return list(self._m.motions)

    def proceed(self, answer: str | None = None) -> Run:
        """Go on after PAUSE (VAL's PROCEED), or after PROMPT with ``answer``; no units.

        ``answer`` is a line of numbers, as the terminal would take it. Returns this run,
        updated.
        """
        if self.state not in ("paused", "input", "aborted", "error") or not self._m.stack:
            raise BadInput(f"the run is {self.state}: only a stopped run can proceed")
        if answer is not None:
            self._m.answers.append(str(answer))
        if self.state == "error":  # PROCEED after an error goes on after the step
            self._m.stack[-1][1] += 1
        self.error = None
        return self._m.run()

    def retry(self) -> Run:
        """VAL's RETRY: run again the step that stopped the run, then go on; no units.

        The step is an error's, or the one in progress when the run was aborted. Returns this
        run, updated.
        """
        if self.state not in ("aborted", "error") or not self._m.stack:
            raise BadInput(f"the run is {self.state}: RETRY goes on after an error or ABORT")
        m = self._m
        if self.state == "aborted" and m.last is not None and m.last[0] is m.stack[-1]:
            m.stack[-1][1] = m.last[1]  # the step that ABORT let finish, again
        self.error = None
        return m.run()

    def next(self) -> Run:
        """VAL's NEXT: run one step of a stopped run, then stop again (``"aborted"``); no units.

        Returns this run, updated.
        """
        if self.state not in ("paused", "aborted", "error") or not self._m.stack:
            raise BadInput(f"the run is {self.state}: NEXT steps a stopped program")
        if self.state == "error":
            self._m.stack[-1][1] += 1
        self.error = None
        self._m.single = True
        return self._m.run()

    def abort(self) -> None:
        """VAL's ABORT: stop after the step in progress; no units.

        Safe from a signal handler or another thread; the run then stops as ``"aborted"``.
        """
        self._m.aborting = True

    def animate(self, viewer: Any, *, fps: float = 30.0) -> int:
        """Play every motion in a :class:`~puma_head.viz.Viewer` at real time [s].

        Each motion keeps VAL's timing at its SPEED. Returns the number of animation frames
        (``fps`` [1/s]).
        """
        if not self.trajectories:
            raise BadInput("the run moved nothing: there is no motion to play")
        return int(viewer.animate(self.trajectories, self._m.rig.head, fps=fps))

    def play(self, scene: Any, *, fps: float = 30.0, eye: str | None = None) -> list[Any]:
        """Play the motions through a :class:`~puma_head.sim.Scene` (MuJoCo), frame by frame.

        The arm follows each path at its own timing (VAL's servos hold it there) and the head
        is held by MuJoCo's position servos, stepped at ``fps`` [1/s] of motion time.

        Returns:
            With ``eye`` (``"left"`` or ``"right"``), that eye's rendered images (H, W, 3),
            one per frame; else the head's readings (3,) [rad] per frame.
        """
        if not self.trajectories:
            raise BadInput("the run moved nothing: there is no motion to play")
        head = self._m.rig.head
        out: list[Any] = []
        scene.set_state(self.trajectories[0].q[0], head)
        for traj in self.trajectories:
            times = np.append(np.arange(0.0, traj.duration, 1.0 / fps)[1:], traj.duration)
            last = 0.0
            for t in times:
                q = traj.at([t])[0][0]
                got = scene.step(q, head, max(t - last, 1e-6))
                last = t
                out.append(scene.render(eye) if eye else got)
        return out

    def summary(self) -> str:
        """One line: steps, motion time [s], the arm's Loc [mm, deg] and how the run ended."""
        end = self.error.message if self.error else self.state
        return (
            f"{self.steps.total} steps, {self.motions} motions, {self.duration:.3f} s "
            f"of motion; the arm at {self._m.rig.loc}; {end}"
        )

    def __repr__(self) -> str:
        return f"Run({self.summary()})"


def _limit_stop(joint: str) -> str:
    """``*JOINT n LIMIT STOP*``, or ``*JOINT LIMIT STOP*`` when which joint is not known."""
    return MESSAGES["limit"].format(n=joint).replace("  ", " ")


def message_of(exc: Exception) -> tuple[str, str]:
    """VAL's message and our detail for an error of the motion, rig or controller (no units)."""
    if isinstance(exc, ValError):
        return exc.message, exc.detail
    if isinstance(exc, ControllerRefused):  # a real controller's own words
        return exc.message, str(exc)
    if isinstance(exc, ControllerLost):
        return MESSAGES["lost"], str(exc)
    if isinstance(exc, ControllerOutOfSync):
        return MESSAGES["sync"], str(exc)
    if isinstance(exc, SelfCollision):
        return MESSAGES["collision"], str(exc)
    if isinstance(exc, OutsideLimits):  # the joint travels with the error, not in its text
        return _limit_stop("" if exc.joint is None else str(exc.joint)), str(exc)
    if isinstance(exc, Unreachable):
        if exc.reason == "outside joint limits":
            return _limit_stop("" if exc.joint is None else str(exc.joint)), str(exc)
        key = {"configuration not available": "configuration",
               "configuration change": "straight",
               "self-collision": "collision"}.get(exc.reason, "reach")  # fmt: skip
        return MESSAGES[key], str(exc)
    if isinstance(exc, BadInput):
        return MESSAGES["value"], str(exc)
    return MESSAGES["controller"], f"{type(exc).__name__}: {exc}"
