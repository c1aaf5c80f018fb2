"""Reachability and visibility maps over a table (issue: VAL's motions and ik_batch)."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import Loc, Robot, gaze, matrix_from_loc, workspace
from puma_head.exceptions import BadInput, CannotAim, OutsideLimits, Unreachable

from .conftest import random_q

Z_TABLE = {"puma560": 100.0, "puma761": -150.0}  # the sim's table top: 750 mm above the floor
SURVEY = {"puma560": (600.0, 400.0), "puma761": (1000.0, 500.0)}  # y [mm], height [mm]


@pytest.fixture(scope="module", params=["puma560", "puma761"])
def setup(request: pytest.FixtureRequest):
    robot = Robot(request.param)
    z = Z_TABLE[request.param]
    xs = np.arange(-500.0, 500.0, 20.0) + 10
    ys = np.arange(300.0, 1300.0, 20.0) + 10
    tool = workspace.eye_tool(robot, 400.0)
    y_view, height = SURVEY[request.param]
    view = workspace.survey_pose(robot, 0.0, y_view, z, height)
    tmap = workspace.table_map(robot, z, (xs, ys), tool, view=view)
    return robot, z, xs, ys, tool, view, tmap


def assert_seen_from_the_view(robot, point, view, tmap, at) -> None:
    """The map's ``visible`` and ``view_head`` at ``at`` are what ``Robot.aim`` says."""
    try:
        h, ok = robot.aim(point, view), True
    except CannotAim:
        ok = False
    assert tmap.visible[at] == ok
    if ok:
        np.testing.assert_allclose(h, tmap.view_head[at], atol=1e-9)


def test_manipulability_is_det_j(robot: Robot, rng: np.random.Generator) -> None:
    q = random_q(robot, rng, 200)
    w = workspace.manipulability(robot, q)
    for qk, wk in zip(q, w):  # the closed form against Pinocchio's Jacobian, in SI
        assert wk == pytest.approx(gaze.manipulability(robot, qk), rel=1e-9, abs=1e-15)
    # zero at the wrist singularity and at the stretched elbow
    q0 = q[0].copy()
    q0[4] = 0.0
    assert workspace.manipulability(robot, q0) == pytest.approx(0.0, abs=1e-18)
    g = robot.geometry
    q0 = q[1].copy()
    q0[2] = np.arctan2(-g["d4"], g["a3"])  # a3 s3 + d4 c3 = 0: the stretched elbow
    assert workspace.manipulability(robot, q0) == pytest.approx(0.0, abs=1e-12)


def test_the_map_agrees_with_ik_and_aim_point_by_point(setup, rng) -> None:
    robot, z, xs, ys, tool, view, tmap = setup
    assert tmap.reachable.shape == (len(ys), len(xs))
    assert 0.1 < tmap.reachable.mean() < 0.95  # a real boundary crosses the grid
    idx = rng.choice(tmap.reachable.size, 150, replace=False)
    idx = np.concatenate(
        [idx, np.flatnonzero(tmap.reachable)[:20], np.flatnonzero(~tmap.reachable)[:20]]
    )
    for k in idx:
        iy, ix = np.unravel_index(k, tmap.reachable.shape)
        T = workspace.tool_down(xs[ix], ys[iy], z)[0]
        point = T[:3, 3]
        sols = robot.ik(T, tool)
        assert tmap.reachable[iy, ix] == (len(sols) > 0)
        assert tmap.configs[iy, ix] == len(sols)
        if len(sols):
            w = workspace.manipulability(robot, sols)
            assert tmap.manipulability[iy, ix] == pytest.approx(w.max(), rel=1e-12)
            best = tmap.best[iy, ix]
            T_tool = robot.placement("t6", best) @ matrix_from_loc(tool)
            np.testing.assert_allclose(T_tool[:3, 3], point, atol=1e-6)
            # fixation from the reaching pose: aim succeeds and centres the point in both eyes
            head = robot.aim(point, best)
            np.testing.assert_allclose(head, tmap.head[iy, ix], atol=1e-9)
            for eye in ("left", "right"):
                px, front = robot.project(point, best, head, eye, return_mask=True)
                assert front
                np.testing.assert_allclose(px, robot.camera_for(eye).center, atol=1e-6)
        else:
            assert tmap.manipulability[iy, ix] == 0.0 and np.isnan(tmap.best[iy, ix]).all()
        # and from the survey pose
        assert_seen_from_the_view(robot, point, view, tmap, (iy, ix))


