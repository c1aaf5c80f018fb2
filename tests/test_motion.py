"""VAL's motions as time-parameterised paths (issue: VAL's motions and ik_batch)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import event, example, given, settings
from hypothesis import strategies as st

from puma_head import JntAng, Loc, Rig, Robot, matrix_from_loc, motion
from puma_head import straight as line_module
from puma_head.exceptions import BadInput, NotRigid, OutsideLimits, SelfCollision, Unreachable

from .conftest import examples, random_q

ARMS = ("puma560", "puma761")


@pytest.fixture(scope="module", params=ARMS)
def arm_robot(request: pytest.FixtureRequest) -> Robot:
    return Robot(request.param)


def within_limits(robot: Robot, traj: motion.Trajectory, speed: float = 100.0) -> None:
    """No sample and no knot exceeds a joint velocity or acceleration limit."""
    vmax, amax, _ = motion.limits(robot, speed)
    _, qd_k, qdd_k = traj.at(traj.knots)
    for qd, qdd in ((traj.qd, traj.qdd), (qd_k, qdd_k)):
        assert np.all(np.abs(qd) <= vmax * (1 + 1e-9)), (np.abs(qd) / vmax).max()
        assert np.all(np.abs(qdd) <= amax * (1 + 1e-9)), (np.abs(qdd) / amax).max()
    assert np.all(traj.q >= robot.lower[:6]) and np.all(traj.q <= robot.upper[:6])
    np.testing.assert_array_equal(traj.qd[[0, -1]], 0.0)  # at rest at both ends
    np.testing.assert_array_equal(traj.qdd[[0, -1]], 0.0)


def consistent(traj: motion.Trajectory) -> None:
    """qd and qdd are the time derivatives of q (central differences at the 1 ms samples).

    Samples within a step of a knot are left out: there the jerk steps, and a central
    difference across it is off by about jerk x dt / 4.
    """
    dt = np.diff(traj.t)
    t = traj.t[1:-1]
    far = np.abs(t[:, None] - traj.knots[None, :]).min(axis=1) > 1.5e-3
    far[-1] = False
    qd_fd = (traj.q[2:] - traj.q[:-2]) / (dt[1:] + dt[:-1])[:, None]
    np.testing.assert_allclose(qd_fd[far], traj.qd[1:-1][far], atol=2e-3 * np.abs(traj.qd).max())
    qdd_fd = (traj.qd[2:] - traj.qd[:-2]) / (dt[1:] + dt[:-1])[:, None]
    np.testing.assert_allclose(qdd_fd[far], traj.qdd[1:-1][far], atol=3e-3 * np.abs(traj.qdd).max())


def random_line(robot: Robot, rng: np.random.Generator, tries: int = 200):
    """A start (well inside the limits, off the wrist singularity) and a MOVES that works."""
    for _ in range(tries):
        q0 = random_q(robot, rng) * 0.7
        if abs(np.sin(q0[4])) < 0.2:
            continue
        loc = robot.loc(q0)
        d = rng.uniform(-120, 120, 3)
        rot = rng.uniform(-15, 15, 3)
        target = Loc(*(np.array(loc[:3]) + d), *(np.array(loc[3:]) + rot))
        try:
            return q0, target, motion.moves(robot, q0, target)
        except Unreachable:
            continue
    raise AssertionError("no reachable line found")


# ------------------------------------------------------------------------ joint moves
def test_move_is_the_straight_line_in_joint_space(arm_robot: Robot, rng) -> None:
    for _ in range(5):
        q0, q1 = random_q(arm_robot, rng), random_q(arm_robot, rng)
        traj = motion.move(arm_robot, q0, q1)
        np.testing.assert_array_equal(traj.q[0], q0)
        np.testing.assert_array_equal(traj.q[-1], q1)
        # every joint at the same fraction of its way at every sample: all start and stop together
        frac = (traj.q - q0) / (q1 - q0)
        np.testing.assert_allclose(frac, frac[:, :1] * np.ones(6), atol=1e-9)
        assert np.all(np.diff(frac[:, 0]) >= -1e-12)  # monotone, no overshoot
        within_limits(arm_robot, traj)
        consistent(traj)
        np.testing.assert_allclose(np.diff(traj.t[:-1]), 1e-3, rtol=1e-9)


def test_a_joint_move_is_time_optimal_for_its_slowest_joint(arm_robot: Robot, rng) -> None:
    """Ruckig's profile: the limiting joint meets its velocity or acceleration limit."""
    vmax, amax, _ = motion.limits(arm_robot)
    q0 = random_q(arm_robot, rng)
    traj = motion.move(arm_robot, q0, random_q(arm_robot, rng))
    peak = max((np.abs(traj.qd) / vmax).max(), (np.abs(traj.qdd) / amax).max())
    assert peak > 0.99


