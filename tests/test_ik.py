"""Closed-form inverse kinematics, VAL configurations, TOOL and BASE (issue: VAL & IK)."""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from puma_head import NULLTOOL, Loc, Robot, base_from_val, matrix_from_loc
from puma_head.exceptions import BadInput, OutsideLimits, Unreachable

from .conftest import examples, random_q


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.slow
def test_random_round_trips_recover_the_joints(robot: Robot, rng: np.random.Generator) -> None:
    worst_pos = worst_rot = 0.0
    for q in random_q(robot, rng, 10000):
        loc = robot.loc(q)
        T = matrix_from_loc(loc)
        sols = robot.ik(loc)
        assert len(sols) > 0
        assert np.min(np.abs(sols - q).max(axis=1)) < 1e-6, np.degrees(q)
        for s in sols:
            T_s = robot.placement("tool", s)
            worst_pos = max(worst_pos, float(np.abs(T_s[:3, 3] - T[:3, 3]).max()))
            worst_rot = max(worst_rot, float(np.abs(T_s[:3, :3] - T[:3, :3]).max()))
        assert np.all(sols >= robot.lower[:6] - 1e-12) and np.all(sols <= robot.upper[:6] + 1e-12)
    assert worst_pos < 1e-6
    assert worst_rot < 1e-9


def test_solutions_carry_their_val_configuration(robot: Robot, rng: np.random.Generator) -> None:
    q = np.radians([20, -60, 120, 30, 40, 50])
    sols = robot.ik_solutions(robot.loc(q))
    configs = {s.config for s in sols}
    assert len(configs) >= 4
    for s in sols:
        words = s.config.split()
        assert words[0] in ("LEFTY", "RIGHTY") and words[1] in ("ABOVE", "BELOW")
        assert words[2] == ("FLIP" if s.q[4] < 0 else "NOFLIP")
    for cfg in configs:
        only = robot.ik(robot.loc(q), config=cfg)
        assert len(only) >= 1
        assert all(s.config == cfg for s in robot.ik_solutions(robot.loc(q), config=cfg))


@pytest.mark.parametrize(
    ("jntang", "config"),
    [
        # upper arm raised 60 deg, forearm reaching forward and down: the elbow is above the
        # shoulder-wrist line
        ((0, -60, 150, 0, 30, 0), "LEFTY ABOVE NOFLIP"),
        # the L of JntAng = 0, bent a little: the elbow is below the line to the raised wrist
        ((0, -30, 60, 0, 30, 0), "LEFTY BELOW NOFLIP"),
        ((0, -30, 60, 0, -30, 0), "LEFTY BELOW FLIP"),
        # reaching backward over the shoulder: upper arm up and back, forearm level
        ((150, -120, 30, 0, 30, 0), "RIGHTY ABOVE NOFLIP"),
    ],
)
def test_configuration_words_are_geometric(robot: Robot, jntang, config: str) -> None:
    q = np.radians(jntang)
    sol = robot.ik_or_raise(robot.loc(q), near=q)
    np.testing.assert_allclose(sol.q, q, atol=1e-9)
    assert sol.config == config


def test_nearest_solution_first(robot: Robot, rng: np.random.Generator) -> None:
    for q in random_q(robot, rng, 50):
        sols = robot.ik(robot.loc(q), near=q)
        np.testing.assert_allclose(sols[0], q, atol=1e-6)
        d = np.sum((sols - q) ** 2, axis=1)
        assert np.all(np.diff(d) >= 0)


def test_wrist_singularity_keeps_j4(robot: Robot) -> None:
    q = np.radians([10, -40, 100, 25, 0, 30])
    for j4 in (-0.5, 0.0, 0.7):
        near = q.copy()
        near[3] = j4
        sol = robot.ik_or_raise(robot.loc(q), near=near, config="LEFTY ABOVE")
        assert sol.q[3] == pytest.approx(j4)
        assert sol.q[4] == pytest.approx(0.0, abs=1e-9)
        assert sol.q[3] + sol.q[5] == pytest.approx(q[3] + q[5])
        np.testing.assert_allclose(
            robot.placement("t6", sol.q), robot.placement("t6", q), atol=1e-6
        )


def test_j6_unwraps_within_its_limits(robot: Robot) -> None:
    q = np.radians([0, -45, 60, 0, 45, 100])  # J6 = 100 and 100 - 360 are both within +-266
    cfg = robot.ik_or_raise(robot.loc(q), near=q).config
    sols = robot.ik(robot.loc(q), config=cfg)
    j6 = sorted(np.degrees(sols[:, 5]))
    np.testing.assert_allclose(j6, [-260, 100], atol=1e-6)


def test_stretched_arm_gives_one_elbow_solution(robot: Robot) -> None:
    g = robot.geometry
    # J3 that lines the wrist centre up with the upper arm: the elbow singularity
    q3 = np.pi / 2 + np.arctan2(g["a3"], g["d4"])
    q = np.array([0.0, -0.5, q3, 0.3, 0.4, 0.5])
    sols = robot.ik(robot.loc(q))
    assert np.min(np.abs(sols - q).max(axis=1)) < 1e-6
    dists = np.abs(sols[:, None, :] - sols[None, :, :]).max(axis=2) + np.eye(len(sols))
    assert dists.min() > 1e-9  # no duplicates


