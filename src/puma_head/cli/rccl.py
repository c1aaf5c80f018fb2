"""The ``puma-head`` command of the purdue mode: rccl-emulator, the arm's servo side.

Seconds, degrees and shares in; one line out when it serves.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from .common import CliError, Registry, serving

#: Each command's example, shown in its --help.
EXAMPLES = {
    "rccl-emulator": "puma-head rccl-emulator --port 0 --seconds 1",
}


def _cmd_rccl_emulator(a: argparse.Namespace) -> Any:
    from ..rccl import ServoEmulator

    if a.port is not None and not 0 <= a.port < 65536:
        raise CliError(f"--port is a UDP port 0..65535 (0: any free), got {a.port}")
    for name in ("drop_rate", "corrupt_rate"):
        value = getattr(a, name)
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise CliError(f"--{name.replace('_', '-')} is a share in [0, 1], got {value}")
    refused: list[str] = []
    if a.realtime:  # the emulator stands for the arm's controller, a machine of its own
        from ..clock import REALTIME_PRIORITY, take_realtime

        refused = take_realtime(REALTIME_PRIORITY - 10)  # below a host's channel on this one
    emu = ServoEmulator(
        a.arm,
        period_s=a.period,
        feedback=a.feedback,
        drop_rate=a.drop_rate,
        corrupt_rate=a.corrupt_rate,
        seed=a.seed,
        power_off_after_s=a.power_off_after,
        servo_fault_after_s=a.servo_fault_after,
        hang_after_s=a.hang_after,
        port=a.port or 0,
        **({} if a.start_deg is None else {"start_deg": a.start_deg}),
    )
    if refused:
        print(f"puma-head: the emulator runs without {'; '.join(refused)}", file=sys.stderr)
    serving(emu, f"RCCL servo emulator ({a.arm}) on {emu.address}  (Ctrl-C to stop)", a.seconds)
    return None


#: command -> its handler.
COMMANDS = {"rccl-emulator": _cmd_rccl_emulator}


def register(reg: Registry) -> None:
    """Add this group's command and its arguments to the parser (no units of its own)."""
    sp = reg.add("rccl-emulator", "the arm's servo side of RCCL's real-time channel, on a UDP "
                 "port of 127.0.0.1 (purdue mode), to develop against", "puma761")  # fmt: skip
    sp.add_argument("--port", type=int, help="serve on 127.0.0.1:PORT (default 0: any free)")
    sp.add_argument("--period", type=float, metavar="S",
                    help="[s] the sample period it expects (default: the host's)")  # fmt: skip
    sp.add_argument("--feedback", choices=("loc", "joints"), default="loc",
                    help="send T6's Loc (the default) or the joints")  # fmt: skip
    sp.add_argument("--drop-rate", type=float, default=0.0, help="lose this share of setpoints")
    sp.add_argument("--corrupt-rate", type=float, default=0.0,
                    help="garble this share of replies")  # fmt: skip
    sp.add_argument("--seed", type=int, default=0, help="the losses' and garbles' seed")
    sp.add_argument("--power-off-after", type=float, metavar="S",
                    help="[s] arm power off this long after the arm first moves")  # fmt: skip
    sp.add_argument("--servo-fault-after", type=float, metavar="S",
                    help="[s] a servo fault this long after the arm first moves")  # fmt: skip
    sp.add_argument("--hang-after", type=float, metavar="S",
                    help="[s] stop answering this long after the arm first moves")  # fmt: skip
    sp.add_argument("--seconds", type=float, default=0.0, help="serve this long (0: until Ctrl-C)")
    sp.add_argument("--start-deg", type=float, nargs=6, metavar="J",
                    help="[deg] the joints it starts at (default 10 -70 190 0 -30 0)")  # fmt: skip
    sp.add_argument("--realtime", action="store_true",
                    help="take SCHED_FIFO and lock memory, as the arm's own controller (another "
                    "machine) would run: one line on stderr says what the OS refused")  # fmt: skip