def test_move_to_a_loc_takes_the_nearest_solution_or_the_configuration(robot: Robot) -> None:
    q0 = np.radians([10, -40, 70, 5, 30, 0])
    target = np.radians([25, -50, 90, 10, 40, 20])
    traj = motion.move(robot, q0, robot.loc(target))
    np.testing.assert_allclose(traj.q[-1], target, atol=1e-9)
    other = motion.move(robot, q0, robot.loc(target), config="RIGHTY")
    assert "RIGHTY" in other.config
    assert robot.ik_solutions(robot.loc(other.q[-1]), config="RIGHTY")


def test_speed_stretches_the_same_path_in_time(robot: Robot, rng) -> None:
    q0, target, fast = random_line(robot, rng)
    slow = motion.moves(robot, q0, target, speed=50)
    assert slow.duration == pytest.approx(2 * fast.duration, rel=1e-6)
    joint_fast = motion.move(robot, q0, target)
    joint_slow = motion.move(robot, q0, target, speed=25)
    assert joint_slow.duration == pytest.approx(4 * joint_fast.duration, rel=1e-9)
    q_half, qd_half, _ = slow.at(np.array([slow.duration / 3]))
    q_full, qd_full, _ = fast.at(np.array([fast.duration / 3]))
    np.testing.assert_allclose(q_half, q_full, atol=1e-9)
    np.testing.assert_allclose(qd_half, qd_full / 2, atol=1e-6)
    within_limits(robot, slow, 50)


def test_drive_turns_one_joint(robot: Robot) -> None:
    q0 = np.radians([10, -40, 70, 5, 30, 0])
    traj = motion.drive(robot, q0, 3, -25.0)
    np.testing.assert_allclose(np.degrees(traj.q[-1] - q0), [0, 0, -25, 0, 0, 0], atol=1e-9)
    assert np.all(traj.q[:, [0, 1, 3, 4, 5]] == q0[[0, 1, 3, 4, 5]])
    within_limits(robot, traj)
    lo, hi = np.degrees([robot.lower[1], robot.upper[1]])
    with pytest.raises(
        OutsideLimits,
        match=rf"DRIVE 2, 200 deg: J2 would go to 160\.000 deg, outside \[{lo:.1f}, {hi:.1f}\] deg",
    ) as info:
        motion.drive(robot, q0, 2, 200.0)
    assert info.value.joints == [robot.joint_names[1]]
    words = robot.ik_or_raise(robot.loc(traj.q[-1]), near=traj.q[-1]).config
    assert traj.config == words  # the configuration it ends in
    assert motion.drive(robot, q0, 3, -25.0, speed=50).duration == pytest.approx(2 * traj.duration)
    for bad in (0, 7, 2.0, True):
        with pytest.raises(BadInput, match="VAL's joint number 1 to 6"):
            motion.drive(robot, q0, bad, 5.0)
    with pytest.raises(BadInput, match="change_deg must be finite"):
        motion.drive(robot, q0, 1, float("nan"))
    bare = Robot(robot.arm, head=False)  # the arm alone: no head angles to check
    np.testing.assert_allclose(motion.drive(bare, q0, 3, -25.0).q, traj.q, atol=1e-12)
    with pytest.raises(OutsideLimits, match=r"DRIVE 2, 200 deg: J2 would go to 160\.000 deg"):
        motion.drive(bare, q0, 2, 200.0)


def test_a_move_to_where_the_arm_is_is_one_sample(robot: Robot) -> None:
    q0 = np.radians([10, -40, 70, 5, 30, 0])
    traj = motion.move(robot, q0, q0)
    assert len(traj) == 1 and traj.duration == 0.0
    np.testing.assert_array_equal(traj.q[0], q0)


