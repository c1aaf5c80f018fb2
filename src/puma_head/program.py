"""Deprecated: VAL programs and the monitor are :mod:`puma_head.val` now.

``puma_head.program`` keeps every name it had for this release, with a DeprecationWarning on
import; use ``puma_head.val`` (``val.load``, ``val.Monitor``, ``val.Program``, …).
"""

from __future__ import annotations

import warnings

from .val.files import format_where, read_locations, write_locations
from .val.grammar import (
    INPUT_SAMPLE_S,
    INSTRUCTIONS,
    INT_RANGE,
    MAX_DEPTH,
    MESSAGES,
    MONITOR_COMMANDS,
    MOVES_THE_ARM,
    NEST,
    READY,
    SOURCES,
    WAIT_LIMIT_S,
    Instruction,
    instruction_table,
)
from .val.monitor import Monitor, parse_command
from .val.parser import Statement
from .val.programs import Program, load
from .val.run import Run, Step

warnings.warn(
    "puma_head.program is deprecated: use puma_head.val (the same names)",
    DeprecationWarning,
    stacklevel=2,
)

__all__ = [
    "INPUT_SAMPLE_S",
    "INSTRUCTIONS",
    "INT_RANGE",
    "MAX_DEPTH",
    "MESSAGES",
    "MONITOR_COMMANDS",
    "MOVES_THE_ARM",
    "NEST",
    "READY",
    "SOURCES",
    "WAIT_LIMIT_S",
    "Instruction",
    "Monitor",
    "Program",
    "Run",
    "Statement",
    "Step",
    "format_where",
    "instruction_table",
    "load",
    "parse_command",
    "read_locations",
    "write_locations",
]