def test_five_metres_away_has_no_solution(robot: Robot) -> None:
    loc = Loc(5000, 0, 0, 0, 0, 0)
    assert robot.ik(loc).shape == (0, 6)
    with pytest.raises(
        Unreachable,
        match=r"out of reach \(the wrist centre is (4998|5010)\.\d mm from the shoulder; "
        r"the arm reaches",
    ):
        robot.ik_or_raise(loc)


def test_inside_the_shoulder_offset_is_out_of_reach(robot: Robot) -> None:
    with pytest.raises(Unreachable, match="inside the shoulder offset d3") as info:
        robot.ik_or_raise(Loc(0, 0, 300, 90, -90, 0))
    assert info.value.reason == "out of reach"


def test_reachable_but_outside_joint_limits(robot: Robot, rng: np.random.Generator) -> None:
    # Poses the arm's geometry reaches but its limits forbid: J2 far past its upper limit.
    found = 0
    for _ in range(500):
        q = rng.uniform(-np.pi, np.pi, 6)
        q[1] = rng.uniform(np.radians(60), np.radians(120))
        loc = robot.loc(q)
        if len(robot.ik(loc)) == 0:
            with pytest.raises(Unreachable, match="outside joint limits .a solution exists"):
                robot.ik_or_raise(loc)
            found += 1
    assert found > 0


def test_configuration_not_available(robot: Robot) -> None:
    q = np.radians([0, -60, 120, 0, 30, 0])
    loc = robot.loc(q)
    have = {s.config for s in robot.ik_solutions(loc)}
    missing = {
        f"{a} {b} {c}"
        for a in ("LEFTY", "RIGHTY")
        for b in ("ABOVE", "BELOW")
        for c in ("FLIP", "NOFLIP")
    } - have
    assert missing  # J5 = +30 deg: the LEFTY FLIP wrists fall outside the limits
    with pytest.raises(Unreachable, match="configuration not available"):
        robot.ik_or_raise(loc, config=sorted(missing)[0])
    with pytest.raises(BadInput, match="unknown VAL configuration word"):
        robot.ik(loc, config="LEFTY SIDEWAYS")
    with pytest.raises(BadInput, match="config must be a string of VAL words, got int"):
        robot.ik(loc, config=3)


def test_ik_bad_input(robot: Robot) -> None:
    with pytest.raises(BadInput, match=r"loc must be a Loc \(6,\) or a matrix \(4, 4\)"):
        robot.ik(np.zeros(5))
    with pytest.raises(BadInput, match="loc must be finite"):
        robot.ik((np.nan, 0, 0, 0, 0, 0))
    with pytest.raises(BadInput, match="loc must be six numbers, got \\('a', 0, 0, 0, 0, 0\\)"):
        robot.ik(("a", 0, 0, 0, 0, 0))
    with pytest.raises(BadInput, match=r"near must have shape \(6,\)"):
        robot.ik(robot.loc(np.zeros(6)), near=np.zeros(3))


def test_ik_with_a_remote_tool(robot: Robot, rng: np.random.Generator) -> None:
    tool = Loc(0, -200, 800, 90, -90, 0)  # a point 800 mm beyond the flange
    for q in random_q(robot, rng, 200):
        loc = robot.loc(q, tool=tool)
        sols = robot.ik(loc, tool=tool)
        assert np.min(np.abs(sols - q).max(axis=1)) < 1e-6


def test_base_moves_lab_placements(robot: Robot, rng: np.random.Generator) -> None:
    B = base_from_val(100.0, -50.0, 20.0, 30.0)
    moved = Robot(robot.arm, base=B)
    for q in random_q(robot, rng, 20):
        for frame in ("t6", "flange", "cam_left", "link2", "base_link"):
            np.testing.assert_allclose(
                moved.placement(frame, q), B @ robot.placement(frame, q), atol=1e-9
            )
        loc = moved.loc(q)
        assert np.min(np.abs(moved.ik(loc) - q).max(axis=1)) < 1e-6
    with pytest.raises(BadInput, match="VAL's BASE only rotates about Z"):
        Robot(robot.arm, base=matrix_from_loc((0, 0, 0, 0, 0, 0)))


def test_tool_frame_follows_set_tool(robot: Robot, rng: np.random.Generator) -> None:
    r = Robot(robot.arm)
    q = random_q(r, rng)
    tool = Loc(5, 10, 150, 20, -80, 10)
    r.set_tool(tool)
    np.testing.assert_allclose(
        r.placement("tool", q), r.placement("t6", q) @ matrix_from_loc(tool), atol=1e-9
    )
    assert r.tool == tool
    np.testing.assert_array_equal(r.tool_matrix, matrix_from_loc(tool))  # T_t6_tool, in mm
    np.testing.assert_allclose(r.placement("tool", q), matrix_from_loc(r.loc(q, tool)), atol=1e-9)
    r.set_tool(NULLTOOL)
    np.testing.assert_allclose(r.placement("tool", q), r.placement("t6", q), atol=1e-12)