# ------------------------------------------------------------------------ straight moves
def test_moves_keeps_the_tool_on_the_line_and_the_slerp(arm_robot: Robot, rng) -> None:
    for _ in range(4):
        q0, target, traj = random_line(arm_robot, rng)
        T0, T1 = arm_robot.placement("tool", q0), matrix_from_loc(target)
        dp = T1[:3, 3] - T0[:3, 3]
        w = pin.log3(T0[:3, :3].T @ T1[:3, :3])
        worst_p = worst_r = 0.0
        for q in traj.q:
            T = arm_robot.placement("tool", q)
            s = float((T[:3, 3] - T0[:3, 3]) @ dp / (dp @ dp))
            worst_p = max(worst_p, float(np.linalg.norm(T[:3, 3] - T0[:3, 3] - s * dp)))
            R_slerp = T0[:3, :3] @ pin.exp3(s * w)
            worst_r = max(worst_r, float(np.linalg.norm(pin.log3(R_slerp.T @ T[:3, :3]))))
        assert worst_p < 1e-6  # mm
        assert worst_r < 1e-9  # rad
        np.testing.assert_allclose(arm_robot.placement("tool", traj.q[-1]), T1, atol=1e-9)
        within_limits(arm_robot, traj)
        consistent(traj)


def test_moves_never_changes_configuration(robot: Robot, rng) -> None:
    q0, _target, traj = random_line(robot, rng)
    start = robot.ik_or_raise(robot.loc(q0), near=q0).config
    for q in traj.q[:: max(1, len(traj) // 60)]:
        assert robot.ik_or_raise(robot.loc(q), near=q).config == start
    assert traj.config == start
    steps = np.abs(np.diff(traj.q, axis=0)).max()
    assert steps < np.max(motion.limits(robot)[0]) * 1e-3 * 1.001  # continuous: no jump


def test_moves_with_a_pure_rotation(robot: Robot) -> None:
    q0 = np.radians([10, -40, 70, 5, 30, 0])
    loc = robot.loc(q0)
    traj = motion.moves(robot, q0, Loc(*loc[:3], loc.o, loc.a, loc.t + 40))
    pos = np.array([robot.placement("tool", q)[:3, 3] for q in traj.q])
    assert np.abs(pos - pos[0]).max() < 1e-6
    np.testing.assert_allclose(np.degrees(traj.q[-1][5] - q0[5]), 40.0, atol=1e-6)


def test_a_line_out_of_reach_says_where(arm_robot: Robot) -> None:
    """Straight out from the shoulder: the line leaves the reach where IK says it does."""
    q0 = np.radians([0, -60, 120, 0, 45, 0])
    T0 = arm_robot.placement("tool", q0)
    far = T0.copy()
    far[:3, 3] = T0[:3, 3] + 2000.0 * np.array([1.0, 0.0, 0.0])
    with pytest.raises(Unreachable, match="out of reach") as info:
        motion.moves(arm_robot, q0, far)
    f = info.value.fraction
    assert info.value.reason == "out of reach" and 0 < f < 1
    inside, outside = T0.copy(), T0.copy()
    inside[:3, 3] += (f - 2e-3) * 2000.0 * np.array([1.0, 0.0, 0.0])
    outside[:3, 3] += (f + 1e-9) * 2000.0 * np.array([1.0, 0.0, 0.0])
    assert len(arm_robot.ik(inside)) and not len(arm_robot.ik(outside))


def test_a_line_through_the_wrist_singularity_is_a_configuration_change(robot: Robot) -> None:
    """A TOOL at the wrist centre turned about J5's axis: J5 must pass 0, and MOVES refuses."""
    robot = Robot(robot.arm, tool=Loc(0, 0, -robot.geometry["flange"], 90, -90, 0))
    q0 = np.radians([10, -40, 70, 5, 20, 0])
    q1 = q0.copy()
    q1[4] = np.radians(-20)
    with pytest.raises(Unreachable, match="passes a singularity 0.5") as info:
        motion.moves(robot, q0, robot.placement("tool", q1))
    assert info.value.reason == "configuration change"
    assert info.value.fraction == pytest.approx(0.5, abs=2e-3)
    traj = motion.move(robot, q0, q1)  # a joint move passes it
    np.testing.assert_allclose(traj.q[-1], q1, atol=1e-12)


def test_moves_from_the_wrist_singularity_is_refused(robot: Robot) -> None:
    q0 = np.radians([0, -90, 90, 0, 0, 0])  # READY: J5 = 0
    loc = robot.loc(q0)
    with pytest.raises(Unreachable, match=r"starts at the wrist singularity \(J5 = 0\)"):
        motion.moves(robot, q0, Loc(loc.x, loc.y, loc.z - 100, *loc[3:]))


def test_a_line_that_leaves_the_joint_limits(robot: Robot) -> None:
    q0 = np.radians([150, -40, 70, 5, 30, 0])  # J1 near its +160 deg limit
    T0 = robot.placement("tool", q0)
    R = np.eye(4)
    R[:3, :3] = pin.exp3(np.array([0, 0, np.radians(30)]))  # the TOOL swung 30 deg about LAB z
    with pytest.raises(Unreachable, match="J1 leaves its limits") as info:
        motion.moves(robot, q0, R @ T0)
    assert info.value.reason == "outside joint limits" and 0 < info.value.fraction < 1


# ------------------------------------------------------------------------ APPRO and DEPART
def test_appro_stops_short_along_the_locations_z(robot: Robot) -> None:
    down = Loc(500, 200, 100, 0, 90, 0)  # A = 90: TOOL z points down (-Z)
    q0 = robot.ik_or_raise(Loc(450, 250, 300, 0, 90, 0), near=np.radians([20, -40, 70, 0, 60, 0])).q
    np.testing.assert_allclose(matrix_from_loc(down)[:3, 2], [0, 0, -1], atol=1e-12)
    for straight in (False, True):
        traj = motion.appro(robot, q0, down, 50.0, straight=straight)
        T = robot.placement("tool", traj.q[-1])
        np.testing.assert_allclose(T[:3, 3], [500, 200, 150], atol=1e-9)  # 50 mm above
        np.testing.assert_allclose(T[:3, :3], matrix_from_loc(down)[:3, :3], atol=1e-12)
        assert traj.kind == ("straight" if straight else "joint")
        within_limits(robot, traj)
        slow = motion.appro(robot, q0, down, 50.0, straight=straight, speed=50, dt=2e-3)
        assert slow.duration == pytest.approx(2 * traj.duration, rel=1e-6)  # SPEED 50
        assert len(slow) == pytest.approx(len(traj), abs=2)  # twice as long, half as often
    assert motion.appro(robot, q0, down, 50.0).kind == "joint"  # APPRO, not APPROS
    other = motion.appro(robot, q0, down, 50.0, config="RIGHTY")
    assert "RIGHTY" in other.config and "RIGHTY" not in traj.config


def test_depart_backs_away_along_tool_z(robot: Robot) -> None:
    q0 = np.radians([10, -40, 70, 5, 60, 0])
    T0 = robot.placement("tool", q0)
    for straight in (False, True):
        traj = motion.depart(robot, q0, 80.0, straight=straight)
        T = robot.placement("tool", traj.q[-1])
        np.testing.assert_allclose(T[:3, 3], T0[:3, 3] - 80.0 * T0[:3, 2], atol=1e-9)
        cfg = robot.ik_or_raise(robot.loc(q0), near=q0).config
        assert traj.config == cfg  # the same configuration
        slow = motion.depart(robot, q0, 80.0, straight=straight, speed=50, dt=2e-3)
        assert slow.duration == pytest.approx(2 * traj.duration, rel=1e-6)
        assert len(slow) == pytest.approx(len(traj), abs=2)
    assert motion.depart(robot, q0, 80.0).kind == "joint"
    # and DEPARTS stays on its line
    traj = motion.depart(robot, q0, 80.0, straight=True)
    pos = np.array([robot.placement("tool", q)[:3, 3] for q in traj.q])
    off = (pos - T0[:3, 3]) - np.outer((pos - T0[:3, 3]) @ T0[:3, 2], T0[:3, 2])
    assert np.abs(off).max() < 1e-6


# ------------------------------------------------------------------------ the object and errors
def test_at_evaluates_the_same_path(robot: Robot, rng) -> None:
    _, _, traj = random_line(robot, rng)
    q, qd, qdd = traj.at(traj.t[::50])
    np.testing.assert_allclose(q[1:], traj.q[::50][1:], atol=1e-12)
    np.testing.assert_allclose(qd, traj.qd[::50], atol=1e-9)
    np.testing.assert_allclose(qdd, traj.qdd[::50], atol=1e-9)
    with pytest.raises(BadInput, match=r"times must be within \[0, "):
        traj.at([traj.duration + 0.1])
    joint = motion.move(robot, traj.q[0], traj.q[-1])
    np.testing.assert_allclose(joint.at(joint.t[::7])[0], joint.q[::7], atol=1e-12)


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda r, q: motion.move(r, q, q, speed=0), BadInput, r"speed is a percentage"),
        (lambda r, q: motion.move(r, q, q, speed=101), BadInput, r"speed is a percentage"),
        (lambda r, q: motion.move(r, q, q, dt=0), BadInput, r"dt is a sample period"),
        (lambda r, q: motion.move(r, q, q, speed=float("nan")), BadInput, r"speed must be finite"),
        (lambda r, q: motion.move(r, q, q, speed=10**400), BadInput, r"speed must be numeric"),
        (lambda r, q: motion.move(r, q, q, speed="fast"), BadInput, r"speed must be numeric"),
        (lambda r, q: motion.move(r, q, q, dt=np.inf), BadInput, r"dt must be finite"),
        (
            lambda r, q: motion.move(r, q, q + 0.5, speed=1e-4, dt=1e-6),
            BadInput,
            r"more than 10,000,000 samples at dt = 1e-06 s",
        ),
        (lambda r, q: motion.move(r, q[:5], q), BadInput, r"q_from must"),
        (lambda r, q: motion.move(r, q, np.zeros((2, 6))), BadInput, r"target must be one"),
        (lambda r, q: motion.move(r, q, np.full(6, np.nan)), BadInput, r"must be finite"),
        (lambda r, q: motion.move(r, q, np.full(6, 9.0)), OutsideLimits, r"outside"),
        (lambda r, q: motion.move(r, q, Loc(5000, 0, 0, 0, 0, 0)), Unreachable, "out of reach"),
        (lambda r, q: motion.moves(r, q, JntAng(0, 0, 0, 0, 0, 0)), BadInput, "not a JntAng"),
        (lambda r, q: motion.moves(r, q, np.eye(4) * 2), NotRigid, "target is not homogeneous"),
        (
            lambda r, q: motion.appro(r, q, Loc(500, 0, 0, 0, 90, 0), np.inf),
            BadInput,
            "dist_mm must be finite",
        ),
        (lambda r, q: motion.moves(r, q, np.eye(4)[:3]), BadInput, r"one Loc \(6,\)"),
    ],
)
def test_motion_bad_input(robot: Robot, call, error, match: str) -> None:
    q = np.radians([10, -40, 70, 5, 30, 0])
    with pytest.raises(error, match=match):
        call(robot, q)


