"""The Section 15 rig: state, derived transforms, atomic moves, dumps."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import FLANGE_TOOL, JntAng, Loc, Rig
from puma_head.exceptions import BadInput, CannotAim, OutsideLimits, Unreachable
from puma_head.rig import Hand, SetsTool, SimulatedController


class RefusingController:
    """A controller that refuses every move, like a real one would on a fault."""

    mode = "refusing"

    def move_joints(self, q):
        raise Unreachable("joints", "controller refused")

    def move_head(self, head):
        raise Unreachable("head", "controller refused")


class RefusesTheNthNoTool:
    """Refuses the n-th call of any kind (and, with ``after``, every call after it); it has no
    TOOL command (no ``set_tool``: not a ``rig.SetsTool``)."""

    mode = "refusing later"

    def __init__(self, n: int, *, after: bool = False) -> None:
        self.n, self.calls, self.log, self.after = n, 0, [], after

    def _call(self, kind, value):
        self.calls += 1
        if self.calls == self.n or (self.after and self.calls > self.n):
            raise Unreachable(kind, f"controller refused call {self.calls}")
        self.log.append((kind, value))

    def move_joints(self, q):
        self._call("joints", np.array(q))

    def move_head(self, head):
        self._call("head", np.array(head))


class RefusesTheNth(RefusesTheNthNoTool):
    """The same, with a TOOL command (a ``rig.SetsTool``)."""

    def set_tool(self, tool):
        self._call("tool", tool)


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


def _orbit_args(rig: Rig):
    p = rig.flange[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + rig.flange[:3, 3]
    return p, np.radians(np.linspace(0, 30, 7))


@pytest.mark.parametrize("refuse_at", [1, 2, 4, 8])
def test_orbit_is_all_or_nothing_when_the_controller_refuses_midway(refuse_at: int) -> None:
    """The controller takes the TOOL, then steps; refusing any of them changes nothing."""
    ctl = RefusesTheNth(10**9)
    rig = Rig("puma761", controller=ctl)
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p, angles = _orbit_args(rig)
    rig.look_at(p)
    start, tool = rig.q, rig.tool
    before = snapshot(rig)
    ctl.n, ctl.calls, ctl.log = refuse_at, 0, []
    with pytest.raises(Unreachable, match=f"controller refused call {refuse_at}"):
        rig.orbit(p, angles, axis=(1, 0, 0))
    assert_same(before, snapshot(rig))
    # and the controller was taken back: the last arm move it accepted is the start, and the
    # last TOOL it accepted is the old one
    joints = [v for k, v in ctl.log if k == "joints"]
    tools = [v for k, v in ctl.log if k == "tool"]
    if joints:
        np.testing.assert_array_equal(joints[-1], start)
    if len(tools) > 1:
        assert tools[-1] == tool


def test_orbit_without_a_tool_command_steps_back_along_its_path() -> None:
    ctl = RefusesTheNthNoTool(10**9)
    assert not isinstance(ctl, SetsTool) and isinstance(RefusesTheNth(1), SetsTool)
    rig = Rig("puma761", controller=ctl)
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p, angles = _orbit_args(rig)
    rig.look_at(p)
    before = snapshot(rig)
    ctl.n, ctl.calls, ctl.log = 4, 0, []  # steps 1-3 taken, the 4th refused
    with pytest.raises(Unreachable, match="controller refused call 4"):
        rig.orbit(p, angles, axis=(1, 0, 0))
    assert_same(before, snapshot(rig))
    sent = np.array([v for _, v in ctl.log])
    assert len(sent) == 3 + 3  # three steps out, then back through steps 2, 1 and the start
    np.testing.assert_array_equal(sent[3], sent[1])
    np.testing.assert_array_equal(sent[4], sent[0])
    np.testing.assert_array_equal(sent[5], before[0])


def test_a_controller_that_also_refuses_the_way_back() -> None:
    from puma_head.exceptions import ControllerOutOfSync

    ctl = RefusesTheNthNoTool(10**9, after=True)
    rig = Rig("puma761", controller=ctl)
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p, angles = _orbit_args(rig)
    rig.look_at(p)
    before = snapshot(rig)
    ctl.n, ctl.calls, ctl.log = 3, 0, []  # refuses the 3rd step and everything after
    with pytest.raises(ControllerOutOfSync, match=r"refused step 3 of 7, and then the way back"):
        rig.orbit(p, angles, axis=(1, 0, 0))
    assert_same(before, snapshot(rig))


@pytest.mark.parametrize(
    "action",
    [
        lambda r: r.move(JntAng(20, -30, 60, 5, 20, 0)),
        lambda r: r.move(r.robot.loc(np.radians([20, -30, 60, 5, 20, 0]))),
        lambda r: r.move_head(0.1, 0.05, -0.05),
        lambda r: r.set_tool(FLANGE_TOOL),
        lambda r: r.look_at(r.flange[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + r.flange[:3, 3]),
    ],
)
def test_every_operation_is_all_or_nothing_with_a_refusing_controller(action) -> None:
    ctl = RefusesTheNth(10**9)
    rig = Rig("puma761", controller=ctl)
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    before = snapshot(rig)
    ctl.n, ctl.calls = 1, 0
    with pytest.raises(Unreachable, match="controller refused call 1"):
        action(rig)
    assert_same(before, snapshot(rig))
    ctl.n = 10**9
    action(rig)  # and it works once the controller accepts
    assert ctl.log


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


def test_section_15_fields(rig: Rig) -> None:
    """Ca_Focus_Dist, Ca_Fstop, Hd_Nose and Rob_Speed, with the report's focus distance."""
    assert rig.camera.focus_distance == 1340.0 and rig.camera.fstop is None
    np.testing.assert_array_equal(rig.nose, np.zeros(3))
    assert rig.speed == 100.0
    rig.speed = 25
    assert rig.speed == 25.0
    for bad in (0, -5, 150, np.nan):
        with pytest.raises(BadInput, match=r"speed is a percentage in \(0, 100\]|finite"):
            rig.speed = bad
    assert rig.speed == 25.0
    from puma_head import Camera

    with pytest.raises(BadInput, match="focus_distance and fstop must be positive"):
        Camera(focus_distance=-1.0)
    assert Camera(fstop=2.8).fstop == 2.8