def test_check_limits(robot: Robot) -> None:
    robot.check_limits(np.zeros(6))
    with pytest.raises(OutsideLimits, match=r"j2=90.000 deg not in \[-225.0, 45.0\]") as info:
        robot.check_limits(np.radians([0, 90, 0, 0, 0, 0]))
    assert info.value.joints == ["j2"]
    with pytest.raises(OutsideLimits, match="altitude"):
        robot.check_limits(np.zeros(6), (2.0, 0, 0))


def test_the_limits_checks_fast_path_decides_as_numpy_does(
    robot: Robot, rng: np.random.Generator
) -> None:
    """Float arrays take a path in Python floats: at, just inside and just past every limit
    (1e-12 rad, the check's tolerance), with NaN and inf, the head's true angles (reading +
    zero) against its limits, it passes or refuses exactly where the numpy path does."""
    robot = Robot(robot.arm)  # a calibrated head: readings are not the true angles
    robot.head_zeros = [0.02, -0.03, 0.01]
    lo, hi = robot.lower, robot.upper
    zeros = robot.head_zeros
    edge = np.concatenate([lo, hi])
    seen = {True: 0, False: 0}
    for _ in range(600):
        x = rng.uniform(lo, hi)
        j = int(rng.integers(0, 9))
        pick = int(rng.integers(0, 6))
        x[j] = [edge[j], edge[9 + j], lo[j] - 1e-12, hi[j] + 1e-12, lo[j] - 3e-12,
                hi[j] + 3e-12][pick]  # fmt: skip
        if rng.uniform() < 0.05:
            x[j] = rng.choice([np.nan, np.inf, -np.inf])
        q, head = x[:6].copy(), x[6:] - zeros
        try:
            robot.check_limits(q, head)
            ok = True
        except (OutsideLimits, BadInput):
            ok = False
        want = bool(np.isfinite(x).all()) and bool(
            ((q >= lo[:6] - 1e-12) & (q <= hi[:6] + 1e-12)).all()
            and ((head + zeros >= lo[6:] - 1e-12) & (head + zeros <= hi[6:] + 1e-12)).all()
        )
        assert ok == want, (j, pick, x[j])
        seen[ok] += 1
    assert min(seen.values()) > 100
    with pytest.raises(BadInput, match="q must be finite"):
        robot.check_limits(np.array([np.nan, 0, 0, 0, 0, 0]))


@pytest.mark.parametrize("slot", [0, 1, 2])
def test_the_bare_arm_refuses_any_head_angle_in_its_limits_check(slot: int) -> None:
    """A bare arm has no head: a non-zero reading in any of the three slots is refused."""
    bare = Robot("puma761", head=False)
    bare.check_limits(np.zeros(6), np.zeros(3))  # zeros are no head angles at all
    head = np.zeros(3)
    head[slot] = 0.1
    with pytest.raises(BadInput, match="head angles need the head, and this is the bare puma761"):
        bare.check_limits(np.zeros(6), head)


# -------------------------------------------------------------- against roboticstoolbox-python
# The fixed map between roboticstoolbox's Puma560 (standard DH, Corke) and VAL's convention here,
# found by exhaustive search over joint signs, quarter-turn offsets and base/tool rotations:
#   rtb.base = Tr(0, 0, -d1)   (our LAB origin is where J1 meets J2)
#   rtb.tool = Tr(0, 0, flange)
#   q_rtb    = q + (180, 180, 180, 0, 0, 180) deg     (every joint sign +1)
# with its link lengths set to ours (its d3 = 0.15005 and d4 = 0.4318 differ from Craig's).
# Its configuration letters map to VAL's words as l/r = LEFTY/RIGHTY, u/d = ABOVE/BELOW, and
# n/f = FLIP/NOFLIP (its "not flipped" wrist has J5 < 0 in VAL's sense).
RTB_OFFSET = np.radians([180.0, 180.0, 180.0, 0.0, 0.0, 180.0])
RTB_WORDS = {"l": "LEFTY", "r": "RIGHTY", "u": "ABOVE", "d": "BELOW", "n": "FLIP", "f": "NOFLIP"}


@pytest.fixture(scope="module")
def rtb_puma(robots: dict[str, Robot]):
    """roboticstoolbox's Puma560 with our lengths, base and tool (the map above)."""
    pytest.importorskip("roboticstoolbox")
    from ._published_dynamics import rtb_puma

    return rtb_puma(robots["puma560"].geometry)


def test_forward_kinematics_matches_roboticstoolbox(rtb_puma, robots, rng) -> None:
    robot = robots["puma560"]
    for q in random_q(robot, rng, 200):
        T = rtb_puma.fkine(q + RTB_OFFSET).A
        T_ours = robot.placement("t6", q)
        np.testing.assert_allclose(T[:3, 3] * 1000, T_ours[:3, 3], atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], T_ours[:3, :3], atol=1e-12)


def _has_in_limit_shift(q: np.ndarray, robot: Robot) -> bool:
    return all(
        any(robot.lower[i] <= q[i] + 2 * np.pi * k <= robot.upper[i] for k in (-1, 0, 1))
        for i in range(6)
    )


