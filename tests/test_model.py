"""The report's facts about frames, as tests (TR 259 §3, §5, §6, §13; notes items 3-4, 7, 14-15)."""

from __future__ import annotations

import builtins
import shutil
from pathlib import Path

import numpy as np
import pytest

from puma_head import Robot, description
from puma_head.exceptions import BadInput, FrameNotFound

from .conftest import Rx, Ry, Tr, random_head, random_q

ZERO = np.zeros(6)
READY = np.radians([0.0, -90.0, 90.0, 0.0, 0.0, 0.0])


def test_t6_and_nulltool_are_parallel_to_lab_at_zero(robot: Robot) -> None:
    # Notes item 3: NULLTOOL is the identity, so T6 coincides with TOOL; the report's §3.2
    # sentence (T6's X down, Y along LAB X, Z along -Y) is VAL's O=A=T=0 orientation instead.
    P = robot.placements(ZERO)
    np.testing.assert_allclose(P["t6"][:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(P["nulltool"], P["t6"], atol=1e-12)


def test_flange_is_nulltool_rx_minus_90_and_cameras_look_down_lab_y(robot: Robot) -> None:
    P = robot.placements(ZERO)
    np.testing.assert_allclose(P["flange"], P["nulltool"] @ Rx(-np.pi / 2), atol=1e-12)
    # §3.3: FLANGE X right (LAB +X), Y down (LAB -Z), Z along the view (LAB +Y, §3.1).
    np.testing.assert_allclose(P["flange"][:3, :3], [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-12)
    for cam in ("cam_left", "cam_right"):
        np.testing.assert_allclose(P[cam][:3, 2], [0, 1, 0], atol=1e-12)


def test_puma761_puts_tool_at_init(robots: dict[str, Robot]) -> None:
    # §13.3 INIT and Figure 1's caption.
    loc = robots["puma761"].loc(ZERO)
    np.testing.assert_allclose(loc, (650.0, 190.13, 975.0, 90.0, -90.0, 0.0), atol=1e-9)
    assert str(loc) == "TRANS(650, 190.13, 975, 90, -90, 0)"


def test_puma560_is_chiral_like_a_real_puma(robots: dict[str, Robot]) -> None:
    # Notes item 15: the forearm offset points back toward the shoulder, x = a2 - a3.
    T = robots["puma560"].placement("t6", ZERO)
    np.testing.assert_allclose(T[:3, 3], (431.8 - 20.32, 149.09, 433.07 + 56.25), atol=1e-9)


def ready_error(robot: Robot) -> float:
    """How far READY is from standing straight up [mm]: upper arm, forearm and T6 vertical."""
    P = robot.placements(READY)
    g = robot.geometry
    elbow = P["link3"][:3, 3]
    wrist = P["link5"][:3, 3]
    return float(
        max(
            np.abs(elbow - (0.0, g["d3"], g["a2"])).max(),
            np.abs(wrist - (-g["a3"], g["d3"], g["a2"] + g["d4"])).max(),
            1000 * np.abs(P["t6"][:3, 2] - (0, 0, 1)).max(),
        )
    )


def test_ready_stands_the_arm_straight_up(robot: Robot) -> None:
    assert ready_error(robot) < 1e-9


def test_a_wrong_sign_in_the_yaml_turns_the_facts_red(tmp_path: Path, monkeypatch) -> None:
    """The fact tests can fail: flip J2's sense in a copy of the config and READY is wrong."""
    copy = tmp_path / "urdf"
    shutil.copytree(description.urdf_dir(), copy)
    cfg = copy / "config" / "puma560.yaml"
    text = cfg.read_text()
    cfg.write_text(text.replace("j2: {axis: y, sense: 1,", "j2: {axis: y, sense: -1,"))
    for fn in (description.urdf_dir, description._load_yaml, description._urdf_string):
        fn.cache_clear()
    monkeypatch.setattr(description, "urdf_dir", lambda: copy)
    try:
        assert ready_error(Robot("puma560")) > 100.0
    finally:
        for fn in (description._load_yaml, description._urdf_string):
            fn.cache_clear()


@pytest.mark.parametrize(
    ("joint", "axis"),
    [(0, "z"), (1, "y"), (2, "y"), (3, "z"), (4, "y"), (5, "z")],
)
def test_joint_senses_are_right_handed_about_the_lab_axis_at_zero(
    robot: Robot, joint: int, axis: str
) -> None:
    # Notes item 15 (an assumption, kept in config): J1, J4, J6 about +Z; J2, J3, J5 about +Y.
    q = ZERO.copy()
    q[joint] = 1e-3
    R = robot.placement("t6", q)[:3, :3]
    omega = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2e-3
    np.testing.assert_allclose(omega, np.eye(3)["xyz".index(axis)], atol=1e-6)


def head_chain(eye_x: float, phi: float, theta: float) -> np.ndarray:
    """TR 259 §6, A9 ... A14, with §13.1's constants written out independently."""
    return (
        Tr(0, -149.2, 0) @ Tr(eye_x, 0, 0) @ Rx(phi) @ Tr(0, -65.1, 0) @ Ry(theta) @ Tr(0, 0, 34.9)
    )


def test_head_chain_equals_the_reports_product(robot: Robot, rng: np.random.Generator) -> None:
    for _ in range(100):
        q, head = random_q(robot, rng), random_head(robot, rng)
        P = robot.placements(q, head)
        for cam, eye_x, theta in (("cam_left", -12.7, head[1]), ("cam_right", 152.4, head[2])):
            expect = P["flange"] @ head_chain(eye_x, head[0], theta)
            np.testing.assert_allclose(P[cam], expect, atol=1e-9)
        for axis, eye_x in (("cam_axis_left", -12.7), ("cam_axis_right", 152.4)):
            np.testing.assert_allclose(P[axis], P["flange"] @ Tr(eye_x, -149.2, 0), atol=1e-9)


def test_placement_equals_placements(robot: Robot, rng: np.random.Generator) -> None:
    q, head = random_q(robot, rng), random_head(robot, rng)
    P = robot.placements(q, head)
    assert set(P) == set(robot.frames)
    for name in robot.frames:
        np.testing.assert_allclose(robot.placement(name, q, head), P[name], atol=1e-12)


def test_mm_placements_equal_the_si_model(robot: Robot, rng: np.random.Generator) -> None:
    """The boundary's mm copy of the model agrees with the SI ``robot.model`` everywhere."""
    import pinocchio as pin

    for tool in (None, (10.0, -20.0, 300.0, 30.0, 40.0, 50.0)):
        r = Robot(robot.arm, tool=tool) if tool else robot
        data = r.model.createData()
        for _ in range(20):
            q, head = random_q(r, rng), random_head(r, rng)
            pin.framesForwardKinematics(r.model, data, np.concatenate([q, head]))
            P = r.placements(q, head)
            for name in r.frames:
                M = data.oMf[r.frame_id(name)].homogeneous
                M[:3, 3] *= 1000.0
                np.testing.assert_allclose(P[name], M, atol=1e-9)


def test_placements_are_copies(robot: Robot) -> None:
    T = robot.placement("flange", ZERO)
    T[:] = 0.0
    assert robot.placement("flange", ZERO)[3, 3] == 1.0


def test_unknown_frame_lists_the_valid_ones(robot: Robot) -> None:
    with pytest.raises(FrameNotFound, match=r"'camera' not found; valid frames: lab, .*cam_left"):
        robot.placement("camera", ZERO)
    with pytest.raises(FrameNotFound, match="frame 'nope'"):
        robot.frame_id("nope")


@pytest.mark.parametrize(
    ("q", "head", "match"),
    [
        (np.zeros(5), (0, 0, 0), r"q must have shape \(6,\)"),
        (np.zeros(6), (0, 0), r"head must have shape \(3,\)"),
        ([0, 0, np.nan, 0, 0, 0], (0, 0, 0), "must be finite"),
        (np.zeros(6), (0, np.inf, 0), "must be finite"),
    ],
)
def test_bad_configuration_raises(robot: Robot, q, head, match: str) -> None:
    with pytest.raises(BadInput, match=match):
        robot.placement("flange", q, head)
    with pytest.raises(BadInput, match=match):
        robot.placements(q, head)


def test_no_file_io_or_xacro_after_construction(
    monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator
) -> None:
    import xacro

    # once numba is imported (by any earlier test of this process), ik's first call loads its
    # compiled kernel from numba's on-disk cache, once a process for every robot: another
    # robot's call does that here, and the robot under test makes its first calls below
    other = Robot("puma560")
    other.ik(other.loc(np.zeros(6)))
    robot = Robot("puma761")
    q, head = random_q(robot, rng), random_head(robot, rng)

    def forbidden(*args, **kwargs):
        raise AssertionError("file I/O or xacro after construction")

    monkeypatch.setattr(builtins, "open", forbidden)
    monkeypatch.setattr(xacro, "process_file", forbidden)
    robot.placements(q, head)
    robot.placement("cam_left", q, head)
    robot.loc(q)
    robot.ik(robot.loc(q))


def test_unknown_arm_is_bad_input() -> None:
    with pytest.raises(BadInput, match="arm must be one of 'puma560', 'puma761', got 'puma600'"):
        Robot("puma600")


def test_head_zeros_are_checked() -> None:
    r = Robot("puma761")
    with pytest.raises(BadInput, match=r"head_zeros must have shape \(3,\) or .*got \(2,\)"):
        r.head_zeros = [0.1, 0.2]
    with pytest.raises(BadInput, match=r"head_zeros must have shape \(3,\), got \(2, 3\)"):
        r.head_zeros = np.zeros((2, 3))
    with pytest.raises(BadInput, match="head_zeros must be finite"):
        r.head_zeros = [0.1, np.nan, 0.0]
    np.testing.assert_array_equal(r.head_zeros, np.zeros(3))  # a refused value leaves them
