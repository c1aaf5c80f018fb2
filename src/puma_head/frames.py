"""The report's frames, in chain order, and a text table of their poses (for dumps and the CLI)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["REPORT_FRAMES", "frame_table"]


def _axis_name(v: np.ndarray) -> str:
    """Name a unit vector by the LAB axis it lies along, e.g. '+X', '-Z', else its numbers."""
    i = int(np.argmax(np.abs(v)))
    if abs(abs(v[i]) - 1.0) < 1e-9:
        return ("+" if v[i] > 0 else "-") + "XYZ"[i]
    return "(" + ", ".join(f"{c:+.3f}" for c in v) + ")"


def frame_table(placements: dict[str, np.ndarray], names: Any = None) -> str:
    """A text table of frames: origin [mm] and the LAB direction of each axis.

    Args:
        placements: ``{name: (4, 4) [mm]}``, e.g. from :meth:`Kinematics.placements`.
        names: the rows to show, in order; default all.
    """
    rows: list[tuple[str, ...]] = [
        ("frame", "x [mm]", "y [mm]", "z [mm]", "X axis", "Y axis", "Z axis")
    ]
    for n in names if names is not None else placements:
        T = placements[n]
        rows.append((n, *(f"{c:.2f}" for c in T[:3, 3]), *(_axis_name(T[:3, k]) for k in range(3))))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [
        "  ".join(
            c.ljust(w) if i == 0 or i > 3 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))
        ).rstrip()
        for r in rows
    ]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)


#: The report's frames, in chain order (TR 259 §5 Table 1), for tables and demos.
REPORT_FRAMES = (
    "lab",
    "t6",
    "nulltool",
    "tool",
    "flange",
    "cam_axis_left",
    "cam_axis_right",
    "cam_left",
    "cam_right",
)