def test_a_turned_tool_on_a_calibrated_head_agrees_point_by_point(tmp_path) -> None:
    """The map with a yawed TOOL, and a head with its own offsets and encoder zeros: the
    maps' fixation must use this robot's head, and the TOOL turned as asked."""
    from puma_head import calibration as cb

    p = cb.defaults(Robot("puma761"))
    p.update(altitude_zero=0.02, azimuth_left_zero=-0.015, azimuth_right_zero=0.01)
    p.update(NECK_OFFSET=p["NECK_OFFSET"] + 12.0, LEFT_OFFSET=p["LEFT_OFFSET"] + 5.0)
    none = np.zeros(0, dtype=int)
    cal = cb.Calibration(p, {}, np.zeros((0, 0)), (), 0, 0, np.zeros((0, 2)), none, "puma761", 0, 0)
    robot = cal.robot(tmp_path / "head.yaml")
    assert np.all(robot.head_zeros != 0)
    z, tool, yaw = Z_TABLE["puma761"], workspace.eye_tool(robot, 400.0), 35.0
    xs, ys = np.linspace(-400.0, 400.0, 7), np.linspace(400.0, 1200.0, 7)
    view = workspace.survey_pose(robot, 0.0, 1000.0, z, 500.0)
    m = workspace.table_map(robot, z, (xs, ys), tool, yaw_deg=yaw, view=view)
    assert m.yaw_deg == yaw and m.tool == tuple(tool)
    assert m.both.any() and not m.both.all()  # both cases below
    for iy, ix in np.ndindex(m.reachable.shape):
        T = workspace.tool_down(xs[ix], ys[iy], z, yaw)[0]
        sols = robot.ik(T, tool)
        assert m.configs[iy, ix] == len(sols)
        if len(sols):
            T_tool = robot.placement("t6", m.best[iy, ix]) @ matrix_from_loc(tool)
            np.testing.assert_allclose(T_tool, T, atol=1e-6)  # turned by the yaw, too
            if m.fixatable[iy, ix]:
                head = robot.aim(T[:3, 3], m.best[iy, ix])
                np.testing.assert_allclose(head, m.head[iy, ix], atol=1e-9)
        assert_seen_from_the_view(robot, T[:3, 3], view, m, (iy, ix))


def test_fixation_fails_where_aim_does(setup) -> None:
    """A tool beside the head (beyond its 60 deg azimuth) or at the flange: never fixatable."""
    robot, z, xs, ys, tool, _view, _ = setup
    beside = Loc(tool.x + 800.0, *tool[1:])  # atan(800 / 400) = 63 deg > 60
    for t, reach in ((beside, False), ((0, 0, 0, 90, -90, 0), True)):
        m = workspace.table_map(robot, z + 300, (xs[::5], ys[::5]), t)
        assert not m.fixatable.any() and np.isnan(m.head).all()
        assert not m.both.any()
        assert m.reachable.any() or not reach  # NULLTOOL reaches the table all the same


