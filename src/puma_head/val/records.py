"""VAL's records, by their old address: :mod:`puma_head.records` holds them (the same objects).

``puma_head.val.Loc``, ``puma_head.val.records.Loc`` and ``puma_head.Loc`` are one class: the
records sit at the bottom of the house, below the kinematic core that uses them, and the VAL
language above the rig (``docs/architecture.md``).
"""

from __future__ import annotations

from ..records import (
    FLANGE_TOOL,
    NULLTOOL,
    SINGULAR_COS_A,
    JntAng,
    Loc,
    flange_from_loc,
    loc_from_matrix,
    matrix_from_loc,
)

__all__ = [
    "FLANGE_TOOL",
    "NULLTOOL",
    "SINGULAR_COS_A",
    "JntAng",
    "Loc",
    "flange_from_loc",
    "loc_from_matrix",
    "matrix_from_loc",
]
