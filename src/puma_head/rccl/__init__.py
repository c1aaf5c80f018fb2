"""RCCL's task level and TR 259 §15's purdue mode.

- :mod:`puma_head.rccl.equations`: RCCL's transforms (``const``, ``varb``, ``hold``,
  ``func``) and position equations, solved for T6;
- :mod:`puma_head.rccl.packets`: the real-time channel's setpoint and state packets;
- :mod:`puma_head.rccl.plant`: the arm's joint servos on its dynamics;
- :mod:`puma_head.rccl.servo`: :class:`ServoEmulator`, the arm's servo side (its protocol),
  on the wall clock or a virtual one;
- :mod:`puma_head.rccl.transport`: what carries the packets (UDP, or memory);
- :mod:`puma_head.rccl.link`: :class:`Link`, the rig's controller in purdue mode;
- :mod:`puma_head.rccl.process`: :class:`ProcessLink`, a Link whose channel runs in a
  real-time process of its own;
- :mod:`puma_head.rccl.manipulator`: :class:`Manipulator`, the trajectory generator and its
  requests.
"""

from .equations import T6, Position, Term, const, func, hold, varb
from .link import Link, LinkStats
from .manipulator import Manipulator, ManipulatorStats, Request, profile
from .packets import Fault
from .process import ProcessLink, ProcessManipulator
from .servo import ServoEmulator

__all__ = [
    "T6",
    "Fault",
    "Link",
    "LinkStats",
    "Manipulator",
    "ManipulatorStats",
    "Position",
    "ProcessLink",
    "ProcessManipulator",
    "Request",
    "ServoEmulator",
    "Term",
    "const",
    "func",
    "hold",
    "profile",
    "varb",
]