# ------------------------------------------------------------------------ the rig
def test_the_rig_moves_along_a_path_and_records_it() -> None:
    rig = Rig("puma560")
    rig.move(JntAng(10, -40, 70, 5, 30, 0))
    assert len(rig.history) == 1 and rig.history[0].kind == "joint"
    loc = rig.loc
    n_log = len(rig.controller.log)
    rig.move(Loc(loc.x + 60, loc.y, loc.z - 40, *loc[3:]), path="straight")
    traj = rig.history[-1]
    assert traj.kind == "straight"
    sent = np.array([v for k, v in rig.controller.log[n_log:] if k == "joints"])
    np.testing.assert_array_equal(sent, traj.q[1:])  # the controller stepped along it
    np.testing.assert_array_equal(rig.q, traj.q[-1])
    np.testing.assert_allclose(rig.loc[:3], (loc.x + 60, loc.y, loc.z - 40), atol=1e-6)
    rig.speed = 50
    rig.drive(6, 30)
    assert rig.history[-1].speed == 50
    rig.depart(30, path="straight")
    rig.appro(Loc(450, 150, 300, 0, 90, 0), 40)
    assert [t.kind for t in rig.history] == ["joint", "straight", "joint", "straight", "joint"]


def test_a_path_through_a_self_collision_is_refused_before_any_motion() -> None:
    rig = Rig("puma761")
    start = JntAng(-82, -2, -43, -94, -88, 230)
    rig.move(start)
    end = rig.q.copy()
    end[3] += np.radians(213)
    robot = rig.robot
    assert not robot.in_collision(rig.q) and not robot.in_collision(end)
    assert any(robot.in_collision(rig.q + f * (end - rig.q)) for f in np.linspace(0, 1, 41))
    n_log, before, n_hist = len(rig.controller.log), rig.q, len(rig.history)
    with pytest.raises(SelfCollision, match=r"at sample \d+ of \d+ \(\d\.\d{3} s\) of the path"):
        rig.drive(4, 213)
    assert len(rig.controller.log) == n_log  # nothing was sent
    np.testing.assert_array_equal(rig.q, before)
    assert len(rig.history) == n_hist


