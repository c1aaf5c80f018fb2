"""Head Jacobians and gaze control (TR 259 §1's "obvious lack", §3.2's remote TOOL)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from puma_head import Loc, Robot, matrix_from_loc
from puma_head.exceptions import BadInput, BehindCamera, SingularityWarning
from puma_head.gaze import arm_rates_for_head, gaze_rates, manipulability, stabilise
from puma_head.motion import orbit, remote_tool

from .conftest import random_head, random_q


def fixation(robot: Robot, q: np.ndarray, p_f=(60.0, -120.0, 1500.0)):
    T = robot.placement("flange", q)
    p = T[:3, :3] @ np.asarray(p_f) + T[:3, 3]
    return p, robot.aim(p, q)


def full_chain_fd(robot: Robot, p, q, head, eye, h=1e-6) -> np.ndarray:
    x = np.concatenate([q, head])
    fd = np.zeros((2, 9))
    for k in range(9):
        e = np.zeros(9)
        e[k] = h
        a, b = x + e, x - e
        fd[:, k] = (robot.project(p, a[:6], a[6:], eye) - robot.project(p, b[:6], b[6:], eye)) / (
            2 * h
        )
    return fd


def test_image_jacobian_matches_finite_differences(robot: Robot, rng: np.random.Generator) -> None:
    checked = 0
    for _ in range(40):
        q, head = random_q(robot, rng), random_head(robot, rng) * 0.5
        T = robot.placement("cam_left", q, head)
        p = T[:3, :3] @ np.array([*rng.uniform(-300, 300, 2), rng.uniform(600, 3000)]) + T[:3, 3]
        for eye in ("left", "right"):
            try:
                J = robot.image_jacobian(p, q, head, eye)
            except BehindCamera:
                continue
            fd = full_chain_fd(robot, p, q, head, eye)
            assert J.shape == (2, 9)
            assert np.abs(J - fd).max() <= 1e-6 * np.abs(J).max()
            checked += 1
    assert checked >= 60  # most of the 80 (pose, eye) pairs see the point
    # the left eye's pixels do not depend on the right azimuth, and vice versa
    p, head = fixation(robot, np.radians([0, -30, 60, 0, 20, 0]))
    q = np.radians([0, -30, 60, 0, 20, 0])
    assert robot.image_jacobian(p, q, head, "left")[:, 8].tolist() == [0.0, 0.0]
    assert robot.image_jacobian(p, q, head, "right")[:, 7].tolist() == [0.0, 0.0]


def test_arm_jacobian_matches_finite_differences(robot: Robot, rng: np.random.Generator) -> None:
    for frame in ("tool", "flange", "cam_axis_left"):
        for q in random_q(robot, rng, 10):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SingularityWarning)
                J = robot.jacobian(q, frame)
            h = 1e-6
            T0 = robot.placement(frame, q)
            for k in range(6):
                e = np.zeros(6)
                e[k] = h
                Ta, Tb = robot.placement(frame, q + e), robot.placement(frame, q - e)
                v = (Ta[:3, 3] - Tb[:3, 3]) / (2 * h)
                dR = (Ta[:3, :3] - Tb[:3, :3]) / (2 * h) @ T0[:3, :3].T
                w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
                np.testing.assert_allclose(J[:3, k], v, atol=1e-5 * max(1, np.abs(v).max()))
                np.testing.assert_allclose(J[3:, k], w, atol=1e-7)


def test_gaze_rates_zero_the_pixel_velocity(robot: Robot, rng: np.random.Generator) -> None:
    q = np.radians([5, -35, 70, 10, 25, -5])
    p, head = fixation(robot, q)
    for _ in range(20):
        qdot = rng.normal(0, 0.3, 6)
        res = gaze_rates(robot, p, q, head, qdot)
        assert res.residual < 1e-8  # the four constraints are consistent when fixated
        for eye in ("left", "right"):
            J = robot.image_jacobian(p, q, head, eye)
            assert np.abs(J[:, :6] @ qdot + J[:, 6:] @ res.rates).max() < 1e-8
        np.testing.assert_allclose(robot.gaze_rates(p, q, head, qdot), res.rates)


def test_vice_versa_arm_rates_keep_the_point_still(robot: Robot) -> None:
    q = np.radians([5, -35, 70, 10, 25, -5])
    p, head = fixation(robot, q)
    hd = np.array([0.1, -0.2, 0.15])
    qd = arm_rates_for_head(robot, p, q, head, hd)
    for eye in ("left", "right"):
        J = robot.image_jacobian(p, q, head, eye)
        assert np.abs(J[:, :6] @ qd + J[:, 6:] @ hd).max() < 1e-8
    # minimum norm: adding a null-space motion only makes it longer
    J = np.vstack([robot.image_jacobian(p, q, head, e)[:, :6] for e in ("left", "right")])
    null = np.linalg.svd(J)[2][-1]
    assert np.linalg.norm(qd) < np.linalg.norm(qd + 0.1 * null)


def sweep(robot: Robot, duration=1.0, rate=1000):
    t = np.arange(int(duration * rate) + 1) / rate
    q0 = np.radians([0, -35, 70, 0, 30, 0])
    amp = np.radians([25, 10, -12, 20, 15, 30])
    w = 2 * np.pi * 0.7
    qs = q0 + amp * np.sin(w * t)[:, None]
    qdots = amp * w * np.cos(w * t)[:, None]
    return q0, qs, qdots


def test_stabilisation_holds_the_point_within_a_pixel(robot: Robot) -> None:
    q0, qs, qdots = sweep(robot)
    p, head = fixation(robot, q0)
    on = stabilise(robot, p, qs, qdots, head, dt=1e-3)
    off = stabilise(robot, p, qs, qdots, head, dt=1e-3, compensate=False)
    ff = stabilise(robot, p, qs, qdots, head, dt=1e-3, gain=0.0)
    assert np.abs(on.pixels - 255.0).max() < 1.0
    assert off.drift.max() > 20 * on.drift.max()
    assert off.drift.max() > 20.0
    # feedforward alone already removes almost all of it; feedback takes out the hold's drift
    assert ff.drift.max() < 0.1 * off.drift.max()
    assert on.drift.max() < ff.drift.max()
    # drift is the distance in the image (both axes at once), the larger eye's
    d = np.hypot(*(off.pixels - off.pixels[0]).transpose(2, 0, 1))
    np.testing.assert_allclose(off.drift, d.max(axis=1))
    assert np.all(off.drift >= np.abs(off.pixels - off.pixels[0]).max(axis=(1, 2)))


def test_video_rate_stabilisation_is_worse_than_1khz(robot: Robot) -> None:
    q0, qs, qdots = sweep(robot)
    p, head = fixation(robot, q0)
    fast = stabilise(robot, p, qs, qdots, head, dt=1e-3)
    video = stabilise(robot, p, qs, qdots, head, dt=1e-3, update_every=33)
    assert video.drift.max() > fast.drift.max()
    with pytest.raises(BadInput, match="update_every must be >= 1, dt > 0 and gain >= 0"):
        stabilise(robot, p, qs, qdots, head, dt=1e-3, update_every=0)


@pytest.mark.parametrize(
    ("jntang", "distance", "axis"),
    [
        ((30, -50, 110, 0, -30, 0), 500.0, (0.0, 1.0, 0.0)),  # circling sideways
        ((0, -40, 80, 0, 30, 0), 1200.0, (1.0, 0.0, 0.0)),  # tilting over the point
    ],
)
def test_remote_tool_orbit_keeps_the_pixel(robot: Robot, jntang, distance, axis) -> None:
    q = np.radians(jntang)
    p, head = fixation(robot, q, (69.85, -200.0, distance))
    tool = remote_tool(robot, p, q)
    np.testing.assert_allclose(robot.loc(q, tool)[:3], p, atol=1e-9)  # TOOL origin = point
    start = [robot.project(p, q, head, e) for e in ("left", "right")]
    np.testing.assert_allclose(start, 255.0, atol=1e-6)
    angles = np.radians(np.linspace(0, 30, 31))
    locs, qs = orbit(robot, q, tool, angles, axis=axis)
    assert len(locs) == 31 and qs.shape == (31, 6)
    worst = 0.0
    for qk, loc in zip(qs, locs):
        np.testing.assert_allclose(
            matrix_from_loc(robot.loc(qk, tool)), matrix_from_loc(loc), atol=1e-6
        )  # the joints give it
        np.testing.assert_allclose(loc[:3], p, atol=1e-6)  # TOOL's origin stays put
        for e, eye in enumerate(("left", "right")):
            worst = max(worst, float(np.abs(robot.project(p, qk, head, eye) - start[e]).max()))
    assert worst < 1e-6  # the head motors never moved: `head` is the same throughout
    travel = np.linalg.norm(
        robot.placement("flange", qs[-1])[:3, 3] - robot.placement("flange", qs[0])[:3, 3]
    )
    # the flange moves on a circle about the axis through the point: chord = 2 r sin(15 deg)
    a = robot.placement("t6", q)[:3, :3] @ matrix_from_loc(tool)[:3, :3] @ np.asarray(axis)
    v = robot.placement("flange", q)[:3, 3] - p
    r = np.linalg.norm(v - (v @ a) * a)
    assert travel == pytest.approx(2 * r * np.sin(np.radians(15)), rel=1e-6)
    assert travel > 100.0


def test_singularity_measures_and_warning(robot: Robot) -> None:
    s = robot.singularity(np.radians([0, -30, 60, 0, 30, 0]))
    assert s.near == () and s.wrist == pytest.approx(0.5)
    with pytest.warns(SingularityWarning, match="near the wrist singularity"):
        robot.jacobian(np.radians([0, -30, 60, 0, 1.0, 0]))
    g = robot.geometry
    q3 = np.pi / 2 + np.arctan2(g["a3"], g["d4"])  # stretched
    s = robot.singularity(np.array([0, -0.3, q3, 0, 0.5, 0]))
    assert s.elbow < 1e-12 and "elbow" in s.near
    with pytest.warns(SingularityWarning, match="elbow"):
        robot.jacobian(np.array([0, -0.3, q3, 0, 0.5, 0]))
    # manipulability vanishes at the wrist singularity
    assert manipulability(robot, np.radians([0, -30, 60, 0, 0, 0])) < 1e-12
    assert manipulability(robot, np.radians([0, -30, 60, 0, 30, 0])) > 1e-4


def test_gaze_bad_input(robot: Robot) -> None:
    q = np.zeros(6)
    with pytest.raises(BadInput, match=r"qdot must have shape \(6,\)"):
        gaze_rates(robot, [0, 0, 2000.0], q, np.zeros(3), np.zeros(5))
    with pytest.raises(BadInput, match=r"point must have shape \(3,\)"):
        robot.image_jacobian(np.zeros((2, 3)), q, np.zeros(3), "left")
    with pytest.raises(BehindCamera, match="needs z > 1e-06 mm"):
        robot.image_jacobian([0.0, -2000.0, 0.0], q, np.zeros(3), "left")
    with pytest.raises(BadInput, match="axis a nonzero"):
        orbit(robot, q, Loc(0, 0, 500, 90, -90, 0), [0.0, 0.1], axis=(0, 0, 0))


def test_gaze_shapes_are_checked(robot: Robot) -> None:
    q = np.radians([5, -35, 70, 10, 25, -5])
    p, head = fixation(robot, q)
    with pytest.raises(BadInput, match=r"head_rates must have shape \(3,\)"):
        arm_rates_for_head(robot, p, q, head, np.zeros(2))
    with pytest.raises(BadInput, match=r"qs and qdots must both be \(K, 6\)"):
        stabilise(robot, p, np.zeros((5, 6)), np.zeros((4, 6)), head, dt=1e-3)
    with pytest.raises(BadInput, match="eye must be one of 'left', 'right'"):
        robot.image_jacobian(p, q, head, "cyclops")


# ------------------------------------------------------------------ found by mutation testing
def test_singularity_measures_are_the_geometry(robot: Robot, rng: np.random.Generator) -> None:
    """Each measure against FK: |sin J5|, the elbow angle's sine, the wrist centre's reach."""
    g = robot.geometry
    for q in random_q(robot, rng, 50):
        s = robot.singularity(q)
        T = robot.placement("t6", q)
        wc = T[:3, 3] - g["flange"] * T[:3, 2]  # the wrist centre
        reach = np.sqrt(max(wc[0] ** 2 + wc[1] ** 2 - g["d3"] ** 2, 0.0))
        assert s.shoulder == pytest.approx(reach, abs=1e-6)
        elbow = robot.placement("link3", q)[:3, 3]
        shoulder = robot.placement("link2", q)[:3, 3]
        u, w = elbow - shoulder, wc - elbow
        # the shoulder frame sits d3 off the arm's plane: measure in the plane (remove J2's axis)
        axis = robot.placement("link2", q)[:3, 1]
        u, w = u - (u @ axis) * axis, w - (w @ axis) * axis
        sin_e = np.linalg.norm(np.cross(u, w)) / (np.linalg.norm(u) * np.linalg.norm(w))
        assert s.elbow == pytest.approx(sin_e, abs=1e-9)
        assert s.wrist == pytest.approx(abs(np.sin(q[4])), abs=1e-12)


def test_manipulability_is_det_of_the_si_jacobian(robot: Robot, rng: np.random.Generator) -> None:
    import pinocchio as pin

    from puma_head.gaze import manipulability

    for q in random_q(robot, rng, 10):
        x = np.concatenate([q, np.zeros(3)])
        fid = robot.frame_id("tool")
        pin.computeJointJacobians(robot.model, robot.data, x)
        pin.updateFramePlacement(robot.model, robot.data, fid)
        J = pin.getFrameJacobian(robot.model, robot.data, fid, pin.LOCAL_WORLD_ALIGNED)[:, :6]
        assert manipulability(robot, q) == pytest.approx(abs(np.linalg.det(J)), rel=1e-9)


def test_orbit_steps_are_continuous_and_any_axis_length_works(robots) -> None:
    robot = robots["puma761"]
    q = np.radians([-150, -130, 80, 6, 40, -120])  # RIGHTY: not the first solution IK lists
    assert np.abs(robot.ik(robot.loc(q))[0] - q).max() > 0.1
    T = robot.placement("flange", q)
    p = T[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + T[:3, 3]
    tool = remote_tool(robot, p, q)
    angles = np.radians(np.linspace(0, 30, 31))
    locs, qs = orbit(robot, q, tool, angles, axis=(1, 0, 0))
    _, qs2 = orbit(robot, q, tool, angles, axis=(3.0, 0, 0))  # not a unit vector
    np.testing.assert_allclose(qs2, qs, atol=1e-9)
    steps = np.abs(np.diff(np.vstack([q, qs]), axis=0)).max(axis=1)
    assert steps.max() < np.radians(15)  # each step the nearest solution: no jump of branch
    cfg = {robot.ik_solutions(loc, tool, near=qk)[0].config for loc, qk in zip(locs, qs)}
    assert len(cfg) == 1


def test_stabilisation_reports_its_time_and_head_path(robot: Robot) -> None:
    q0, qs, qdots = sweep(robot, duration=0.1)
    p, head = fixation(robot, q0)
    on = stabilise(robot, p, qs, qdots, head, dt=1e-3)
    np.testing.assert_allclose(on.t, np.arange(len(qs)) * 1e-3)
    np.testing.assert_allclose(on.head[0], head)
    assert on.head.shape == (len(qs), 3) and np.abs(on.head[-1] - head).max() > 1e-4
    # every reported head angle is the one that gives the reported pixels
    k = len(qs) // 2
    for e, eye in enumerate(("left", "right")):
        np.testing.assert_allclose(robot.project(p, qs[k], on.head[k], eye), on.pixels[k, e])


def test_stabilise_refuses_a_zero_step_or_a_negative_gain(robot: Robot) -> None:
    q0, qs, qdots = sweep(robot, duration=0.01)
    p, head = fixation(robot, q0)
    for kw in ({"dt": 0.0}, {"dt": 1e-3, "gain": -1.0}):
        with pytest.raises(BadInput, match="update_every must be >= 1, dt > 0 and gain >= 0"):
            stabilise(robot, p, qs, qdots, head, **kw)


def test_orbit_holds_the_configuration_it_is_given(robots) -> None:
    robot = robots["puma761"]
    q = np.radians([-150, -130, 80, 6, 40, -120])  # RIGHTY ABOVE NOFLIP
    T = robot.placement("flange", q)
    p = T[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + T[:3, 3]
    tool = remote_tool(robot, p, q)
    angles = np.radians(np.linspace(0, 20, 5))
    free = orbit(robot, q, tool, angles, axis=(1, 0, 0))[1]
    held = orbit(robot, q, tool, angles, axis=(1, 0, 0), config="LEFTY")[1]
    assert not np.allclose(free, held)  # LEFTY is another branch from here
    for loc, qk in zip(orbit(robot, q, tool, angles, axis=(1, 0, 0), config="LEFTY")[0], held):
        match = [s for s in robot.ik_solutions(loc, tool) if np.allclose(s.q, qk, atol=1e-9)]
        assert match and match[0].config.startswith("LEFTY")


def test_per_eye_cameras_with_distortion(robots, rng) -> None:
    """camera_for(eye) is used by project, rays and the image Jacobian (checked by differences)."""
    from puma_head import Camera

    robot = Robot("puma761")
    robot.eye_cameras["right"] = Camera(distortion=(-0.2, 0.1, 0.001, -0.001, 0.0), cx=250.0)
    assert robot.camera_for("left") is robot.camera
    q, head = np.radians([10, -30, 60, 5, 20, 0]), np.radians([2, 5, -5])
    T = robot.placement("cam_right", q, head)
    p = T[:3, :3] @ np.array([150.0, -80.0, 1500.0]) + T[:3, 3]
    px = robot.project(p, q, head, "right")
    np.testing.assert_allclose(px, robot.eye_cameras["right"].project(T[:3, :3].T @ (p - T[:3, 3])))
    o, d = robot.rays(px, q, head, "right")
    np.testing.assert_allclose(d, (p - o) / np.linalg.norm(p - o), atol=1e-9)
    J = robot.image_jacobian(p, q, head, "right")
    x0 = np.concatenate([q, head])
    h = 1e-6
    for i in range(9):
        e = np.eye(9)[i] * h
        up = robot.project(p, (x0 + e)[:6], (x0 + e)[6:], "right")
        down = robot.project(p, (x0 - e)[:6], (x0 - e)[6:], "right")
        np.testing.assert_allclose(J[:, i], (up - down) / (2 * h), rtol=1e-5, atol=1e-5)