def test_ik_returns_the_same_solutions_as_roboticstoolbox(rtb_puma, robots, rng) -> None:
    robot = robots["puma560"]
    for q in random_q(robot, rng, 300):
        T = robot.placement("t6", q)
        T[:3, 3] /= 1000
        ours = robot.ik_solutions(robot.loc(q))
        theirs = set()
        for cfg in ("lun", "luf", "ldn", "ldf", "run", "ruf", "rdn", "rdf"):
            s = rtb_puma.ikine_a(T, cfg)
            assert s.success
            q_val = wrap(s.q - RTB_OFFSET)
            match = [o for o in ours if np.abs(wrap(o.q - q_val)).max() < 1e-6]
            if _has_in_limit_shift(q_val, robot):
                words = " ".join(RTB_WORDS[c] for c in cfg)
                assert match and all(m.config == words for m in match), (cfg, np.degrees(q))
                theirs.add(words)
            else:
                assert not match
        assert {o.config for o in ours} == theirs


_ROBOTS = {a: Robot(a) for a in ("puma560", "puma761")}


def _assert_fk_ik_fk(robot: Robot, q: np.ndarray) -> None:
    """IK of FK(q) contains q, stays inside the limits, and every answer reaches the pose.

    ``near=q`` keeps J4 at the wrist singularity (J5 = 0), where only J4 + J6 is determined.
    """
    T = robot.placement("t6", q)
    sols = robot.ik(robot.loc(q), near=q)
    assert len(sols), f"no solution for in-limit q = {np.degrees(q).tolist()} deg"
    assert np.abs(sols[0] - q).max() < 1e-6, np.degrees(q).tolist()
    assert np.all(sols >= robot.lower[:6]) and np.all(sols <= robot.upper[:6])
    for s in sols:
        T_s = robot.placement("t6", s)
        assert np.abs(T_s[:3, 3] - T[:3, 3]).max() < 1e-6
        assert np.abs(T_s[:3, :3] - T[:3, :3]).max() < 1e-9


@settings(max_examples=examples(200))
@given(st.sampled_from(sorted(_ROBOTS)), st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6))
# found by the random search: the 761's wrist centre on the shoulder singularity with J1 at
# its limit (r^2 - d3^2 ~ 7e-12 mm^2 made J1 2e-8 rad too large, and it was thrown out)
@example("puma761", [1.0, 0.5, 0.5, 0.0, 0.0, 0.0])
def test_ik_property_every_solution_reaches_the_pose(arm: str, fractions) -> None:
    """Hypothesis: for any in-limit joints, IK finds them and every answer reaches the pose."""
    robot = _ROBOTS[arm]
    q = robot.lower[:6] + np.asarray(fractions) * (robot.upper[:6] - robot.lower[:6])
    _assert_fk_ik_fk(robot, q)


def test_the_shrunk_example_is_found_and_clipped_into_the_limits() -> None:
    robot = _ROBOTS["puma761"]
    q = np.radians([160, -90, 90, -110, -100, -266])
    sol = robot.ik_or_raise(robot.loc(q), near=q)
    np.testing.assert_allclose(sol.q, q, atol=1e-9)
    robot.check_limits(sol.q)  # clipped: exactly within, not 1e-9 past


def _box_edges(robot: Robot) -> np.ndarray:
    """Every corner of the joint box, and five points along each of its 192 edges."""
    lo, hi = robot.lower[:6], robot.upper[:6]
    rows = [np.where(bits, hi, lo) for bits in itertools.product((0, 1), repeat=6)]
    for i in range(6):
        for bits in itertools.product((0, 1), repeat=5):
            corner = np.where(np.insert(np.array(bits), i, 0), hi, lo)
            for f in (0.1, 0.3, 0.5, 0.7, 0.9):
                q = corner.copy()
                q[i] = lo[i] + f * (hi[i] - lo[i])
                rows.append(q)
    return np.array(rows)


def _at_one_limit(robot: Robot, rng: np.random.Generator, n: int = 40) -> np.ndarray:
    """Each joint exactly at each of its limits, the others random."""
    rows = []
    for i in range(6):
        for bound in (robot.lower[i], robot.upper[i]):
            q = random_q(robot, rng, n)
            q[:, i] = bound
            rows.append(q)
    return np.concatenate(rows)


