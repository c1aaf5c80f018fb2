"""The Section 15 rig: state, derived transforms, atomic moves, dumps."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import FLANGE_TOOL, JntAng, Loc, Rig
from puma_head.exceptions import BadInput, CannotAim, OutsideLimits, Unreachable


class RefusingController:
    """A controller that refuses every move, like a real one would on a fault."""

    mode = "refusing"

    def move_joints(self, q):
        raise Unreachable("joints", "controller refused")

    def move_head(self, head):
        raise Unreachable("head", "controller refused")


def snapshot(rig: Rig):
    return (
        rig.q.copy(),
        rig.head.copy(),
        rig.tool,
        dict(rig.modified),
        rig.flange.copy(),
        rig.placement("cam_left").copy(),
    )


def assert_same(a, b) -> None:
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


@pytest.fixture
def rig() -> Rig:
    return Rig("puma761")


def test_initial_state_is_figure_1(rig: Rig) -> None:
    assert rig.loc == Loc(650, 190.13, 975, 90, -90, 0)
    assert rig.tool == Loc(0, 0, 0, 90, -90, 0)
    assert rig.jntang == JntAng(0, 0, 0, 0, 0, 0)
    np.testing.assert_allclose(rig.flange[:3, 3], (650, 190.13, 975))


def test_derived_transforms_follow_the_state(rig: Rig) -> None:
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    rig.move_head(0.1, 0.05, -0.05)
    r = rig.robot
    for frame in ("flange", "cam_left", "cam_right", "tool", "t6"):
        np.testing.assert_allclose(rig.placement(frame), r.placement(frame, rig.q, rig.head))
    np.testing.assert_allclose(rig.flange_inv @ rig.flange, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(rig.flange @ rig.campos("left"), rig.camera_pose("left"), atol=1e-9)
    np.testing.assert_allclose(rig.campos_inv("right") @ rig.campos("right"), np.eye(4), atol=1e-12)
    before = rig.flange
    rig.move(JntAng(20, -30, 60, 5, 20, 0))
    assert not np.allclose(before, rig.flange)  # never stale
    rig.set_tool(FLANGE_TOOL)
    np.testing.assert_allclose(rig.placement("tool"), rig.flange, atol=1e-9)
    assert rig.loc == pytest.approx(r.loc(rig.q, FLANGE_TOOL))


def test_move_to_a_loc_takes_the_nearest_solution(rig: Rig) -> None:
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    start = rig.q
    target = rig.robot.loc(start + np.radians([3, 2, -2, 1, 1, 1]))
    q = rig.move(target)
    np.testing.assert_allclose(q, start + np.radians([3, 2, -2, 1, 1, 1]), atol=1e-9)
    assert rig.loc == pytest.approx(target, abs=1e-6)
    rig.move(target, config="RIGHTY")
    assert rig.robot.ik_solutions(rig.loc, near=rig.q)[0].config.startswith("RIGHTY")


def test_timestamps_mark_what_changed(rig: Rig) -> None:
    t0 = dict(rig.modified)
    rig.move_head(0.1, 0, 0)
    assert rig.modified["head"] > t0["head"] and rig.modified["camera"] > t0["camera"]
    assert rig.modified["joints"] == t0["joints"] and rig.modified["tool"] == t0["tool"]
    rig.move(JntAng(5, -30, 60, 0, 20, 0))
    assert rig.modified["joints"] > t0["joints"]


@pytest.mark.parametrize(
    ("action", "error", "match"),
    [
        (lambda r: r.move(Loc(5000, 0, 0, 0, 0, 0)), Unreachable, "out of reach"),
        (lambda r: r.move(JntAng(0, 90, 0, 0, 0, 0)), OutsideLimits, "j2=90.000 deg"),
        (lambda r: r.move((650, 190.13, 975, 90, -90, 0)), BadInput, "takes a Loc or a JntAng"),
        (lambda r: r.move_head(2.0, 0, 0), OutsideLimits, "altitude"),
        (lambda r: r.move_head(0, np.nan, 0), BadInput, "finite"),
        (lambda r: r.look_at(r.flange[:3, 3]), CannotAim, "behind the head"),
        (lambda r: r.set_tool((0, 0, np.inf, 0, 0, 0)), BadInput, "finite"),
        (
            lambda r: r.orbit(
                r.flange[:3, :3] @ (70, -200, 1000.0) + r.flange[:3, 3], np.radians([0, 90, 180])
            ),
            Unreachable,
            "unreachable",
        ),
    ],
)
def test_a_failed_move_changes_nothing(rig: Rig, action, error, match: str) -> None:
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    before = snapshot(rig)
    with pytest.raises(error, match=match):
        action(rig)
    assert_same(before, snapshot(rig))


def test_a_refusing_controller_leaves_the_rig_unchanged() -> None:
    rig = Rig("puma761", controller=RefusingController())
    before = snapshot(rig)
    with pytest.raises(Unreachable, match="controller refused"):
        rig.move(JntAng(10, -30, 60, 5, 20, 0))
    with pytest.raises(Unreachable, match="controller refused"):
        rig.move_head(0.1, 0, 0)
    assert_same(before, snapshot(rig))


def test_look_at_then_locate(rig: Rig, rng: np.random.Generator) -> None:
    rig.move(JntAng(10, -35, 75, 0, 35, 0))
    p = np.array([850.0, 1600.0, 250.0])
    rig.look_at(p)
    pl, pr = rig.project(p)
    np.testing.assert_allclose([pl, pr], 255.0, atol=1e-6)
    np.testing.assert_allclose(rig.locate(pl, pr), p, atol=1e-6)
    pts = p + rng.normal(0, 80, (20, 3))
    pl, pr = rig.project(pts)
    for method in ("pinv", "midpoint", "optimal"):
        np.testing.assert_allclose(rig.locate(pl, pr, method=method), pts, atol=1e-6)


def test_orbit_on_the_rig(rig: Rig) -> None:
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p = rig.flange[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + rig.flange[:3, 3]
    rig.look_at(p)
    head = rig.head
    locs, qs = rig.orbit(p, np.radians(np.linspace(0, 30, 7)), axis=(1, 0, 0))
    assert len(locs) == 7
    np.testing.assert_allclose(rig.q, qs[-1])
    np.testing.assert_array_equal(rig.head, head)
    np.testing.assert_allclose(rig.loc[:3], p, atol=1e-6)  # TOOL is now the remote point
    np.testing.assert_allclose(rig.project(p), 255.0, atol=1e-6)
    assert len(rig.controller.log) >= 7


def test_state_dump(rig: Rig) -> None:
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    text = str(rig)
    for needle in (
        "Rig: puma761, controller 'simulated'",
        "#PPOINT(10, -30, 60, 5, 20, 0)",
        f"Loc           {rig.loc}",
        "TOOL          TRANS(0, 0, 0, 90, -90, 0)",
        "Head [deg]    altitude 0.000",
        "f = 980.5 px",
        "cam_right",
        "Z axis",
        "Modified      joints",
    ):
        assert needle in text
    assert "Rig(arm='puma761'" in repr(rig)


def test_rig_bad_eye(rig: Rig) -> None:
    with pytest.raises(BadInput, match="eye must be one of 'left', 'right', got 'both'"):
        rig.camera_pose("both")
    with pytest.raises(BadInput, match="eye must be one of"):
        rig.campos("both")