def test_the_survey_pose_looks_straight_down(setup) -> None:
    robot, z, _xs, _ys, _tool, view, _tmap = setup
    F = robot.placement("flange", view)
    np.testing.assert_allclose(F[:3, 2], [0, 0, -1], atol=1e-9)  # the cameras' z is down
    head = robot.aim((0.0, SURVEY[robot.arm][0], z), view)
    assert abs(head[0]) < 1e-9 and head[1] == pytest.approx(-head[2], abs=1e-9)
    assert not robot.in_collision(view)
    # the best conditioned of the configurations that look down without striking themselves
    tool = workspace.eye_tool(robot, SURVEY[robot.arm][1])
    T = workspace.tool_down(0.0, SURVEY[robot.arm][0], z)[0]
    free = [s.q for s in robot.ik_solutions(T, tool, collision_free=True)]
    every = [s.q for s in robot.ik_solutions(T, tool)]
    w = workspace.manipulability(robot, np.array(free))
    assert len(free) > 1 and w.max() > w.min()  # a real choice
    np.testing.assert_array_equal(view, free[int(np.argmax(w))])
    if len(every) > len(free):  # and one that strikes itself is never taken
        assert all(
            robot.in_collision(q) for q in every if not any(np.array_equal(q, f) for f in free)
        )
    with pytest.raises(
        Unreachable,
        match=rf"unreachable location a survey pose 500 mm above \(0, 5000, {z:g}\): "
        r"out of reach \(.+\)",
    ) as info:
        workspace.survey_pose(robot, 0.0, 5000.0, z, 500.0)
    assert info.value.reason == "out of reach" and info.value.detail


def test_eye_tool_sits_between_the_eyes(robot: Robot) -> None:
    tool = workspace.eye_tool(robot, 300.0)
    q = np.radians([10, -40, 70, 5, 30, 0])
    r2 = Robot(robot.arm, tool=tool)
    p = r2.placement("tool", q)[:3, 3]
    F = robot.placement("flange", q)
    local = F[:3, :3].T @ (p - F[:3, 3])
    g = robot.head_geometry
    np.testing.assert_allclose(local, [(g.left + g.right) / 2, g.neck + g.alt, 300.0], atol=1e-9)
    with pytest.raises(BadInput, match="distance_mm must be positive"):
        workspace.eye_tool(robot, 0.0)
    with pytest.raises(BadInput, match="distance_mm must be finite"):
        workspace.eye_tool(robot, np.nan)
    assert workspace.eye_tool(robot, 0.5).y == 0.5  # any d > 0 (along the cameras' z)
    assert workspace.eye_tool(robot) == workspace.eye_tool(robot, 500.0)  # the default
    # printed as VAL prints it: no 69.85000000000001, and no -0 (A is -0.0 before rounding)
    assert tool == (69.85, 300.0, 214.3, 180.0, 0.0, -90.0) and "-0" not in str(tool)
    assert all(np.copysign(1.0, v) > 0 for v in tool if v == 0)


def test_two_points_are_points_not_a_grid(setup) -> None:
    """A (2, 2) array has len 2 like an (x, y) pair: only a tuple is a grid."""
    robot, z, xs, ys, tool, _view, tmap = setup
    m = workspace.table_map(robot, z, np.array([[xs[3], ys[3]], [xs[9], ys[9]]]), tool)
    assert m.reachable.shape == (2,) and not m.grid
    assert list(m.reachable) == [tmap.reachable[3, 3], tmap.reachable[9, 9]]
    y = SURVEY[robot.arm][0]
    assert workspace.survey_pose(robot, 0.0, y, z) == pytest.approx(
        workspace.survey_pose(robot, 0.0, y, z, 600.0)  # the default height
    )
    assert workspace.survey_pose(robot, 0.0, y, z) != pytest.approx(
        workspace.survey_pose(robot, 0.0, y, z, 650.0)  # which is not any height
    )


