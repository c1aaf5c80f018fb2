"""The ``puma-head`` commands of kinematics and frames.

fk, ik, loc, aim, project, triangulate and dynamics.

Degrees and mm in, text or JSON out.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from .common import (
    CliError,
    Registry,
    batch,
    floats,
    fmt_row,
    num,
    read_rows,
    robot_of,
    six,
    state_of,
)

#: Each command's example, shown in its --help.
EXAMPLES = {
    "fk": "puma-head fk --arm puma761 --joints 0 0 0 0 0 0 --head 0 0 0",
    "ik": "puma-head ik --arm puma761 650 190.13 975 90 -90 0",
    "loc": 'puma-head loc "TRANS(650, 190.13, 975, 90, -90, 0)"\n'
    "  puma-head loc --matrix 1 0 0 650  0 1 0 190.13  0 0 1 975  0 0 0 1\n"
    "  printf '650,190.13,975,90,-90,0\\n' | puma-head loc --input - --json",
    "aim": "puma-head aim --arm puma761 --joints 0 0 0 0 0 0 700 1700 1200",
    "project": "puma-head project --arm puma761 --joints 0 0 0 0 0 0 --head 0 0 0 700 1700 1200",
    "triangulate": "puma-head triangulate --arm puma761 --joints 0 0 0 0 0 0 --head 0 0 0 "
    "271.6 308.8 157.0 308.8",
    "dynamics": "puma-head dynamics --arm puma560 --joints 0 -45 45 0 30 0 --rates 10 0 0 0 0 0",
}


# ------------------------------------------------------------------------- commands
def _cmd_fk(a: argparse.Namespace) -> Any:
    from ..model import REPORT_FRAMES, frame_table
    from ..records import NULLTOOL

    robot = robot_of(a)
    tool = six(a.tool, "--tool") or list(NULLTOOL)
    robot.set_tool(tool)
    q, head = state_of(a, robot)
    P = robot.placements(q, head)
    loc = robot.loc(q, tool)
    if a.json:
        return {
            "arm": a.arm,
            "loc": [round(v, 9) for v in loc],
            "tool": list(robot.tool),
            "joints_deg": list(np.degrees(q)),
            "head_deg": list(np.degrees(head)),
            "frames": {n: P[n] for n in REPORT_FRAMES},
        }
    return f"Loc = {loc}\n\n" + frame_table(P, REPORT_FRAMES)


def _cmd_ik(a: argparse.Namespace) -> Any:
    from ..records import NULLTOOL, Loc

    robot = robot_of(a)
    loc = Loc(*six(a.loc, "the location"))  # type: ignore[misc]
    tool = six(a.tool, "--tool") or list(NULLTOOL)
    near = np.radians(floats(a.near, 6, "--near")) if a.near else None
    sols = robot.ik_solutions(loc, tool, config=a.config, near=near)
    if not sols:
        raise sols.error()  # says why: out of reach, limits, configuration
    # J6 spans more than a turn: a solution and its twin 360 deg away share the VAL words, so
    # say which turn each is (0 for J6 in (-180, 180], else +-1)
    turns = [round((s.q[5] - math.remainder(s.q[5], 2 * math.pi)) / (2 * math.pi)) for s in sols]
    if a.json:
        return {
            "loc": list(loc),
            "solutions": [
                {"joints_deg": list(np.degrees(s.q)), "config": s.config, "j6_turn": k}
                for s, k in zip(sols, turns)
            ],
        }
    lines = [
        f"{len(sols)} solution(s) for {loc}:",
        f"{'j1':>9}{'j2':>9}{'j3':>9}{'j4':>9}{'j5':>9}{'j6':>9}  configuration",
    ]
    for s, k in zip(sols, turns):
        turn = f"  J6{k * 360:+d}" if k else ""
        lines.append("".join(f"{num(v):>9}" for v in np.degrees(s.q)) + "  " + s.config + turn)
    return "\n".join(lines)


def _cmd_loc(a: argparse.Namespace) -> Any:
    from ..records import loc_from_matrix, matrix_from_loc

    given = [n for n, v in (("a Loc", a.loc), ("--matrix", a.matrix), ("--input", a.input)) if v]
    if len(given) > 1:
        raise CliError(f"give one of a Loc, --matrix or --input, not {' and '.join(given)}")
    if a.input:
        rows = read_rows(a.input)
        if rows.shape[1] == 6:
            M = matrix_from_loc(rows)
            if a.json:
                return {"matrices": M}
            return "\n\n".join("\n".join(fmt_row(r, 6) for r in m) for m in M)
        if rows.shape[1] == 16:
            L = np.atleast_2d(loc_from_matrix(rows.reshape(-1, 4, 4)))
            if a.json:
                return {"locs": L}
            return "\n".join(fmt_row(r, 4) for r in L)
        raise CliError(
            f"{a.input}: rows must have 6 numbers (a Loc) or 16 (a matrix), got {rows.shape[1]}"
        )
    if a.matrix:
        loc = loc_from_matrix(np.array(floats(a.matrix, 16, "--matrix")).reshape(4, 4))
        return {"loc": list(loc)} if a.json else str(loc)
    if not a.loc:
        raise CliError("give a Loc (six numbers or TRANS(...)), --matrix, or --input")
    M = matrix_from_loc(six(a.loc, "the location"))
    return {"matrix": M} if a.json else "\n".join(fmt_row(r, 6) for r in M)


def _cmd_aim(a: argparse.Namespace) -> Any:
    robot = robot_of(a)
    q, _ = state_of(a, robot)
    head = robot.aim(floats(a.point, 3, "the point"), q)
    deg = np.degrees(head)
    if a.json:
        return {"head_deg": list(deg)}
    return f"altitude {deg[0]:.4f}  azimuth_left {deg[1]:.4f}  azimuth_right {deg[2]:.4f}  [deg]"


def _cmd_project(a: argparse.Namespace) -> Any:
    from ..head import EYES

    robot = robot_of(a)
    q, head = state_of(a, robot)
    pts = batch(a.input, a.point, 3, "x, y, z [mm]", "a point X Y Z [mm]")
    eyes = {}
    for eye in EYES:
        px, in_front = robot.project(pts, q, head, eye, return_mask=True)
        inside = robot.camera_for(eye).in_image(np.nan_to_num(px, nan=-1.0))
        eyes[eye] = (px, in_front, in_front & inside)
    if a.json:
        return {
            **{
                e: [p.tolist() if f else None for p, f in zip(px, fr)]
                for e, (px, fr, _) in eyes.items()
            },
            "in_front": {e: fr for e, (_, fr, _) in eyes.items()},
            "in_image": {e: inside for e, (_, _, inside) in eyes.items()},
        }
    w, h = robot.camera_for("left").size

    def cell(px: np.ndarray, in_front: bool, inside: bool) -> str:
        if not in_front:
            return "at or behind the lens"
        return fmt_row(px) + ("" if inside else f" (outside the {w}x{h} image)")

    return "\n".join(
        "   ".join(f"{e} {cell(eyes[e][0][i], eyes[e][1][i], eyes[e][2][i])}" for e in eyes)
        for i in range(len(pts))
    )


def _cmd_triangulate(a: argparse.Namespace) -> Any:
    from ..stereo import triangulate

    robot = robot_of(a)
    q, head = state_of(a, robot)
    px = batch(a.input, a.pixels, 4, "xL, yL, xR, yR [px]", "pixels XL YL XR YR")
    left, right = robot.cameras()
    min_angle = math.radians(a.min_angle) if a.min_angle is not None else 1.0 / max(left.f, right.f)
    X = triangulate(
        px[:, :2],
        px[:, 2:],
        robot.placement("cam_left", q, head),
        robot.placement("cam_right", q, head),
        method=a.method,
        camera=left,
        camera_right=right,
        min_angle=min_angle,
    )
    if a.json:
        return {"points": X}
    return "\n".join(fmt_row(x) for x in X)


def _cmd_dynamics(a: argparse.Namespace) -> Any:
    from ..model import Robot

    robot = Robot(a.arm, head=not a.no_head)
    q, head = state_of(a, robot)
    n = robot.model.nv
    x = np.concatenate([q, head])[:n]

    def per_joint(values: list[str] | None, name: str) -> np.ndarray:
        """The arm's six (the head's then 0) or all nine values [deg/s, deg/s^2]."""
        out = np.zeros(n)
        if values is not None:
            k = 6 if len(values) == 6 else n
            out[:k] = np.radians(floats(values, k, name))
        return out

    v, acc = per_joint(a.rates, "--rates"), per_joint(a.acc, "--acc")
    tau = robot.inverse_dynamics(x, v, acc, friction=not a.no_friction)
    parts = {
        "gravity": robot.gravity(x),
        "friction": robot.friction(v) if not a.no_friction else np.zeros(n),
        "torque": tau,
    }
    if a.json:
        return {
            "joints": list(robot.joint_names),
            **{k: list(map(float, v)) for k, v in parts.items()},
        }
    width = max(len(j) for j in robot.joint_names)
    lines = [f"{'joint':<{width}}  {'gravity':>10}  {'friction':>10}  {'torque':>10}   [N m]"]
    for i, j in enumerate(robot.joint_names):
        cells = "  ".join(f"{num(parts[k][i], 4):>10}" for k in ("gravity", "friction", "torque"))
        lines.append(f"{j:<{width}}  {cells}")
    return "\n".join(lines)


#: command -> its handler
COMMANDS = {
    "fk": _cmd_fk,
    "ik": _cmd_ik,
    "loc": _cmd_loc,
    "aim": _cmd_aim,
    "project": _cmd_project,
    "triangulate": _cmd_triangulate,
    "dynamics": _cmd_dynamics,
}


def register(reg: Registry) -> None:
    """Add this group's commands and their arguments to the parser (no units of its own)."""
    sp = reg.add("fk", "joints and head readings to the TOOL Loc and the frame table")
    reg.joints(sp)
    reg.head(sp)
    sp.add_argument("--tool", nargs="+", metavar="V", help="TOOL transform X Y Z O A T")

    sp = reg.add("ik", "a TOOL Loc to every joint solution, with VAL configurations")
    sp.add_argument("loc", nargs="+", help="X Y Z O A T [mm, deg], or TRANS(...)")
    sp.add_argument("--tool", nargs="+", metavar="V", help="TOOL transform X Y Z O A T")
    sp.add_argument("--config", help='keep only e.g. "LEFTY ABOVE NOFLIP"')
    sp.add_argument("--near", nargs=6, metavar="J", help="sort by distance to these joints")

    sp = reg.add("loc", "a Loc to its 4x4 matrix, or a matrix to its Loc")
    sp.add_argument("loc", nargs="*", help="X Y Z O A T [mm, deg], or TRANS(...)")
    sp.add_argument("--matrix", nargs=16, metavar="M", help="16 numbers, row by row")
    sp.add_argument("--input", help="CSV or JSON-lines file (or -): rows of 6 or 16 numbers")

    sp = reg.add("aim", "a LAB point to the head readings that centre it in both cameras")
    reg.joints(sp)
    reg.head(sp, angles=False)
    sp.add_argument("point", nargs=3, help="X Y Z [mm] in LAB")

    sp = reg.add("project", "LAB points to pixels in both cameras")
    reg.joints(sp)
    reg.head(sp)
    sp.add_argument("point", nargs="*", help="X Y Z [mm] in LAB")
    sp.add_argument("--input", help="CSV or JSON-lines file (or -): rows x, y, z [mm]")

    sp = reg.add("triangulate", "pixel pairs to LAB points")
    reg.joints(sp)
    reg.head(sp)
    sp.add_argument("pixels", nargs="*", help="XL YL XR YR [px]")
    sp.add_argument("--input", help="CSV or JSON-lines file (or -): rows xL, yL, xR, yR")
    sp.add_argument("--method", default="pinv", choices=("pinv", "midpoint", "optimal"))
    sp.add_argument(
        "--min-angle",
        type=float,
        metavar="DEG",
        help="rays closer than this to parallel are refused [deg] (default: one pixel, "
        "atan(1/f) = 0.058 deg: below it the depth is not in the images)",
    )

    sp = reg.add("dynamics", "joint torques [N m]: gravity, friction and the inverse dynamics")
    reg.joints(sp)
    reg.head(sp)
    sp.add_argument("--rates", nargs="+", metavar="W", help="joint rates [deg/s] (default 0)")
    sp.add_argument("--acc", nargs="+", metavar="A", help="joint accelerations [deg/s^2]")
    sp.add_argument("--no-head", action="store_true", help="the bare arm: six joints")
    sp.add_argument("--no-friction", action="store_true", help="leave friction out")