def test_an_unreachable_line_leaves_the_rig_unchanged() -> None:
    rig = Rig("puma560")
    rig.move(JntAng(0, -60, 120, 0, 45, 0))
    before, n_log = rig.q, len(rig.controller.log)
    loc = rig.loc
    with pytest.raises(Unreachable, match="out of reach"):
        rig.move(Loc(loc.x + 2000, *loc[1:]), path="straight")
    np.testing.assert_array_equal(rig.q, before)
    assert len(rig.controller.log) == n_log and len(rig.history) == 1


def test_rig_motion_bad_input() -> None:
    rig = Rig("puma560")
    rig.move(JntAng(0, -60, 120, 0, 45, 0))
    with pytest.raises(BadInput, match="path must be one of 'joint', 'straight'"):
        rig.move(JntAng(0, -60, 120, 0, 45, 10), path="curved")
    with pytest.raises(BadInput, match="takes a Loc, not a JntAng"):
        rig.move(JntAng(0, -60, 120, 0, 45, 10), path="straight")
    with pytest.raises(BadInput, match="keeps its configuration"):
        rig.move(rig.loc, path="straight", config="LEFTY")
    other = motion.move(rig.robot, np.radians([5, -60, 120, 0, 45, 0]), np.zeros(6))
    with pytest.raises(BadInput, match="does not start at the rig's joints"):
        rig.follow(other)
    with pytest.raises(BadInput, match="takes a motion.Trajectory"):
        rig.follow(np.zeros((5, 6)))