def test_points_form_and_summary(setup) -> None:
    robot, z, xs, ys, tool, _view, tmap = setup
    pts = np.column_stack([xs[:7], ys[:7]])
    m = workspace.table_map(robot, z, pts, tool)
    assert m.reachable.shape == (7,) and m.best.shape == (7, 6) and m.visible is None
    for i in range(7):
        assert m.reachable[i] == tmap.reachable[i, i]
    s = tmap.summary()
    assert s == pytest.approx(
        {
            "points": tmap.reachable.size,
            "reachable": tmap.reachable.mean(),
            "fixatable": tmap.fixatable.mean(),
            "visible": tmap.visible.mean(),
            "both": tmap.both.mean(),
            "best_manipulability_m3": tmap.manipulability.max(),
        },
        rel=1e-12,
    )
    assert 0 < s["reachable"] < 1 and s["visible"] > 0 and s["best_manipulability_m3"] > 0
    assert "visible" not in m.summary()
    X, Y = np.meshgrid(xs, ys)
    np.testing.assert_array_equal(
        tmap.points(), np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])
    )
    np.testing.assert_array_equal(m.points(), np.column_stack([xs[:7], ys[:7], np.full(7, z)]))


@pytest.mark.parametrize(
    ("grid", "error", "match"),
    [
        (np.zeros((4, 3)), BadInput, r"xy_grid must be \(x \(Nx,\), y \(Ny,\)\) or points"),
        ((np.zeros((2, 2)), np.zeros(3)), BadInput, "two non-empty 1-D arrays"),
        ((np.array([]), np.zeros(3)), BadInput, "two non-empty 1-D arrays"),
        (np.full((3, 2), np.nan), BadInput, "xy_grid must be finite"),
        ((np.array([0.0, np.inf]), np.zeros(3)), BadInput, "x must be finite"),
        ((np.zeros(3), np.array([np.nan])), BadInput, "y must be finite"),
    ],
)
def test_table_map_bad_grid(robot: Robot, grid, error, match: str) -> None:
    with pytest.raises(error, match=match):
        workspace.table_map(robot, 0.0, grid)


def test_table_map_bad_input(robot: Robot) -> None:
    grid = (np.zeros(2), np.zeros(2))
    with pytest.raises(BadInput, match="z_mm must be finite"):
        workspace.table_map(robot, np.nan, grid)
    with pytest.raises(BadInput, match=r"view must be one set of joints"):
        workspace.table_map(robot, 0.0, grid, view=np.zeros((2, 6)))
    with pytest.raises(OutsideLimits):
        workspace.table_map(robot, 0.0, grid, view=np.full(6, 4.0))
    with pytest.raises(BadInput, match="Table maps need the head"):
        workspace.table_map(Robot(robot.arm, head=False), 0.0, grid)
    with pytest.raises(BadInput, match=r"tool must be one Loc of shape \(6,\), got \(2, 6\)"):
        workspace.table_map(robot, 0.0, grid, np.zeros((2, 6)))
    with pytest.raises(BadInput, match="yaw_deg must be finite"):
        workspace.table_map(robot, 0.0, grid, yaw_deg=np.inf)
    with pytest.raises(BadInput, match="view must be finite"):
        workspace.table_map(robot, 0.0, grid, view=np.full(6, np.nan))
    with pytest.raises(BadInput, match=r"q must have shape \(\.\.\., 6\) \[rad\], got \(5,\)"):
        workspace.manipulability(robot, np.zeros(5))


