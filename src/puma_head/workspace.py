"""Where the arm can reach and the head can look: maps over a table, from batched IK.

:func:`table_map` answers, for every point of a grid on a horizontal table at height ``z_mm``:
can the TOOL reach it pointing straight down, in how many configurations, how well
conditioned is the best of them, and can both eyes fixate the point from there. Everything is
computed for the whole grid at once: :meth:`Robot.ik_batch` for the configurations, a closed
form for the manipulability, and the head's closed-form aim for the fixation.

Manipulability is Yoshikawa's w = sqrt(det(J J^T)) = |det J| for the square 6 x 6 Jacobian,
with J in metres and radians, so w is in m^3. |det J| does not depend on the frame or the
reference point, and for the Puma's spherical wrist it factors in closed form:

    |det J| = a2 |X1| |a3 s3 + d4 c3| |s5|

with X1 = a2 c2 - a3 c23 + d4 s23 the wrist centre's reach from the J1 axis (link 1's frame),
zero at the shoulder singularity, the elbow term zero at the stretched elbow, and s5 zero at the
wrist singularity. tests/test_workspace.py checks it against :func:`puma_head.gaze.manipulability`
(Pinocchio's Jacobian, one configuration at a time).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import as_array, blocks, invert
from ._plots import pyplot
from .exceptions import BadInput, Unreachable
from .gaze import manipulability
from .head import aim_from_flange_pose
from .model import Robot
from .records import Loc, loc_from_matrix, matrix_from_loc

#: Points per IK batch in :func:`table_map` (its solutions take 768 bytes a point).
CHUNK = 262_144

__all__ = [
    "TableMap",
    "eye_tool",
    "manipulability",
    "plot_table_map",
    "survey_pose",
    "table_map",
    "tool_down",
]


def tool_down(x: Any, y: Any, z_mm: float, yaw_deg: float = 0.0) -> np.ndarray:
    """TOOL poses (N, 4, 4) [mm] at LAB points (x, y, z_mm), TOOL z pointing down (-Z).

    The TOOL's x axis is LAB x turned by ``yaw_deg`` about LAB z (its y is then -y turned):
    Rz(yaw) Rx(180 deg).
    """
    xs, ys = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    T = np.zeros((xs.size, 4, 4))
    T[:, :3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
    T[:, 0, 3], T[:, 1, 3], T[:, 2, 3], T[:, 3, 3] = xs.ravel(), ys.ravel(), z_mm, 1.0
    return T


def eye_tool(robot: Robot, distance_mm: float = 500.0) -> Loc:
    """A TOOL transform on the cameras' line of sight, ``distance_mm`` ahead of the head.

    Its origin is midway between the two CamAxis points (head at zero), ``distance_mm``
    along FLANGE z, where both eyes look; its axes are FLANGE's, so "TOOL z down" is "the
    cameras look straight down". A relative Loc [mm, deg], for :func:`table_map`.
    """
    d = float(as_array([distance_mm], "distance_mm", (1,))[0])
    if d <= 0.0:
        raise BadInput(f"distance_mm must be positive, got {distance_mm!r}")
    g = robot.head_geometry
    T = _t6_to_flange(robot).copy()
    T[:3, 3] = T[:3, :3] @ np.array([0.5 * (g.left + g.right), g.neck + g.alt, d])
    out = loc_from_matrix(T)
    assert isinstance(out, Loc)
    return Loc(*(round(float(v), 9) + 0.0 for v in out))  # no 69.85000000000001, no -0.0


@dataclass(frozen=True)
class TableMap:
    """A reachability and visibility map over table points (see :func:`table_map`).

    Every map has the grid's shape: (len(y), len(x)) for a grid, (M,) for a list of points.

    Attributes:
        x: [mm] the grid's x values (or the points' x).
        y: [mm] the grid's y values (or the points' y).
        z_mm: [mm] the table's height in LAB.
        tool: the TOOL transform, a relative Loc [mm, deg].
        yaw_deg: [deg] the TOOL's turn about the vertical.
        reachable: the TOOL reaches the point pointing down, within the joint limits.
        configs: how many in-limit configurations do (J6's second turn counted).
        manipulability: [m^3] the best |det J| among them (0 where unreachable).
        best: (..., 6) [rad] the joints of that best configuration (NaN where unreachable).
        fixatable: both eyes can fixate the point from that TOOL pose: the head's aim is
            within its limits and the point in front of both cameras. The head rides on
            the flange, so this holds or fails for every configuration of the pose at once.
        head: (..., 3) [rad] the head angles (encoder readings) that fixate it (NaN where not).
        grid: True for an x-by-y grid, False for a list of points.
        visible: with a ``view`` pose, whether both eyes can fixate the point with the arm
            there; else None.
        view_head: (..., 3) [rad] the head angles that do (NaN where not); else None.

    Note:
        The TOOL is at the point and the head rides on the flange, so the point is the same
        point of FLANGE for every grid point: :attr:`fixatable` is a property of the TOOL,
        the same wherever the arm reaches. :attr:`visible` is the map that varies.
    """

    x: np.ndarray
    y: np.ndarray
    z_mm: float
    tool: tuple[float, ...]
    yaw_deg: float
    reachable: np.ndarray
    configs: np.ndarray
    manipulability: np.ndarray
    best: np.ndarray
    fixatable: np.ndarray
    head: np.ndarray
    grid: bool
    visible: np.ndarray | None = None
    view_head: np.ndarray | None = None

    @property
    def both(self) -> np.ndarray:
        """Reachable and fixatable (and visible from the ``view`` pose, if one was given)."""
        out = self.reachable & self.fixatable
        return np.asarray(out if self.visible is None else out & self.visible)

    def summary(self) -> dict[str, float]:
        """The fractions of the points that are reachable, fixatable and both."""
        n = self.reachable.size
        return {
            "points": float(n),
            "reachable": float(self.reachable.sum() / n),
            "fixatable": float(self.fixatable.sum() / n),
            "both": float(self.both.sum() / n),
            **({} if self.visible is None else {"visible": float(self.visible.sum() / n)}),
            "best_manipulability_m3": float(self.manipulability.max()),
        }

    def points(self) -> np.ndarray:
        """(M, 3) [mm] every point of the map in LAB."""
        if self.grid:
            X, Y = np.meshgrid(self.x, self.y)
            return np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, self.z_mm)])
        return np.column_stack([self.x, self.y, np.full(self.x.size, self.z_mm)])

    def plot(self, path: str | Path) -> Path:
        """A PNG: manipulability where reachable, hatched where both eyes can fixate too."""
        return plot_table_map(self, path)


def _grid(xy_grid: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    if isinstance(xy_grid, tuple) and len(xy_grid) == 2:
        xs = as_array(xy_grid[0], "x", ())
        ys = as_array(xy_grid[1], "y", ())
        if xs.ndim != 1 or ys.ndim != 1 or not xs.size or not ys.size:
            raise BadInput("xy_grid as (x, y) takes two non-empty 1-D arrays [mm]")
        return xs, ys, True
    shape = np.shape(xy_grid) if not isinstance(xy_grid, tuple) else None
    if shape is None or len(shape) != 2 or shape[1] != 2 or not shape[0]:
        raise BadInput(
            f"xy_grid must be (x (Nx,), y (Ny,)) or points (M, 2) [mm], got shape {shape}"
        )
    p = as_array(xy_grid, "xy_grid", (2,))
    return p[:, 0], p[:, 1], False


def table_map(
    robot: Robot,
    z_mm: float,
    xy_grid: Any,
    tool: Any = None,
    *,
    yaw_deg: float = 0.0,
    view: Any = None,
) -> TableMap:
    """Reachability, configurations, manipulability and fixation over a table at ``z_mm``.

    Args:
        robot: the robot, with the head (for fixation).
        z_mm: [mm] the table's height in LAB.
        xy_grid: a tuple ``(x (Nx,), y (Ny,))`` of grid lines [mm], or points (M, 2) [mm].
        tool: the TOOL transform, a relative Loc [mm, deg]; default ``robot.tool``. With
            NULLTOOL the flange sits on the point and nothing is fixatable; :func:`eye_tool`
            puts the TOOL on the cameras' line of sight, so that they look down at it.
        yaw_deg: [deg] the TOOL's turn about the vertical (see :func:`tool_down`).
        view: (6,) [rad] a survey pose of the arm: also map which points both eyes can
            fixate with the arm there (:attr:`TableMap.visible`).

    Returns:
        The :class:`TableMap`.

    Raises:
        BadInput: a grid that is not two 1-D arrays or (M, 2) points, NaN or inf, or a robot
            without the head.
    """
    robot.need_head("Table maps")
    xs, ys, is_grid = _grid(xy_grid)
    z = float(as_array([z_mm], "z_mm", (1,))[0])
    yaw = float(as_array([yaw_deg], "yaw_deg", (1,))[0])
    tool_loc = robot.tool if tool is None else tool
    T_t6_tool = matrix_from_loc(tool_loc)
    if T_t6_tool.ndim != 2:
        raise BadInput(f"tool must be one Loc of shape (6,), got {np.shape(tool_loc)}")
    if is_grid:
        X, Y = np.meshgrid(xs, ys)
        shape: tuple[int, ...] = X.shape
    else:
        X, Y, shape = xs, ys, xs.shape
    T_tool = tool_down(X, Y, z, yaw)
    n = len(T_tool)
    configs = np.empty(n, dtype=np.intp)
    best_w, best_q = np.empty(n), np.empty((n, 6))
    tool_tuple = tuple(float(v) for v in tool_loc)
    for s in blocks(n, CHUNK):  # IK's output is 768 bytes a point: bound it, chunk by chunk
        q, valid = robot.ik_batch(T_tool[s], tool_tuple)
        m = len(q)
        configs[s] = valid.sum(axis=1)
        w = np.where(valid, manipulability(robot, np.where(valid[..., None], q, 0.0)), -1.0)
        k = np.argmax(w, axis=1)
        best_w[s] = np.maximum(w[np.arange(m), k], 0.0)
        best_q[s] = np.where((configs[s] > 0)[:, None], q[np.arange(m), k], np.nan)
    # the head: the point in FLANGE, for the flange of this TOOL pose (any configuration)
    T_lab_flange = T_tool @ invert(T_t6_tool) @ _t6_to_flange(robot)
    points = np.column_stack([X.ravel(), Y.ravel(), np.full(n, z)])
    fix, head = _fixation(robot, T_lab_flange, points)
    visible = view_head = None
    if view is not None:
        q_view = as_array(view, "view", (6,))
        if q_view.ndim != 1:
            raise BadInput(f"view must be one set of joints (6,) [rad], got {q_view.shape}")
        robot.check_limits(q_view)
        F = robot.placement("flange", q_view)
        vis, view_head = _fixation(robot, np.broadcast_to(F, (n, 4, 4)), points)
        visible = vis.reshape(shape)
        view_head = view_head.reshape((*shape, 3))
    return TableMap(
        x=xs,
        y=ys,
        z_mm=z,
        tool=tuple(float(v) for v in tool_loc),
        yaw_deg=yaw,
        reachable=(configs > 0).reshape(shape),
        configs=configs.reshape(shape),
        manipulability=best_w.reshape(shape),
        best=best_q.reshape((*shape, 6)),
        fixatable=fix.reshape(shape),
        head=head.reshape((*shape, 3)),
        grid=is_grid,
        visible=visible,
        view_head=view_head,
    )


def _fixation(robot: Robot, T_lab_flange: np.ndarray, points: np.ndarray) -> tuple[Any, Any]:
    """Whether both eyes can fixate each point (N, 3) [mm] from flange poses (N, 4, 4).

    Aim's own validity is the answer: within the head's limits, and (by construction) in
    front of both lenses. Returns ``(fixatable (N,), head (N, 3) [rad] encoder readings, NaN
    where not)``.
    """
    zeros = robot.head_zeros if robot.zeros_set else None
    head, fix = aim_from_flange_pose(
        T_lab_flange, points, robot.head_geometry, zeros, return_mask=True
    )
    return fix, head


def _t6_to_flange(robot: Robot) -> np.ndarray:
    """(4, 4) [mm] FLANGE in T6: a constant of the description."""
    return np.asarray(robot.relative("flange", "t6", np.zeros(6)))


def survey_pose(
    robot: Robot, x_mm: float, y_mm: float, z_mm: float, height_mm: float = 600.0
) -> np.ndarray:
    """Arm joints (6,) [rad] with both cameras looking straight down at (x, y, z) from above.

    The :func:`eye_tool` at ``height_mm`` is put on the point, pointing down; of the in-limit
    configurations that do not strike themselves the best conditioned is taken.

    Raises:
        Unreachable: no configuration looks down at it from that height.
    """
    T = tool_down(x_mm, y_mm, z_mm)[0]
    tool = eye_tool(robot, height_mm)
    sols = robot.ik_solutions(T, tool, collision_free=True)
    if not sols:  # say what was asked for, not "matrix"
        where = f"a survey pose {height_mm:g} mm above ({x_mm:g}, {y_mm:g}, {z_mm:g})"
        raise Unreachable(where, sols.reason, sols.detail)  # type: ignore[attr-defined]
    qs = np.array([s.q for s in sols])
    return np.asarray(qs[int(np.argmax(manipulability(robot, qs)))])


def plot_table_map(tmap: Any, path: str | Path) -> Path:
    """Plot a :class:`~puma_head.workspace.TableMap` to a PNG.

    Left: the best manipulability [m^3] where the TOOL reaches the table pointing down (white
    where it cannot), with the outline of where both eyes can fixate too. Right: how many
    configurations reach each point.

    Args:
        tmap: the map, on a grid.
        path: the PNG to write.

    Returns:
        The path written.
    """
    if not tmap.grid:
        raise BadInput("plot_table_map needs a map on a grid (xy_grid as (x, y))")
    plt = pyplot()
    x, y = tmap.x / 1000.0, tmap.y / 1000.0
    extent = (x[0], x[-1], y[0], y[-1])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5), constrained_layout=True)
    w = np.ma.masked_where(~tmap.reachable, tmap.manipulability * 1e3)
    im = ax1.imshow(w, origin="lower", extent=extent, cmap="viridis", aspect="equal")
    fig.colorbar(im, ax=ax1, label="best manipulability |det J| [10⁻³ m³]")

    whole: list[str] = []  # what covers the whole grid: said in the title, not the legend

    def region(mask: np.ndarray, color: str, hatch: str, label: str) -> None:
        # an area, hatched, with its edge inside the grid (the grid's own edges bound it too);
        # its legend row is a hatched patch, as the area is, not a line along one edge
        from matplotlib.patches import Patch

        if mask.any() and not mask.all():
            ax1.contourf(
                x, y, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch]
            )
            ax1.contour(x, y, mask.astype(float), levels=[0.5], colors=color, linewidths=1.5)
        if mask.all():  # no edge to draw: said in the title, not the legend
            whole.append(label)
        else:
            patch = Patch(facecolor="none", edgecolor=color, hatch=hatch, linewidth=1.5)
            handles.append((patch, f"{label} ({mask.mean():.0%})"))

    handles: list[tuple[Any, str]] = []
    region(tmap.both, "r", "//", "both: reachable and fixatable")
    if tmap.visible is not None:
        region(tmap.visible, "c", "..", "visible from the survey pose")
    if x[0] <= 0 <= x[-1] and y[0] <= 0 <= y[-1]:
        (axis,) = ax1.plot([0], [0], "k+", ms=12)
        handles.append((axis, "J1 axis"))
    if handles:
        ax1.legend(*zip(*handles), loc="upper right", fontsize=8)
    title = (
        f"TOOL pointing down at z = {tmap.z_mm:.0f} mm\nreachable {tmap.reachable.mean():.0%}, "
        f"reachable and fixatable {tmap.both.mean():.0%}"
    )
    if whole:
        title += "\n" + "; ".join(whole) + ": the whole grid"
    ax1.set_title(title, fontsize=10)
    n = np.ma.masked_where(tmap.configs == 0, tmap.configs)
    im2 = ax2.imshow(n, origin="lower", extent=extent, cmap="magma", aspect="equal")
    fig.colorbar(im2, ax=ax2, label="in-limit configurations")
    ax2.set_title("in-limit configurations\n(J6's second turn counted)", fontsize=10)
    for ax in (ax1, ax2):
        ax.set_xlabel("LAB x [m]")
        ax.set_ylabel("LAB y [m]")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