def _wrist_straight(robot: Robot, rng: np.random.Generator, n: int = 200) -> np.ndarray:
    q = random_q(robot, rng, n)
    q[:, 4] = 0.0
    q[: n // 4, 3] = robot.lower[3]  # J4 at a limit too
    q[n // 4 : n // 2, 5] = robot.upper[5]
    return q


def _elbow_stretched(robot: Robot, rng: np.random.Generator, n: int = 200) -> np.ndarray:
    g = robot.geometry
    q = random_q(robot, rng, n)
    q[:, 2] = np.pi / 2 + np.arctan2(g["a3"], g["d4"])  # wrist centre in line with the upper arm
    q[: n // 4, 1] = robot.lower[1]
    q[n // 4 : n // 2, 1] = robot.upper[1]
    return q[(q[:, 2] >= robot.lower[2]) & (q[:, 2] <= robot.upper[2])]


def _on_shoulder_circle(robot: Robot, rng: np.random.Generator, n: int = 400) -> np.ndarray:
    """The wrist centre on the shoulder-offset circle (u = 0: LEFTY and RIGHTY meet).

    In link 1's frame the wrist centre's reach is a2 c2 - a3 c23 + d4 s23; set it to 0.
    """
    g = robot.geometry
    L, off = np.hypot(g["a3"], g["d4"]), np.arctan2(g["a3"], g["d4"])
    q = random_q(robot, rng, n)
    q[: n // 8, 0] = robot.upper[0]
    q[n // 8 : n // 4, 0] = robot.lower[0]
    # and the wrist in a corner of its limits, where J1's rounding would push it out
    corner = rng.integers(0, 2, (n // 2, 3)).astype(bool)
    q[: n // 2, 3:] = np.where(corner, robot.upper[3:6], robot.lower[3:6])
    v = -g["a2"] * np.cos(q[:, 1]) / L
    q, v = q[np.abs(v) <= 1], v[np.abs(v) <= 1]
    rows = []
    for branch in (np.arcsin(v), np.pi - np.arcsin(v)):  # d4 s23 - a3 c23 = L sin(q23 - off)
        qb = q.copy()
        q3 = (branch + off - qb[:, 1] + np.pi) % (2 * np.pi) - np.pi
        qb[:, 2] = np.where(q3 < robot.lower[2], q3 + 2 * np.pi, q3)
        rows.append(qb[(qb[:, 2] >= robot.lower[2]) & (qb[:, 2] <= robot.upper[2])])
    return np.concatenate(rows)


def _t6_on_the_j1_axis(robot: Robot, rng: np.random.Generator, n: int = 100) -> np.ndarray:
    """Joints that put T6's origin on the J1 axis (x = y = 0), found by IK itself.

    Only an arm whose flange is longer than its shoulder offset d3 can do it (the 761); the
    560's wrist centre would have to come inside d3, which IK says.
    """
    g = robot.geometry
    if g["flange"] < g["d3"]:
        with pytest.raises(Unreachable, match="inside the shoulder offset d3"):
            robot.ik_or_raise(Loc(0.0, 0.0, 500.0, 0.0, 0.0, 0.0))
        n = 0
    rows = []
    for _ in range(n):
        z = rng.uniform(200, 900)
        o, a, t = rng.uniform(-180, 180), rng.uniform(-89, 89), rng.uniform(-180, 180)
        rows += list(robot.ik(Loc(0.0, 0.0, z, o, a, t)))
    return np.array(rows).reshape(-1, 6)


@pytest.mark.parametrize(
    "family",
    [
        "box_edges",
        "at_one_limit",
        "wrist_straight",
        "elbow_stretched",
        "on_shoulder_circle",
        "t6_on_the_j1_axis",
    ],
)
def test_ik_finds_every_in_limit_configuration_at_the_edges(
    robot: Robot, rng: np.random.Generator, family: str
) -> None:
    """Deterministic: the corners, edges and singularities where the random search is lucky."""
    make = {
        "box_edges": lambda: _box_edges(robot),
        "at_one_limit": lambda: _at_one_limit(robot, rng),
        "wrist_straight": lambda: _wrist_straight(robot, rng),
        "elbow_stretched": lambda: _elbow_stretched(robot, rng),
        "on_shoulder_circle": lambda: _on_shoulder_circle(robot, rng),
        "t6_on_the_j1_axis": lambda: _t6_on_the_j1_axis(robot, rng),
    }[family]
    qs = make()
    assert len(qs) >= (0 if family == "t6_on_the_j1_axis" and robot.arm == "puma560" else 40)
    for q in qs:
        _assert_fk_ik_fk(robot, q)


def test_base_and_tool_bad_input(robot: Robot) -> None:
    from puma_head.exceptions import NotRigid

    sheared = np.eye(4)
    sheared[0, 1] = 0.2
    with pytest.raises(NotRigid, match="base is not rigid"):
        Robot(robot.arm, base=sheared)
    with pytest.raises(BadInput, match=r"base must have shape \(4, 4\)"):
        Robot(robot.arm, base=np.stack([np.eye(4)] * 2))
    r = Robot(robot.arm)
    with pytest.raises(BadInput, match=r"tool must be one Loc of shape \(6,\)"):
        r.set_tool(np.zeros((2, 6)))
    with pytest.raises(BadInput, match=r"tool must be one Loc of shape \(6,\)"):
        r.ik(r.loc(np.zeros(6)), tool=np.zeros((2, 6)))


# ------------------------------------------------------------------ the solver on its own
def _solve(robot: Robot, q: np.ndarray, **kw):
    """ik.solve for FK(q), T6 in the base frame (rows of a 3x4)."""
    from puma_head import ik

    g = robot.geometry
    T = robot.placement("t6", q)[:3].tolist()
    return ik.solve(T, g["a2"], g["a3"], g["d3"], g["d4"], g["flange"], **kw)


def _same_pose(robot: Robot, a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(robot.placement("t6", a) - robot.placement("t6", b)).max() < 1e-6)


def test_without_limits_every_branch_gives_its_eight_solutions(
    robot: Robot, rng: np.random.Generator
) -> None:
    """No limits: eight geometric solutions, each angle in [-pi, pi), the original among them."""
    for q in rng.uniform(-np.pi, np.pi, (300, 6)):
        sols, reachable, _ = _solve(robot, q, q4_ref=q[3])
        assert reachable and len(sols) == 8
        Q = np.array([s for s, _ in sols])
        assert np.all(Q >= -np.pi - 1e-12) and np.all(Q < np.pi + 1e-12)
        assert np.min(np.abs(wrap(Q - q)).max(axis=1)) < 1e-6
        assert all(_same_pose(robot, s, q) for s in Q)
        assert len({w for _, w in sols}) == 8  # every VAL configuration once


def test_the_wrist_folded_back_and_the_elbow_folded_back(robot: Robot) -> None:
    """J5 = 180 deg (the other wrist singularity) and the elbow folded onto the upper arm:
    branches the joint limits never reach, exact without them."""
    g = robot.geometry
    folded = np.pi / 2 + np.arctan2(g["a3"], g["d4"]) - np.pi
    for q in (
        np.array([0.3, -0.4, 0.9, 0.5, np.pi, -0.7]),  # J5 = 180
        np.array([0.3, -0.4, folded, 0.5, 0.6, -0.7]),  # elbow folded: one elbow
    ):
        sols, _, _ = _solve(robot, q, q4_ref=q[3])
        Q = np.array([s for s, _ in sols])
        assert np.min(np.abs(wrap(Q - q)).max(axis=1)) < 1e-6, np.degrees(q)
        assert all(_same_pose(robot, s, q) for s in Q)
        dup = np.abs(wrap(Q[:, None] - Q[None])).max(axis=2) + np.eye(len(Q))
        assert dup.min() > 1e-9  # no solution twice
    assert len(_solve(robot, np.array([0.3, -0.4, folded, 0.5, 0.6, -0.7]))[0]) == 4


def test_joint_senses_negate_the_joints(robot: Robot, rng: np.random.Generator) -> None:
    """A joint whose YAML sense is -1 returns minus the right-handed angle, for every joint."""
    for i in range(6):
        sense = [1.0] * 6
        sense[i] = -1.0
        for q in rng.uniform(-3.0, 3.0, (20, 6)):
            plus = np.array([s for s, _ in _solve(robot, q, q4_ref=q[3])[0]])
            minus = np.array([s for s, _ in _solve(robot, q, q4_ref=-q[3], sense=sense)[0]])
            flip = np.where(np.arange(6) == i, -1.0, 1.0)
            np.testing.assert_allclose(
                wrap(np.sort(minus * flip, axis=0)), wrap(np.sort(plus, axis=0)), atol=1e-9
            )


def test_a_joint_a_hair_past_its_limit_is_clipped_onto_it(robot: Robot) -> None:
    q = np.radians([20.0, -60.0, 120.0, 30.0, 40.0, 50.0])
    lo, hi = [-3.0] * 6, [3.0] * 6  # less than a turn: no other turn can stand in
    for i, side in ((0, "lo"), (5, "hi"), (4, "hi"), (1, "lo")):
        lo_i, hi_i = list(lo), list(hi)
        if side == "lo":
            lo_i[i] = q[i] + 5e-10  # q is 5e-10 rad below the lower limit: within LIMIT_TOL
        else:
            hi_i[i] = q[i] - 5e-10
        sols = [s for s, _ in _solve(robot, q, q4_ref=q[3], lo=lo_i, hi=hi_i)[0]]
        near = min(sols, key=lambda s: np.abs(wrap(np.array(s) - q)).max())
        assert near[i] == (lo_i[i] if side == "lo" else hi_i[i])  # exactly on the limit
        # and 1e-8 rad past it is out
        if side == "lo":
            lo_i[i] = q[i] + 1e-8
        else:
            hi_i[i] = q[i] - 1e-8
        sols = [s for s, _ in _solve(robot, q, q4_ref=q[3], lo=lo_i, hi=hi_i)[0]]
        assert all(np.abs(wrap(np.array(s) - q)).max() > 1e-9 for s in sols)


def test_out_of_reach_says_the_arms_reach(robots: dict[str, Robot]) -> None:
    for arm, span in (("puma761", "50.0 to 1250.0 mm"), ("puma560", "1.7 to 865.3 mm")):
        with pytest.raises(Unreachable, match=f"the arm reaches {span}"):
            robots[arm].ik_or_raise(Loc(5000, 0, 0, 0, 0, 0))


def test_a_straight_wrist_is_noflip(robot: Robot) -> None:
    """VAL's FLIP is J5 < 0: at J5 = 0 exactly the wrist is NOFLIP."""
    q = np.radians([10, -40, 100, 25, 0, 30])
    sols = robot.ik_solutions(robot.loc(q), near=q)
    straight = [s for s in sols if abs(s.q[4]) < 1e-12]
    assert straight and all(s.config.endswith("NOFLIP") for s in straight)


# ------------------------------------------------------------- the compiled one-pose solver
def _families(robot: Robot, rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {
        "random": random_q(robot, rng, 300),
        "box_edges": _box_edges(robot),
        "at_one_limit": _at_one_limit(robot, rng),
        "wrist_straight": _wrist_straight(robot, rng),
        "elbow_stretched": _elbow_stretched(robot, rng),
        "on_shoulder_circle": _on_shoulder_circle(robot, rng),
        "t6_on_the_j1_axis": _t6_on_the_j1_axis(robot, rng),
    }


def _same_but_for_ties(got, want, near: np.ndarray) -> None:
    """The same solutions and words, both sorted by distance from ``near``: where two are as
    near (J6 a half turn away either way), rounding decides their order in each."""
    assert len(got) == len(want)
    rest = list(want)
    for q, words in got:
        match = [
            k
            for k, (w, ww) in enumerate(rest)
            if ww == words and np.abs(np.subtract(q, w)).max() < 1e-12
        ]
        assert match, (q, words)
        rest.pop(match[0])
    d = [float(np.sum((np.array(q) - near) ** 2)) for q, _ in got]
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(d))


def test_the_compiled_one_pose_solver_is_solve_on_every_edge_family(
    robot: Robot, rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With numba loaded, Robot.ik and ik_solutions take the compiled kernel: the same
    solutions (to 1e-12 rad), the same VAL words, in the same order, as the Python solve,
    with ``near`` choosing J4 at the wrist singularity in both."""
    pytest.importorskip("numba")
    from puma_head import _kernels, ik

    if not _kernels.have_numba():
        pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    assert _kernels.ik_one() is not None
    checked = 0
    for family, qs in _families(robot, rng).items():
        for q in qs:
            loc = robot.loc(q)
            got = ik.compiled_q(robot, np.array(loc), NULLTOOL)
            assert got is not None, (family, q)  # the kernel answered: in-limit q solves
            got_s = robot.ik_solutions(loc, near=q)
            with monkeypatch.context() as m:
                m.setattr(_kernels, "ik_one", lambda: None)
                want = robot.ik(np.array(loc))
                want_s = robot.ik_solutions(loc, near=q)
            assert got.shape == want.shape, family
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=family)
            _same_but_for_ties(got_s, want_s, q)
            checked += 1
    assert checked > 1000


def test_a_tool_pose_with_a_tool_and_a_base_is_solved_compiled_as_in_python(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A MOVE's target as VAL plans it, a (4, 4) TOOL pose with a TOOL and a BASE in force:
    the compiled solver (on T6's rows) gives solve's solutions and words, to 1e-12 rad, and
    the same refusal reasons where there are none."""
    pytest.importorskip("numba")
    from puma_head import _kernels

    if not _kernels.have_numba():
        pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    robot = Robot("puma560")
    robot.set_tool(Loc(5, -10, 120, 20, 80, 30))
    c, s_ = np.cos(0.3), np.sin(0.3)
    robot.set_base(np.array([[c, -s_, 0, 100], [s_, c, 0, -50], [0, 0, 1, 20], [0, 0, 0, 1.0]]))
    assert _kernels.ik_one() is not None
    from puma_head import ik

    python_solves = []
    solve = ik.solve
    monkeypatch.setattr(ik, "solve", lambda *a: python_solves.append(1) or solve(*a))
    checked = 0
    for _ in range(300):
        q = rng.uniform(robot.lower[:6], robot.upper[:6])
        T = robot.placement("tool", q)
        if rng.uniform() < 0.1:
            T[:3, 3] += [3000.0, 0, 0]  # out of reach
        for config in (None, "RIGHTY BELOW"):
            before = len(python_solves)
            got = robot.ik_solutions(T, robot.tool, near=q, config=config)
            if T[0, 3] < 2000.0:  # reachable: the kernel answered, not the Python solver
                assert len(python_solves) == before
            with monkeypatch.context() as m:
                m.setattr(_kernels, "ik_one", lambda: None)
                want = robot.ik_solutions(T, robot.tool, near=q, config=config)
            _same_but_for_ties(got, want, q)
            assert (got.reason, got.detail) == (want.reason, want.detail)
            checked += bool(got)
    assert checked > 200


def test_one_branch_compiled_is_numpys_branches_on_every_edge_family(
    robot: Robot, rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A straight path's IK, branch by branch: the compiled kernel gives ik.branches' angles
    (to 1e-12 rad, wrapped) and its existence, exactly, for each branch and for all (-1), on
    the poses where the closed form has its edges (singular wrist, stretched elbow, the
    shoulder circle), as numpy does with the kernel away."""
    pytest.importorskip("numba")
    from puma_head import _kernels, ik

    if not _kernels.have_numba():
        pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    assert _kernels.branch() is not None
    p = robot.ik_params
    args = (*p.lengths, p.sense)
    qs = np.concatenate(list(_families(robot, rng).values()))
    T6 = np.stack([robot.base_inv @ robot.placement("t6", q) for q in qs])
    T6 = np.concatenate([T6, T6[:5] * np.array([1, 1, 1, 40.0])[None, None, :]])  # out of reach
    ref_q, ref_ok, _ = ik.branches(T6, *args)
    assert ref_ok.any(axis=1).sum() > 1000 and not ref_ok[-5:].any()
    for b in range(8):
        q, ok = ik.one_branch(T6, *args, b)
        np.testing.assert_array_equal(ok, ref_ok[:, b], err_msg=f"branch {b}")
        d = (q - ref_q[:, b] + np.pi) % (2 * np.pi) - np.pi
        assert np.abs(d[ok]).max() < 1e-12, b
    q_all, ok_all = ik.one_branch(T6, *args, -1)
    np.testing.assert_array_equal(ok_all, ref_ok)
    d = (q_all - ref_q + np.pi) % (2 * np.pi) - np.pi  # every branch in its own slot
    assert q_all.shape == ref_q.shape and np.abs(d[ok_all]).max() < 1e-12
    with monkeypatch.context() as m:  # numpy alone: the same arrays as branches' own
        m.setattr(_kernels, "branch", lambda: None)
        for b in (0, 5):
            q, ok = ik.one_branch(T6, *args, b)
            np.testing.assert_array_equal(q[ok], ref_q[ok, b])
            np.testing.assert_array_equal(ok, ref_ok[:, b])


def test_the_compiled_path_refuses_and_explains_as_the_python_path(robot: Robot) -> None:
    """Its checks are the Python path's: NaN or inf, out of reach, outside the limits."""
    pytest.importorskip("numba")
    from puma_head import _kernels, ik

    if not _kernels.have_numba():
        pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    kernel = _kernels.ik_one()
    q, codes, params = np.empty((16, 6)), np.empty(16, dtype=np.uint8), ik._packed(robot.ik_params)
    far = np.array([5000.0, 0.0, 0.0, 90.0, -90.0, 0.0])
    assert kernel(np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0]), params, 0.0, q, codes) == -2
    assert kernel(np.array([0.0, 0.0, 0.0, 0.0, np.inf, 0.0]), params, 0.0, q, codes) == -2
    assert kernel(far, params, 0.0, q, codes) == -1
    for bad in ([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0], (0.0, 0.0, 0.0, 0.0, 0.0, np.inf)):
        with pytest.raises(BadInput, match="loc must be finite"):
            robot.ik(np.array(bad) if isinstance(bad, list) else bad)
    with pytest.raises(BadInput, match="loc must be six numbers"):
        robot.ik((0.0, 0.0, "x", 0.0, 0.0, 0.0))
    assert robot.ik(far).shape == (0, 6)
    with pytest.raises(Unreachable, match="out of reach"):
        robot.ik_or_raise(far)
    # poses the geometry reaches and the limits forbid (J2 far past its upper limit): the
    # kernel finds none (0, not -1), and the Python path says why
    rng = np.random.default_rng(23)
    found = 0
    for _ in range(300):
        q_far = rng.uniform(-np.pi, np.pi, 6)
        q_far[1] = rng.uniform(np.radians(60), np.radians(120))
        loc = np.array(robot.loc(q_far))
        if kernel(loc, params, 0.0, q, codes) == 0:
            assert robot.ik(loc).shape == (0, 6)
            with pytest.raises(Unreachable, match="outside joint limits .a solution exists"):
                robot.ik_or_raise(loc)
            found += 1
    assert found > 10


def test_with_a_tool_or_a_base_the_compiled_path_stands_aside(
    robot: Robot, rng: np.random.Generator
) -> None:
    """The one-pose kernel solves T6 for NULLTOOL and no BASE only: with numba loaded, a TOOL
    or a BASE still reaches its pose (a kernel taken there would solve the wrong pose)."""
    pytest.importorskip("numba")
    from puma_head import _kernels, ik

    if not _kernels.have_numba():
        pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    assert _kernels.ik_one() is not None
    tool = Loc(0, -200, 800, 90, -90, 0)
    moved = Robot(robot.arm, base=base_from_val(100.0, -50.0, 20.0, 30.0))
    for q in random_q(robot, rng, 50):
        loc = np.array(robot.loc(q, tool=tool))
        assert ik.compiled_q(robot, loc, tool) is None
        assert np.min(np.abs(robot.ik(loc, tool=tool) - q).max(axis=1)) < 1e-6
        loc_b = np.array(moved.loc(q))
        assert ik.compiled_q(moved, loc_b, NULLTOOL) is None
        assert np.min(np.abs(moved.ik(loc_b) - q).max(axis=1)) < 1e-6
        assert ik.compiled_q(robot, np.array(robot.loc(q)), NULLTOOL) is not None


def test_a_single_call_never_imports_numba() -> None:
    """numba's import costs 1-2 s, more than a one-call user saves: ik, ik_solutions and
    inverse_dynamics stay in Python until something else has imported it (README, Speed)."""
    pytest.importorskip("numba")
    code = (
        "import sys, numpy as np, puma_head as ph\n"
        "r = ph.Robot('puma560', head=False)\n"
        "loc = np.array(r.loc(np.full(6, 0.3)))\n"
        "assert len(r.ik(loc)) and len(r.ik_solutions(tuple(loc)))\n"
        "r.inverse_dynamics(np.zeros(6), np.ones(6), np.zeros(6))\n"
        "print('numba' in sys.modules)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.split() == ["False"]
