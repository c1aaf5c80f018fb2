"""The ``puma-head`` commands of one group. The workspace: table maps and survey poses.

Degrees and mm in, text or JSON out.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .common import (
    CliError,
    Registry,
    floats,
    fmt_row,
    robot_of,
    six,
)

#: Each command's example, shown in its --help.
EXAMPLES = {
    "workspace": "puma-head workspace --arm puma761 --step 20 --out out/workspace",
}


def _cmd_workspace(a: argparse.Namespace) -> Any:
    from .. import sim, workspace
    from ..records import Loc

    robot = robot_of(a)
    z = (
        a.z
        if a.z is not None
        else sim.TABLE["top_above_floor_mm"] - float(robot.config["physical"]["pedestal_height_mm"])
    )
    y_default = ["700", "1700"] if a.arm == "puma761" else ["200", "1200"]
    (x0, x1), (y0, y1) = floats(a.x, 2, "--x"), floats(a.y or y_default, 2, "--y")
    if not (a.step > 0 and x1 > x0 and y1 > y0):
        raise CliError("--x and --y go from low to high, and --step is positive [mm]")
    if (x1 - x0) * (y1 - y0) / a.step**2 > 4e6:
        raise CliError("more than 4 million grid points: take a larger --step")
    xs = np.arange(x0 + a.step / 2, x1, a.step)
    ys = np.arange(y0 + a.step / 2, y1, a.step)
    tool = six(a.tool, "--tool") or workspace.eye_tool(robot, a.eye_distance)
    if a.view:
        view = np.radians(floats(a.view, 6, "--view"))
    elif a.survey_height > 0:
        view = workspace.survey_pose(robot, (x0 + x1) / 2, (y0 + y1) / 2, z, a.survey_height)
    else:
        view = None
    tmap = workspace.table_map(robot, z, (xs, ys), tool, yaw_deg=a.yaw, view=view)
    out = Path(a.out)
    png = tmap.plot(out / "workspace.png")
    html = None
    if not a.no_html:
        from ..viz import Viewer

        scene = Viewer(robot)
        try:
            q = view if view is not None else np.zeros(6)
            centre = ((x0 + x1) / 2, (y0 + y1) / 2, z)
            head, ok = robot.aim(np.array([centre]), q, return_mask=True)
            scene.show(q, head[0] if ok[0] else np.zeros(3), fixation=centre if ok[0] else None)
            scene.table_map(tmap)
            html = scene.save_html(out / "workspace.html")
        finally:
            scene.close()
    summary = tmap.summary()
    if a.json:
        return {
            **summary,
            "z_mm": z,
            "tool": list(tmap.tool),
            "view_deg": None if view is None else np.degrees(view).tolist(),
            "png": str(png),
            "html": None if html is None else str(html),
        }
    lines = [
        f"{int(summary['points'])} points at z = {z:g} mm, TOOL down, tool {Loc(*tmap.tool)}",
        f"  reachable {summary['reachable']:.1%}, fixatable from there "
        f"{summary['fixatable']:.1%}, both {summary['both']:.1%}",
    ]
    if view is not None:
        lines.append(
            f"  visible from the survey pose {fmt_row(np.degrees(view), 1)} deg: "
            f"{summary['visible']:.1%}"
        )
    lines.append(f"  best manipulability {summary['best_manipulability_m3']:.4f} m^3")
    lines += [f"wrote {png}"] + ([f"wrote {html}"] if html else [])
    return "\n".join(lines)


#: command -> its handler
COMMANDS = {
    "workspace": _cmd_workspace,
}


def register(reg: Registry) -> None:
    """Add this group's commands and their arguments to the parser (no units of its own)."""
    sp = reg.add(
        "workspace",
        "map where the TOOL reaches a table pointing down and where the head can fixate",
        "puma761",
    )
    sp.add_argument(
        "--z",
        type=float,
        help="the table's height [mm] in LAB (default: the "
        "simulated table's top, 750 mm above the floor)",
    )
    sp.add_argument("--x", nargs=2, default=["-500", "500"], metavar="X", help="x range [mm]")
    sp.add_argument(
        "--y", nargs=2, metavar="Y", help="y range [mm] (default 700 1700; 200 1200 for the 560)"
    )
    sp.add_argument("--step", type=float, default=10.0, help="grid step [mm] (default 10)")
    sp.add_argument(
        "--tool",
        nargs="+",
        metavar="V",
        help="TOOL transform X Y Z O A T "
        "(default: on the cameras' line of sight, --eye-distance ahead)",
    )
    sp.add_argument(
        "--eye-distance",
        type=float,
        default=400.0,
        help="the default TOOL's distance ahead of the head [mm] (default 400)",
    )
    sp.add_argument("--yaw", type=float, default=0.0, help="the TOOL's turn about z [deg]")
    sp.add_argument(
        "--view",
        nargs=6,
        metavar="J",
        help="survey pose j1..j6 [deg]: map what the head can fixate from there",
    )
    sp.add_argument(
        "--survey-height",
        type=float,
        default=500.0,
        help="without --view: survey from this height above the grid's centre [mm] (0: none)",
    )
    sp.add_argument("--out", default="out/workspace", help="folder for workspace.png/.html")
    sp.add_argument("--no-html", action="store_true", help="the PNG only (no meshcat)")
    reg.head(sp, angles=False)