# ------------------------------------------------------------------------ meshcat
def test_animate_moves_the_flange_along_the_path(tmp_path, monkeypatch) -> None:
    pytest.importorskip("meshcat")
    from puma_head.viz import Viewer

    robot = Robot("puma560")
    q0 = np.radians([10, -40, 70, 5, 30, 0])
    loc = robot.loc(q0)
    traj = motion.moves(robot, q0, Loc(loc.x - 80, loc.y - 50, loc.z - 60, *loc[3:]))
    scene = Viewer(robot)
    try:
        scene.show(traj.q[0])
        still = len(scene.static_html())
        n = scene.animate(traj, fps=20, trace=False)
        times = np.append(np.arange(0.0, traj.duration, 1 / 20), traj.duration)
        assert n == len(times) > 10
        clips = {p.lower(): c for p, c in scene.animation.clips.items()}
        flange = next(c for p, c in clips.items() if p.endswith("frames/flange"))
        keys = flange.tracks["position"]
        assert keys.frames == list(range(len(times)))
        want = np.array([robot.placement("flange", q)[:3, 3] for q in traj.at(times)[0]]) / 1e3
        np.testing.assert_allclose(np.array(keys.values), want, atol=1e-9)
        # the saved page carries the keyframes (meshcat's page names set_animation anyway)
        html = scene.save_html(tmp_path / "path.html").read_text()
        assert len(html) - still > 2000 * n  # ~3.5 kB a frame; without them ~20 bytes change
        with pytest.raises(BadInput, match="takes a motion.Trajectory or a list of them"):
            scene.animate(traj.q)
        with pytest.raises(BadInput, match="takes a motion.Trajectory or a list of them"):
            scene.animate([])
        # a list plays in turn: the frames of both, the second starting where the first ends
        back = motion.move(robot, traj.q[-1], q0)
        n2 = scene.animate([traj, back], fps=20)
        assert n2 == len(times) + len(np.append(np.arange(0.0, back.duration, 1 / 20), 1))
        clips = {p.lower(): c for p, c in scene.animation.clips.items()}
        keys = next(c for p, c in clips.items() if p.endswith("frames/flange")).tracks["position"]
        np.testing.assert_allclose(keys.values[-1], robot.placement("flange", q0)[:3, 3] / 1e3)
        with pytest.raises(BadInput, match=r"fps must be in \(0, 240\]"):
            scene.animate(traj, fps=0)
        # it plays, once, as soon as it is sent; a path that stands still is one frame
        sent = []
        real = type(scene.viewer).set_animation
        monkeypatch.setattr(
            type(scene.viewer),
            "set_animation",
            lambda self, anim, **kw: (sent.append(kw), real(self, anim, **kw))[1],
        )
        still = motion.move(robot, q0, q0)
        assert still.duration == 0.0 and scene.animate(still) == 1
        assert sent == [{"play": True, "repetitions": 1}]
    finally:
        scene.close()


