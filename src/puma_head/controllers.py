"""What the rig drives: the controller protocol, its optional capabilities, the simulation.

A controller has the two moves (:class:`Controller`); what else it can do is said by the
small runtime-checkable protocols it may also follow (:class:`SetsTool`, :class:`SetsHand`,
:class:`MovesPath`, :class:`MovesTrajectory`, :class:`ReportsWhere`, :class:`Attaches`,
:class:`Aborts`, :class:`Calibrates`, :class:`ConnectedWhere`), which :class:`~puma_head.Rig`
checks with :func:`supports` (``isinstance``'s answer, without its cost).
:class:`SimulatedController` is the "simulated" mode's. Joints in rad, lengths in mm, angles of
VAL's records in degrees.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple, Protocol, TypeGuard, TypeVar, runtime_checkable

import numpy as np

from ._window import RowLog
from .records import JntAng, Loc

if TYPE_CHECKING:
    from . import motion
    from .model import Robot

__all__ = [
    "HAND_STATES",
    "KEEP_LOG",
    "Aborts",
    "Attaches",
    "Calibrates",
    "ConnectedWhere",
    "Controller",
    "Hand",
    "MovesPath",
    "MovesTrajectory",
    "ReportsWhere",
    "SetsHand",
    "SetsTool",
    "SimulatedController",
    "supports",
]

#: VAL's hand states: OPEN/OPENI, CLOSE/CLOSEI (and GRASP), RELAX (the valves off).
HAND_STATES = ("open", "closed", "relaxed")
#: About how many entries (a path's samples are one each) :class:`SimulatedController`'s
#: ``log`` keeps, the newest: 100 000 joint rows are 4.8 MB.
KEEP_LOG = 100_000


class Hand(NamedTuple):
    """The hand's state, as VAL's hand instructions leave it.

    Attributes:
        state: ``"open"``, ``"closed"`` or ``"relaxed"``.
        opening_mm: [mm] a servo hand's opening, or None (a pneumatic hand's is not known).
    """

    state: str
    opening_mm: float | None = None


class Controller(Protocol):
    """What the rig needs from every robot controller (the report's purdue/console/simulated).

    Its moves take joints [rad]; what else a controller can do is one of the protocols
    below, used where it follows it.
    """

    mode: str

    def move_joints(self, q: np.ndarray) -> None:
        """Move the arm to joints ``q`` (6,) [rad]; raise to refuse."""

    def move_head(self, head: np.ndarray) -> None:
        """Move the head to (phi, theta_L, theta_R) (3,) [rad]; raise to refuse."""


@runtime_checkable
class SetsTool(Protocol):
    """A controller that takes VAL's TOOL command [mm, deg] (it holds the TOOL itself)."""

    def set_tool(self, tool: Loc) -> None:
        """TOOL [mm, deg]; raise to refuse."""


@runtime_checkable
class SetsHand(Protocol):
    """A controller that drives the hand [mm]: VAL's OPEN, CLOSE, RELAX (and the I forms)."""

    def set_hand(self, hand: Hand) -> None:
        """The hand's new state (a servo hand's opening [mm]); raise to refuse."""


@runtime_checkable
class MovesPath(Protocol):
    """A controller that takes a whole path [rad] at once, all or nothing.

    Without it the rig sends the rows one by one, and if the controller refuses row k it
    sends the arm back through rows k-1 ... 0 to the start.
    """

    def move_path(self, qs: np.ndarray) -> None:
        """Move through every row of ``qs`` (K, 6) [rad], or refuse the path before moving."""


@runtime_checkable
class MovesTrajectory(Protocol):
    """A controller that takes one whole motion [rad, s] and interpolates it itself.

    A VAL console's ``DO MOVE``, RCCL's stream: :meth:`Rig.follow` uses it in place of
    ``move_path``.
    """

    def move_trajectory(self, traj: motion.Trajectory) -> None:
        """The motion [rad, s]; raise to refuse.

        Raise :class:`ControllerOutOfSync` when the arm is not where it was told to go.
        """


@runtime_checkable
class ReportsWhere(Protocol):
    """A controller that reports where the arm is, its joints [deg] (:meth:`Rig.sync`)."""

    def where(self) -> JntAng:
        """The joints the controller reports [deg]."""
        ...


@runtime_checkable
class Attaches(Protocol):
    """A controller that computes with the arm, given the rig's robot when the rig is made.

    No units of its own.

    The rig then reads the joints back (RCCL's link recovers joints from the arm's Locs).
    """

    def attach(self, robot: Robot) -> None:
        """Take the rig's :class:`~puma_head.model.Robot` (no units)."""


@runtime_checkable
class Aborts(Protocol):
    """A controller that runs programs itself and takes VAL's ABORT (a console); no units."""

    def abort(self) -> str:
        """ABORT: the controller's program stops after its motion; what VAL prints."""
        ...


@runtime_checkable
class Calibrates(Protocol):
    """A controller whose arm must find its encoders' index pulses (VAL's CALIB).

    The arm moves: the rig reads WHERE again before it trusts its state. No units.
    """

    def calibrate(self) -> str:
        """CALIB, answered Y; what VAL prints."""
        ...


@runtime_checkable
class ConnectedWhere(Protocol):
    """A controller that read WHERE on connecting.

    ``connected_where`` is (Loc [mm, deg], JntAng [deg]), which the rig checks its arm and TOOL
    against before it sends anything.
    """

    connected_where: tuple[Loc, JntAng]


_C = TypeVar("_C")


_MEMBERS: dict[type, tuple[str, ...]] = {}


def _members(capability: type) -> tuple[str, ...]:
    """A capability protocol's public members: its methods and its annotated attributes."""
    if capability not in _MEMBERS:
        names = set(vars(capability).get("__annotations__", {}))
        names |= {n for n, v in vars(capability).items() if callable(v)}
        _MEMBERS[capability] = tuple(sorted(n for n in names if not n.startswith("_")))
    return _MEMBERS[capability]


def supports(controller: object, capability: type[_C]) -> TypeGuard[_C]:
    """Whether ``controller`` follows the capability protocol ``capability`` (no units).

    The rig uses what a controller's class has: a member defined on the class (anywhere in
    its MRO) counts unless it is None there, and a method set to None on an instance does not
    hide the class's. A member the class does not define counts if the instance has it, not
    None. For the method protocols this is ``isinstance``'s answer (Python 3.11's check of a
    protocol of methods looks at the class first), at a tenth of its cost, which a motion paid
    twice; a data member (``connected_where``) that is None does not count.
    """
    mro = type(controller).__mro__
    for name in _members(capability):
        for klass in mro:
            if name in klass.__dict__:
                found = klass.__dict__[name]
                break
        else:
            found = getattr(controller, name, None)
        if found is None:
            return False
    return True


class SimulatedController:
    """The simulated controller: it accepts every move and records it.

    ``log`` holds ``("joints", q (6,) [rad])``, ``("head", (3,) [rad])``,
    ``("tool", Loc [mm, deg])`` and ``("hand", Hand)`` entries, in the order they came: the
    newest :data:`KEEP_LOG` or so (a ``RowLog``, which reads as a
    list; ``log.total`` counts every entry).
    """

    mode = "simulated"

    def __init__(self) -> None:
        self.log = RowLog(KEEP_LOG)

    def move_joints(self, q: np.ndarray) -> None:
        """Record an arm move."""
        self.log.append(("joints", q.copy()))

    def move_head(self, head: np.ndarray) -> None:
        """Record a head move."""
        self.log.append(("head", head.copy()))

    def set_tool(self, tool: Loc) -> None:
        """Record a TOOL change."""
        self.log.append(("tool", tool))

    def set_hand(self, hand: Hand) -> None:
        """Record a hand change."""
        self.log.append(("hand", hand))

    def move_path(self, qs: np.ndarray) -> None:
        """Record every step of a path (all of it: the simulation refuses nothing)."""
        self.log.rows("joints", np.array(qs, dtype=float))  # one copy; each entry a row of it