def test_the_map_plots_and_shows(setup, tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from PIL import Image

    robot, *_rest, tmap = setup
    png = tmap.plot(tmp_path / "map.png")
    img = np.asarray(Image.open(png).convert("RGB")).astype(float)
    assert img.shape[0] > 300 and img.std() > 20  # a picture, not a blank
    pts = workspace.table_map(robot, tmap.z_mm, np.zeros((3, 2)))
    with pytest.raises(BadInput, match="needs a map on a grid"):
        pts.plot(tmp_path / "x.png")


def test_the_scene_colours_each_point_by_what_it_allows(setup, rng) -> None:
    pytest.importorskip("meshcat")
    from dataclasses import replace

    from puma_head.viz import Viewer

    *_rest, real = setup
    # a rigid TOOL makes fixatable the same everywhere: mix all four cases on purpose
    shape = real.reachable.shape
    tmap = replace(real, reachable=rng.random(shape) < 0.5, fixatable=rng.random(shape) < 0.5)
    sent = {}

    class Node:
        def set_object(self, geometry, material):
            sent["geometry"], sent["material"] = geometry, material

    class Fake:
        def __init__(self) -> None:
            self.viewer = {"table_map": Node()}

        def legend(self, entries) -> None:
            sent["legend"] = list(entries)

    Viewer.table_map(Fake(), tmap)  # type: ignore[arg-type]
    pts, colors = sent["geometry"].position.T * 1000.0, sent["geometry"].color.T
    np.testing.assert_allclose(pts, tmap.points(), atol=1e-9)
    reach, fix = tmap.reachable.ravel(), tmap.fixatable.ravel()
    green = np.all(colors == [0.1, 0.7, 0.2], axis=1)
    blue = np.all(colors == [0.15, 0.35, 0.85], axis=1)
    amber = np.all(colors == [0.9, 0.6, 0.0], axis=1)
    np.testing.assert_array_equal(green, reach & fix)
    np.testing.assert_array_equal(blue, reach & ~fix)
    np.testing.assert_array_equal(amber, ~reach & fix)
    grey = np.all(colors == [0.6, 0.6, 0.6], axis=1)
    np.testing.assert_array_equal(grey, ~reach & ~fix)
    assert green.any() and blue.any() and amber.any() and grey.any()
    # the legend: one row a colour, with that colour and its own count of points
    rows = {text.split(" (")[0]: (int(text.split("(")[1].split()[0]), colour)
            for text, colour in sent["legend"]}  # fmt: skip
    assert rows == {
        "reachable and fixatable": (green.sum(), 0x19B233),
        "reachable only": (blue.sum(), 0x2659D8),
        "fixatable only": (amber.sum(), 0xE59900),
        "neither": (grey.sum(), 0x999999),
    }, rows


def test_the_map_is_the_same_in_chunks(setup, monkeypatch: pytest.MonkeyPatch) -> None:
    robot, z, xs, ys, tool, view, whole = setup
    monkeypatch.setattr(workspace, "CHUNK", 7)  # 2500 points in chunks of 7, a last of 1
    chunked = workspace.table_map(robot, z, (xs, ys), tool, view=view)
    for name in ("reachable", "configs", "manipulability", "fixatable", "visible"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name), err_msg=name)
    np.testing.assert_array_equal(chunked.best, whole.best)


def test_the_maps_titles_fit_and_every_legend_row_draws_its_region(
    setup, tmp_path, saved_figures
) -> None:
    """The right title was clipped, and a region that covered the whole grid had a legend row
    with no line (nothing to draw): it is said in the title now. A region's row was a line
    that traced only its inner edge: it is a hatched patch, as the region is drawn."""
    from dataclasses import replace

    *_rest, tmap = setup
    whole = replace(tmap, visible=np.ones_like(tmap.reachable))
    for m in (tmap, whole):
        m.plot(tmp_path / "map.png")
    for fig, m in zip(saved_figures, (tmap, whole)):
        fig.canvas.draw()
        box = fig.bbox
        for ax in fig.axes[::2]:  # the two maps (the others are colour bars)
            t = ax.title.get_window_extent()
            assert box.x0 <= t.x0 and t.x1 <= box.x1 and t.y1 <= box.y1, ax.get_title()
        legend = fig.axes[0].get_legend()
        for handle, text in zip(legend.legend_handles, legend.get_texts()):
            if "J1 axis" in text.get_text():
                assert handle.get_marker() == "+", handle
            else:  # a region: its row is a hatched patch, the area it is (not one edge's line)
                assert handle.get_hatch() in ("//", ".."), (text.get_text(), handle)
        if m.visible is not None and m.visible.all():
            assert "visible from the survey pose: the whole grid" in fig.axes[0].get_title()
            assert not any("visible" in t.get_text() for t in legend.get_texts())