def test_set_tool_and_orbit_tell_the_controller_and_mark_the_time(rig: Rig) -> None:
    """The controller hears every TOOL the rig takes (Rob_Set_Tool), in order, and only then
    does the rig mark it modified."""
    tool = Loc(0, 0, 120, 0, 0, 0)
    t0 = dict(rig.modified)
    rig.set_tool(tool)
    assert rig.controller.log[-1] == ("tool", rig.tool) and rig.tool == tool
    assert rig.modified["tool"] > t0["tool"] and rig.modified["joints"] == t0["joints"]
    rig.set_tool(FLANGE_TOOL)
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p = rig.flange[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + rig.flange[:3, 3]
    rig.look_at(p)
    t1 = dict(rig.modified)
    n = len(rig.controller.log)
    _, qs = rig.orbit(p, np.radians([0.0, 5.0, 10.0]), axis=(1, 0, 0))
    sent = rig.controller.log[n:]
    assert sent[0] == ("tool", rig.tool)  # the remote TOOL first, then the path
    np.testing.assert_allclose(rig.loc[:3], p, atol=1e-6)  # TOOL is the remote point
    np.testing.assert_array_equal([q for kind, q in sent[1:]], qs)
    assert rig.modified["tool"] > t1["tool"] and rig.modified["joints"] > t1["joints"]


@pytest.mark.parametrize("path", ["joint", "straight"])
def test_appro_and_depart_send_the_path_asked_for_at_the_rigs_speed(path: str) -> None:
    """APPRO/APPROS and DEPART/DEPARTS: what the controller is sent is motion's path of that
    kind at the rig's SPEED (a straight one keeps TOOL on the line, a joint one does not)."""
    from puma_head import motion

    rig = Rig("puma761")
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    rig.speed = 30
    loc = Loc(*(np.asarray(rig.loc) + [0.0, 0.0, -60.0, 0, 0, 0]))
    q0, n = rig.q, len(rig.controller.log)
    rig.appro(loc, 50.0, path=path)
    want = motion.appro(rig.robot, q0, loc, 50.0, straight=path == "straight", speed=30.0)
    np.testing.assert_array_equal([q for _, q in rig.controller.log[n:]], want.q[1:])
    q1, n = rig.q, len(rig.controller.log)
    rig.depart(40.0, path=path)
    want = motion.depart(rig.robot, q1, 40.0, straight=path == "straight", speed=30.0)
    np.testing.assert_array_equal([q for _, q in rig.controller.log[n:]], want.q[1:])
    other = motion.depart(rig.robot, q1, 40.0, straight=path != "straight", speed=30.0)
    assert len(other.q) != len(want.q) or not np.allclose(other.q, want.q)


def test_the_dump_shows_each_head_angle_and_each_eyes_camera(tmp_path) -> None:
    """Section 15's printout: altitude, then each azimuth, in degrees, each its own; one
    camera line for the report's head, one per eye (with its lens) for a calibrated one."""
    rig = Rig("puma761")
    rig.move_head(np.radians(5.0), np.radians(-7.0), np.radians(9.0))
    text = str(rig)
    assert "Head [deg]    altitude 5.000, azimuth L -7.000, azimuth R 9.000" in text
    assert "  Camera        f = 980.5 px" in text and "lens" not in text
    assert repr(rig) == (
        "Rig(arm='puma761', q_deg=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "
        f"head_deg=[5.0, -7.0, 9.0], tool={rig.tool})"
    )
    from .test_one_robot import two_eyed_head

    path = two_eyed_head(tmp_path)
    cal = Rig("puma761", head_config=path)
    lines = str(cal).splitlines()
    assert lines[0].endswith(f", head {path}")
    left = next(x for x in lines if x.startswith("  Camera L"))
    right = next(x for x in lines if x.startswith("  Camera R"))
    assert "f = 990.0 px" in left and "lens (-0.21, 0.08" in left
    assert "f = 1012.0 px" in right and "lens (-0.16, 0.05" in right


def test_a_rig_starts_with_the_tool_it_is_given() -> None:
    tool = Loc(0, 0, 100, 0, 0, 0)
    rig = Rig("puma761", tool=tool)
    assert rig.tool == tool and rig.robot.tool == tool
    plain = Rig("puma761")
    np.testing.assert_allclose(rig.placement("tool")[:3, 3], plain.placement("tool")[:3, 3]
                               + 100.0 * plain.placement("tool")[:3, 2], atol=1e-9)  # fmt: skip


@pytest.mark.parametrize("target", [JntAng(10, -35, 70, 0, 30, 0), "loc"])
def test_move_sends_the_path_at_the_rigs_speed(target) -> None:
    """MOVE (a JntAng or a Loc) and MOVES: the path sent is motion's at the rig's SPEED."""
    from puma_head import motion

    rig = Rig("puma761")
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    rig.speed = 20
    q0 = rig.q
    if target == "loc":
        target = Loc(*(np.asarray(rig.loc) + [-60.0, 0.0, -40.0, 0, 0, 0]))
        n = len(rig.controller.log)
        rig.move(target, path="straight")
        want = motion.moves(rig.robot, q0, target, speed=20.0)
        np.testing.assert_array_equal([q for _, q in rig.controller.log[n:]], want.q[1:])
        rig.move(JntAng(0, -40, 80, 0, 30, 0))
        q0 = rig.q
    n = len(rig.controller.log)
    rig.move(target)
    want = motion.move(rig.robot, q0, target, speed=20.0)
    np.testing.assert_array_equal([q for _, q in rig.controller.log[n:]], want.q[1:])
    assert len(want.q) > len(motion.move(rig.robot, q0, target, speed=100.0).q)


def test_a_path_is_checked_for_collisions_with_the_head_as_it_is() -> None:
    """A pose where only the turned head strikes the arm (at the head's zero it is clear):
    the rig refuses a path that ends there, naming the sample, and changes nothing."""
    from puma_head import motion
    from puma_head.exceptions import SelfCollision

    rig = Rig("puma761")
    q1 = np.radians([88.0, -176.5, -2.6, 40.9, -63.0, 161.6])
    head = np.radians([4.4, -23.8, -43.2])
    assert rig.robot.in_collision(q1, head)  # the turned head strikes the arm here,
    assert not rig.robot.in_collision(q1, np.zeros(3))  # not at its zero,
    assert not rig.robot.in_collision(np.zeros(6), head)  # nor by itself
    rig.move_head(*head)
    target = JntAng(*np.degrees(q1))
    path = motion.move(rig.robot, rig.q, target)
    assert not any(rig.robot.in_collision(qk, np.zeros(3)) for qk in path.q)  # only the head
    before = snapshot(rig)
    with pytest.raises(SelfCollision, match=r"at sample \d+ of \d+ \(.* s\) of the path"):
        rig.move(target)
    assert_same(before, snapshot(rig))


# ------------------------------------------------------------------------- hand and BASE
def test_the_hand_is_sent_then_recorded_and_a_refusal_changes_nothing() -> None:
    rig = Rig("puma560")
    assert rig.hand == Hand("open")
    t0 = rig.modified["hand"]
    assert rig.set_hand("closed", 12.5) == Hand("closed", 12.5) == rig.hand
    assert rig.controller.log[-1] == ("hand", Hand("closed", 12.5))
    assert rig.modified["hand"] >= t0
    with pytest.raises(BadInput, match="hand state must be one of"):
        rig.set_hand("gripping")
    with pytest.raises(BadInput, match=r"a hand opening is >= 0 mm"):
        rig.set_hand("open", -1.0)
    with pytest.raises(BadInput, match="opening_mm must be finite"):
        rig.set_hand("open", float("nan"))

    class Refuses(SimulatedController):
        def set_hand(self, hand):
            raise RuntimeError("no air")

    rig = Rig("puma560", controller=Refuses())
    with pytest.raises(RuntimeError, match="no air"):
        rig.set_hand("closed")
    assert rig.hand == Hand("open")


def test_base_moves_what_the_rig_reports_not_its_joints() -> None:
    rig = Rig("puma761")
    rig.set_base(100.0, -50.0, 20.0, 90.0)
    assert rig.q.tolist() == [0.0] * 6
    # Tr(100, -50, 20) Rz(90) carries INIT's (650, 190.13, 975) to (100 - 190.13, -50 + 650, 995)
    np.testing.assert_allclose(rig.loc[:3], [100 - 190.13, -50 + 650, 995], atol=1e-9)
    np.testing.assert_allclose(rig.flange[:3, 3], rig.robot.placement("flange", rig.q)[:3, 3])
    rig.set_base()
    np.testing.assert_allclose(rig.loc[:3], [650, 190.13, 975], atol=1e-9)


def test_sync_takes_the_controllers_joints_and_refuses_ones_outside_the_limits() -> None:
    class Reports(SimulatedController):
        def __init__(self, where: JntAng) -> None:
            super().__init__()
            self.at = where

        def where(self) -> JntAng:
            return self.at

    ctl = Reports(JntAng(10, -20, 30, 0, 15, 0))
    rig = Rig("puma560", controller=ctl)
    np.testing.assert_allclose(rig.sync(), [10, -20, 30, 0, 15, 0], atol=1e-12)
    assert rig.trusted
    np.testing.assert_allclose(np.degrees(rig.q), [10, -20, 30, 0, 15, 0])
    ctl.at = JntAng(0, 0, 0, 0, 0, 300)  # J6 past its limit
    with pytest.raises(OutsideLimits, match="j6"):
        rig.sync()
    np.testing.assert_allclose(np.degrees(rig.q), [10, -20, 30, 0, 15, 0])  # unchanged
    assert Rig("puma560").sync() == JntAng(0, 0, 0, 0, 0, 0)  # no where(): the rig's own


@pytest.mark.parametrize("via", ["step", "path"])
def test_a_lost_line_leaves_the_rig_untrusted_until_sync(via: str) -> None:
    """ControllerLost during a motion (a hang-up, a timeout): the rig no longer knows where the
    arm is. Every motion after it is refused before anything is sent, until sync() reads the
    joints back (a DO MOVE was planned from the old pose while the arm stood elsewhere)."""
    from puma_head.exceptions import ControllerLost, ControllerOutOfSync

    class Hangs:  # a line that stops answering; steps only, or a whole path ("path")
        mode = "console"

        def __init__(self) -> None:
            self.lost, self.sent, self.at = False, 0, JntAng(5, -25, 55, 0, 20, 0)

        def _go(self, *args) -> None:
            self.sent += 1
            if self.lost:
                raise ControllerLost("DO MOVE", "no reply in 5.0 s")

        move_joints = _go

        def move_head(self, head) -> None:
            pass

        def where(self) -> JntAng:
            return self.at

    ctl = Hangs()
    if via == "path":
        ctl.move_path = ctl._go
    rig = Rig("puma560", controller=ctl)
    rig.move(JntAng(10, -30, 60, 5, 20, 0))
    assert rig.trusted
    ctl.lost = True
    with pytest.raises(ControllerLost):
        rig.move(JntAng(20, -30, 60, 5, 20, 0))
    assert not rig.trusted
    ctl.lost, ctl.sent = False, 0
    for action in (
        lambda: rig.move(JntAng(0, -20, 40, 0, 10, 0)),
        lambda: rig.move(rig.robot.loc(np.radians([0, -20, 40, 0, 10, 0])), path="straight"),
    ):
        with pytest.raises(ControllerOutOfSync, match=r"line to the controller was lost"):
            action()
    assert ctl.sent == 0  # refused before anything went on the line
    assert rig.sync() == ctl.at and rig.trusted
    rig.move(JntAng(0, -20, 40, 0, 10, 0))  # planned from where the arm really is
    assert ctl.sent > 0


def test_supports_answers_as_isinstance_for_every_capability() -> None:
    """controllers.supports is isinstance's verdict on each capability protocol of methods:
    on the class (then None on an instance does not hide it), set on the instance only,
    missing, or None there; for the simulated controller, a console and plain objects. A
    data member that is None is not there."""
    from puma_head import controllers
    from puma_head.val.console import ValConsole
    from puma_head.val.emulator import Emulator

    caps = [getattr(controllers, n) for n in ("SetsTool", "SetsHand", "MovesPath",
            "MovesTrajectory", "ReportsWhere", "Attaches", "Aborts", "Calibrates")]  # fmt: skip

    class Bare:
        def move_joints(self, q: np.ndarray) -> None: ...

    with_path, none_path, where = Bare(), Bare(), Bare()
    with_path.move_path = lambda qs: None
    none_path.move_path = None
    hidden = SimulatedController()
    hidden.move_path = None  # the class's method is still there: the rig uses the class's
    where.connected_where = (Loc(0, 0, 0, 0, 0, 0), JntAng(0, 0, 0, 0, 0, 0))
    console = ValConsole(Emulator("puma761", clock="virtual"), timeout=5.0)
    objects = [SimulatedController(), console, Bare(), with_path, none_path, where, hidden]
    yes = 0
    for obj in objects:
        for cap in caps:
            assert controllers.supports(obj, cap) == isinstance(obj, cap), (obj, cap)
            yes += isinstance(obj, cap)
    assert controllers.supports(hidden, controllers.MovesPath)
    assert controllers.supports(with_path, controllers.MovesPath)
    assert not controllers.supports(none_path, controllers.MovesPath)
    assert controllers.supports(where, controllers.ConnectedWhere)
    assert not controllers.supports(Bare(), controllers.ConnectedWhere)
    where.connected_where = None  # a data member that is None is not there
    assert not controllers.supports(where, controllers.ConnectedWhere)
    assert 5 < yes < len(objects) * len(caps)  # both answers were given
    console.close()
