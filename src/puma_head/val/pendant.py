"""The manual control pendant, simulated: its jog keys and its RECORD button, for TEACH.

VAL's pendant moves the arm in one of three modes: WORLD (along and about LAB's axes, at the
TOOL point), TOOL (along and about the TOOL's own axes) and JOINT (one joint at a time), at a
speed; its RECORD button, during the monitor's ``TEACH name``, records where the arm is as the
next location of a series. Here each jog is one VAL motion, run as the monitor runs ``DO``, so
it is planned, checked (limits, reach, self-collision) and sent as every other motion is:

- WORLD X, Y, Z [mm]: ``DRAW``, a straight line along LAB's axis;
- WORLD RX, RY, RZ and TOOL X, Y, Z, RX, RY, RZ [mm, deg]: ``MOVES`` to the location turned or
  moved so, a straight line with its orientation slerped;
- JOINT 1..6 [deg]: ``DRIVE``.

The recorded locations are named ``name1``, ``name2``, ... in the order RECORD was pressed
(ours: no source read gives VAL's rule).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from ..exceptions import BadInput
from ..records import Loc, loc_from_matrix, matrix_from_loc
from ..rig import Rig

__all__ = ["AXES", "MODES", "Pendant"]

#: The pendant's modes.
MODES = ("WORLD", "TOOL", "JOINT")
#: The axes of the WORLD and TOOL modes: translations [mm] and rotations [deg].
AXES = ("X", "Y", "Z", "RX", "RY", "RZ")


class _Monitor(Protocol):
    """What the pendant needs of the monitor (no units)."""

    rig: Rig

    def do(self, instruction: str, speed: float | None = None) -> str:
        """Run one instruction as DO does, at ``speed`` [percent]; what VAL prints."""
        ...

    def taught(self, loc: Loc) -> str:
        """Record ``loc`` [mm, deg] as the next location of the TEACH under way."""
        ...


def _rot(axis: int, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _trans(loc: Loc) -> str:
    return "TRANS(" + ", ".join(f"{v:.6f}" for v in loc) + ")"


class Pendant:
    """The simulated pendant of a :class:`~puma_head.val.Monitor` (``monitor.pendant``).

    Attributes:
        speed: [percent] the jogs' speed (VAL's SPEED scale; default 10).
    """

    def __init__(self, monitor: _Monitor) -> None:
        self.monitor = monitor
        self.speed = 10.0

    def jog(self, mode: str, axis: str | int, amount: float, *, speed: float | None = None) -> str:
        """Jog the arm: ``mode`` WORLD, TOOL or JOINT; ``axis`` X..RZ, or a joint 1..6.

        Args:
            mode: ``"WORLD"``, ``"TOOL"`` or ``"JOINT"``.
            axis: X, Y, Z [mm] or RX, RY, RZ [deg] (WORLD, TOOL); a joint 1..6 (JOINT).
            amount: [mm] or [deg] how far.
            speed: [percent] this jog's speed (default :attr:`speed`).

        Returns:
            what VAL prints for the motion ('' when it went; its error message if refused).

        Raises:
            BadInput: an unknown mode or axis, or an amount that is not a finite number.
        """
        m = str(mode).upper()
        if m not in MODES:
            raise BadInput(f"the pendant's modes are {', '.join(MODES)}, got {mode!r}")
        d = float(amount)
        if not math.isfinite(d):
            raise BadInput(f"a jog's amount is a finite number [mm or deg], got {amount!r}")
        pct = self.speed if speed is None else float(speed)
        if m == "JOINT":
            j = int(axis) if str(axis).isdigit() else 0
            if not 1 <= j <= 6:
                raise BadInput(f"a JOINT jog's axis is a joint 1..6, got {axis!r}")
            return self.monitor.do(f"DRIVE {j}, {d:g}", pct)
        a = str(axis).upper()
        if a not in AXES:
            raise BadInput(f"a {m} jog's axis is one of {', '.join(AXES)}, got {axis!r}")
        k = AXES.index(a)
        if m == "WORLD" and k < 3:
            moves = [0.0, 0.0, 0.0]
            moves[k] = d
            return self.monitor.do("DRAW " + ", ".join(f"{v:g}" for v in moves), pct)
        T = matrix_from_loc(self.monitor.rig.loc)
        if m == "WORLD":  # about LAB's axis, at the TOOL point
            T[:3, :3] = _rot(k - 3, d) @ T[:3, :3]
        else:  # along or about the TOOL's own axis
            D = np.eye(4)
            if k < 3:
                D[k, 3] = d
            else:
                D[:3, :3] = _rot(k - 3, d)
            T = T @ D
        return self.monitor.do(f"MOVES {_trans(loc_from_matrix(T))}", pct)

    def record(self) -> str:
        """RECORD: during TEACH, where the arm is becomes the series' next location.

        Returns:
            the location as VAL prints it, or why nothing was recorded (no TEACH).
        """
        return self.monitor.taught(self.monitor.rig.loc)