# ------------------------------------------------------------------------ properties
_ROBOTS = {a: Robot(a) for a in ARMS}


@settings(max_examples=examples(30), deadline=None)
@given(
    st.sampled_from(ARMS),
    st.lists(st.floats(0.0, 1.0), min_size=12, max_size=12),
    st.floats(5.0, 100.0),
)
def test_property_a_joint_move_is_within_its_limits(arm: str, fractions, speed: float) -> None:
    robot = _ROBOTS[arm]
    f = np.asarray(fractions).reshape(2, 6)
    q0, q1 = robot.lower[:6] + f * (robot.upper[:6] - robot.lower[:6])
    traj = motion.move(robot, q0, q1, speed=speed)
    within_limits(robot, traj, speed)
    np.testing.assert_array_equal(traj.q[[0, -1]], [q0, q1])


@settings(max_examples=examples(15), deadline=None)
@given(
    st.sampled_from(ARMS),
    st.lists(st.floats(-0.6, 0.6), min_size=6, max_size=6),
    st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
)
# found by the search: the exact check's ratios were 1 - 1e-9 and the time-scaling factor,
# with its safety margin, just under 1, so a path within its limits was scaled for ever
@example("puma761", [0.0, 0.0, 0.5, 0.5, 0.0, 0.0], [0.0, 0.0, 0.0, -0.25, -0.5, 0.25])
# found by CI's search: a start 3e-7 rad off the stretched elbow, whose closed-form branch the
# solver's snap puts 1.34e-6 rad from it; MOVES refused it as "no IK branch reaches q_from"
@example("puma761", [0.0, 0.0, 1.192092896e-07, 0.0, 0.03125, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
# found by a local search: the exact check's tightest sample moved with each pass's duration
# and stayed a hair above its limit, for ever ("its speed bounds did not converge")
@example("puma761", [0.0, 0.1875, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -0.6875, 0.0, 0.25, 0.0])
def test_property_moves_stays_on_its_line_or_refuses(arm: str, frac, step) -> None:
    """Any MOVES either keeps every limit and ends on its target, or says truly where it
    fails.

    About 30 s: each of the 17 cases plans a whole MOVES (IK at every millisecond of the path,
    and three times more for its derivatives), and a refusal plans two more. Fewer cases would
    not have found the two bugs in the ``@example`` lines above, which the search found.
    """
    robot = _ROBOTS[arm]
    q0 = 0.5 * (robot.lower[:6] + robot.upper[:6]) + np.asarray(frac) * 0.5 * (
        robot.upper[:6] - robot.lower[:6]
    )
    if abs(np.sin(q0[4])) < 0.05:  # the start at the wrist singularity is refused: tested above
        q0[4] = 0.3
    loc = robot.loc(q0)
    d = np.asarray(step)
    target = Loc(*(np.array(loc[:3]) + 150 * d[:3]), *(np.array(loc[3:]) + 20 * d[3:]))
    try:
        traj = motion.moves(robot, q0, target)
    except Unreachable as exc:
        event(f"refused: {exc.reason}")
        assert exc.reason in ("out of reach", "outside joint limits", "configuration change")
        assert 0.0 <= exc.fraction <= 1.0
        # the fraction is the *first* that cannot be passed: the same line stopped short of it
        # is a path, and (for what is geometric: reach and limits) one just past it is not.
        # A configuration change is a jump between the grid's points, which are 1/1000 of the
        # path apart, so a shorter path may pass where this one could not.
        T = line_module.Line(robot.placement("tool", q0), matrix_from_loc(target))
        f = exc.fraction
        if f > 0.02:
            within_limits(robot, motion.moves(robot, q0, T(np.array([f - 0.01]))[0]))
        if exc.reason != "configuration change" and f < 0.99:
            with pytest.raises(Unreachable) as past:
                motion.moves(robot, q0, T(np.array([f + 0.01]))[0])
            assert past.value.reason == exc.reason
        return
    event("a path")
    within_limits(robot, traj)
    np.testing.assert_allclose(
        robot.placement("tool", traj.q[-1]), matrix_from_loc(target), atol=1e-8
    )


def test_a_sample_between_grid_points_that_leaves_a_limit_is_refused(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """J5 peaks at about s = 0.17 on this line, between the grid's points when the grid is
    coarse (0.1 apart): with a limit just under the peak, the samples must refuse the line,
    not clip it onto the limit (which leaves the line)."""
    robot = Robot("puma560")
    q0 = np.radians([61.79, -75.95, 91.03, 18.27, 17.52, -97.09])
    d = np.array([-0.122, 0.294, -0.385, -0.567, -0.787, 0.609])
    loc = robot.loc(q0)
    target = Loc(*(np.array(loc[:3]) + 150 * d[:3]), *(np.array(loc[3:]) + 20 * d[3:]))
    fine = motion.moves(robot, q0, target)  # within the real limits
    j5 = fine.q[:, 4]
    monkeypatch.setattr(line_module, "_GRID", 11)  # grid points 0.1 apart
    line = line_module.Line(robot.placement("tool", q0), matrix_from_loc(target))
    at_grid = line_module.Branch(robot, line, q0).at_s(np.linspace(0.0, 1.0, 11))[:, 4].max()
    assert j5.max() - at_grid > 1e-4  # J5 peaks between two of them
    robot.upper[4] = 0.5 * (j5.max() + at_grid)
    with pytest.raises(Unreachable, match="J5 leaves its limits") as info:
        motion.moves(robot, q0, target)
    assert info.value.loc == target and str(target) in str(info.value)
    assert "J5 leaves its limits" in info.value.detail and f"({info.value.detail})" in str(
        info.value
    )
    assert info.value.reason == "outside joint limits" and 0.1 < info.value.fraction < 0.2


def test_a_move_of_rounding_only_is_a_still_path_not_a_ruckig_error() -> None:
    """A MOVE back to where the arm is, after DRIVE 1, 5 and DRIVE 1, -5, differs by 1e-17 rad:
    ruckig refused to time that profile (its limits divided by the tiny distance)."""
    robot = Robot("puma560")
    q = np.radians([10.0, -40.0, 170.0, 0.0, 50.0, 0.0])
    near = q + np.array([1e-17, 0, 0, 0, 0, 3e-13])
    path = motion.move(robot, q, near)
    assert path.duration == 0.0 and len(path) == 1
    np.testing.assert_array_equal(path.q[0], q)
    assert motion.move(robot, q, q + 1e-9).duration > 0.0


def test_the_grids_derivatives_are_numpys_gradient_to_the_bit(rng) -> None:
    """MOVES' speed bounds start from the branch's differences on its grid: motion's own
    second-order differences are np.gradient's (edge_order=2), at the two ends too."""
    from puma_head import motion

    for n in (3, 4, 1001):
        f = np.cumsum(rng.normal(size=(n, 6)), axis=0)
        h = float(rng.uniform(1e-4, 1.0))
        np.testing.assert_array_equal(
            motion._gradient(f, h), np.gradient(f, h, axis=0, edge_order=2)
        )
