"""Head kinematics and aiming (TR 259 §6, §8, §10; notes items 7-9)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from puma_head import Robot
from puma_head.exceptions import BadInput, CannotAim, NotRigid
from puma_head.head import (
    HeadGeometry,
    NotAHeadPose,
    aim_in_flange,
    angles_from_campos,
    campos_from_angles,
)

from .conftest import Rx, Ry, Tr, examples, random_head, random_q

G = HeadGeometry.from_config()


def test_campos_closed_form_equals_pinocchio(robot: Robot, rng: np.random.Generator) -> None:
    for head in random_head(robot, rng, 100):
        for eye, k in (("left", 1), ("right", 2)):
            np.testing.assert_allclose(
                campos_from_angles(head[0], head[k], eye), robot.campos(head, eye), atol=1e-9
            )
            eye_x = -12.7 if eye == "left" else 152.4
            report = (
                Tr(0, -149.2, 0)
                @ Tr(eye_x, 0, 0)
                @ Rx(head[0])
                @ Tr(0, -65.1, 0)
                @ Ry(head[k])
                @ Tr(0, 0, 34.9)
            )
            np.testing.assert_allclose(robot.campos(head, eye), report, atol=1e-9)


def test_section_8_inverts_section_6(rng: np.random.Generator) -> None:
    phi = rng.uniform(-1.0, 1.0, 1000)
    theta = rng.uniform(-1.0, 1.0, 1000)
    for eye in ("left", "right"):
        T = campos_from_angles(phi, theta, eye)
        back = angles_from_campos(T, eye)
        np.testing.assert_allclose(back[:, 0], phi, atol=1e-12)
        np.testing.assert_allclose(back[:, 1], theta, atol=1e-12)


def test_angles_from_campos_rejects_impossible_poses() -> None:
    T = campos_from_angles(0.2, 0.1, "left")
    with pytest.raises(NotAHeadPose, match="not a pose of the right eye: .* off by 165"):
        angles_from_campos(T, "right")  # the left eye's pose
    rolled = T @ np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    with pytest.raises(NotAHeadPose, match="not a pose of the left eye"):
        angles_from_campos(rolled, "left")
    scaled = T.copy()
    scaled[:3, :3] *= 2.0
    with pytest.raises(NotRigid, match="not rigid"):
        angles_from_campos(scaled, "left")
    with pytest.raises(BadInput, match="eye must be one of 'left', 'right', got 'middle'"):
        campos_from_angles(0, 0, "middle")


def test_aim_centres_the_point_in_both_cameras(robot: Robot, rng: np.random.Generator) -> None:
    """Thousands of random arm poses; points 0.5-4 m in front of the head."""
    worst = 0.0
    n = 0
    for q in random_q(robot, rng, 2000):
        T = robot.placement("flange", q)
        dist = rng.uniform(500, 4000)
        direction = np.array([*rng.uniform(-0.35, 0.35, 2), 1.0])
        p_f = direction / np.linalg.norm(direction) * dist + (70.0, -149.2, 0.0)
        p = T[:3, :3] @ p_f + T[:3, 3]
        head = robot.aim(p, q)
        assert head.shape == (3,)
        for eye in ("left", "right"):
            px = robot.project(p, q, head, eye)
            worst = max(worst, float(np.abs(px - 255.0).max()))
        n += 1
    assert n == 2000
    assert worst < 1e-6


def test_batched_aim_equals_single(robot: Robot, rng: np.random.Generator) -> None:
    q = random_q(robot, rng)
    T = robot.placement("flange", q)
    p_f = np.column_stack([rng.uniform(-300, 300, (500, 2)), rng.uniform(600, 4000, 500)])
    p = p_f @ T[:3, :3].T + T[:3, 3]
    batch = robot.aim(p, q)
    assert batch.shape == (500, 3)
    for i in range(0, 500, 50):
        np.testing.assert_allclose(batch[i], robot.aim(p[i], q), atol=1e-12)
    px_l = robot.project(p[:1], q, batch[0], "left")
    np.testing.assert_allclose(px_l, [[255.0, 255.0]], atol=1e-6)


def _pixel(p_f: np.ndarray, phi: float, theta: float, eye: str) -> np.ndarray:
    from puma_head.camera import Camera

    C = campos_from_angles(phi, theta, eye)
    return Camera().project((p_f - C[:3, 3]) @ C[:3, :3])


def test_one_shared_phi_centres_the_point_in_both_eyes(rng: np.random.Generator) -> None:
    """The platform has one pitch: the phi aim returns must centre the point in each eye."""
    P = np.column_stack(
        [rng.uniform(-400, 600, 300), rng.uniform(-900, 600, 300), rng.uniform(400, 4000, 300)]
    )
    A = aim_in_flange(P)
    for p, (phi, th_l, th_r) in zip(P, A):
        np.testing.assert_allclose(_pixel(p, phi, th_l, "left"), [255, 255], atol=1e-7)
        np.testing.assert_allclose(_pixel(p, phi, th_r, "right"), [255, 255], atol=1e-7)
    a = aim_in_flange([69.85, 0.0, 1500.0])  # straight ahead between the eyes
    assert a[1] == pytest.approx(-a[2])  # symmetric vergence
    assert a[1] > 0  # the left eye turns right, toward the midline


@settings(max_examples=examples(300))
@given(
    st.floats(-1500.0, 1500.0),
    st.floats(-1500.0, 1500.0),
    st.floats(-500.0, 5000.0),
    st.sampled_from(["scalar", "batch"]),
)
def test_aim_property_centres_or_says_why(x: float, y: float, z: float, path: str) -> None:
    """Hypothesis: any FLANGE point is either centred in both eyes or refused by CannotAim."""
    p = np.array([x, y, z])
    robot = _PUMA761
    q = np.zeros(6)
    T = robot.placement("flange", q)
    p_lab = T[:3, :3] @ p + T[:3, 3]
    try:
        a = robot.aim(p_lab, q) if path == "scalar" else robot.aim(p_lab[None], q)[0]
    except CannotAim as exc:
        assert exc.reason
        return
    assert np.all(a >= robot.lower[6:]) and np.all(a <= robot.upper[6:])
    for eye, k in (("left", 1), ("right", 2)):
        np.testing.assert_allclose(_pixel(p, a[0], a[k], eye), [255, 255], atol=1e-6)


_PUMA761 = Robot("puma761")


def section_10(p: np.ndarray, eye: str, d: float, from_cam_axis: bool) -> tuple[float, float]:
    """TR 259 §10's formulas, with (x, y, z) from FLANGE's origin or from the eye's CamAxis."""
    x, y, z = p
    if from_cam_axis:
        x, y = x - G.eye_x(eye), y - G.neck
    h = math.hypot(z, y)
    phi = math.atan2(-y, z) - math.asin(d / h)
    return phi, math.atan2(x, z * math.cos(phi) - y * math.sin(phi))


@pytest.mark.parametrize(
    ("d", "from_cam_axis", "phi_deg", "miss_left", "miss_right"),
    [
        (65.1, False, -2.49, (8.2, 128.0), (-102.1, 128.6)),  # as printed
        (-65.1, False, 2.49, (8.7, 241.8), (-102.6, 243.1)),  # with the signed constant
        (-65.1, True, -3.21, (0.0, 111.7), (0.0, 111.7)),
        (65.1, True, -8.16, (0.0, 0.0), (0.0, 0.0)),  # corrected: what aim does
    ],
)
def test_the_printed_section_10_misses(d, from_cam_axis, phi_deg, miss_left, miss_right) -> None:
    """The errata's §10 table: the error is the origin of (x, y, z), not the sign of d."""
    from puma_head.camera import Camera

    cam = Camera()
    p = np.array([69.85, 0.0, 1500.0])  # 1.5 m ahead, midway between the eyes
    for eye, miss in (("left", miss_left), ("right", miss_right)):
        phi, theta = section_10(p, eye, d, from_cam_axis)
        assert math.degrees(phi) == pytest.approx(phi_deg, abs=0.01)
        T = campos_from_angles(phi, theta, eye)
        px = cam.project(T[:3, :3].T @ (p - T[:3, 3]))
        np.testing.assert_allclose(px - 255.0, miss, atol=0.06)
    if from_cam_axis and d > 0:
        np.testing.assert_allclose(aim_in_flange(p)[0], math.radians(phi_deg), atol=2e-4)


@pytest.mark.parametrize(
    ("p_f", "match"),
    [
        ((0.0, -149.2, 30.0), r"within \|ALT_OFFSET\| = 65.1 mm of the pitch axis"),
        ((0.0, 0.0, -500.0), r"behind the head \(z <= 0 in FLANGE\)"),
        ((0.0, -2000.0, 300.0), r"needs head angles .* outside the limits"),
        ((3000.0, 0.0, 500.0), r"needs head angles .* outside the limits"),
    ],
)
def test_cannot_aim(robot: Robot, p_f, match: str) -> None:
    q = np.radians([0, -30, 60, 0, 20, 0])
    T = robot.placement("flange", q)
    p = T[:3, :3] @ np.asarray(p_f) + T[:3, 3]
    with pytest.raises(CannotAim, match=match):
        robot.aim(p, q)
    with pytest.raises(CannotAim, match="point 1 "):
        robot.aim(np.stack([T[:3, :3] @ (70, -149, 1500.0) + T[:3, 3], p]), q)
    angles, valid = robot.aim(
        np.stack([T[:3, :3] @ (70, -149, 1500.0) + T[:3, 3], p]), q, return_mask=True
    )
    assert valid.tolist() == [True, False]
    assert np.isnan(angles[1]).all() and np.isfinite(angles[0]).all()


def test_aim_closer_than_the_lens() -> None:
    # a point just in front of the left yaw axis but behind its nodal point
    p = (G.left, G.neck + G.alt, 20.0)
    with pytest.raises(CannotAim, match=r"within \|ALT_OFFSET\|"):
        aim_in_flange((G.left, G.neck, 20.0))
    with pytest.raises(CannotAim, match="closer to a camera's yaw axis than its lens"):
        aim_in_flange(p)


@pytest.mark.parametrize("eye", ["left", "right"])
def test_closer_than_the_lens_is_measured_in_the_eyes_own_plane(
    robots: dict[str, Robot], eye: str
) -> None:
    """FLANGE z = 70 mm is beyond AZ_OFFSET, but the eye's own z after the pitch is 25.7 mm.

    On the pitch axis's level, h = 70 > |ALT|: phi turns the platform by asin(65.1 / 70), and
    the point lies sqrt(70^2 - 65.1^2) = 25.7 mm in front of the yaw axis, inside the 34.9 mm
    to the lens. Checking FLANGE z (70) instead would aim the eye at a point behind its lens.
    """
    p_f = np.array([G.eye_x(eye), G.neck, 70.0])
    assert p_f[2] > G.az and math.sqrt(70.0**2 - G.alt**2) < G.az
    match = "closer to a camera's yaw axis than its lens"
    with pytest.raises(CannotAim, match=match):
        aim_in_flange(p_f)
    robot = robots["puma761"]
    q = np.radians([0, -30, 60, 0, 20, 0])
    T = robot.placement("flange", q)
    p = T[:3, :3] @ p_f + T[:3, 3]
    with pytest.raises(CannotAim, match=match):
        robot.aim(p, q)  # the scalar path
    with pytest.raises(CannotAim, match=match):
        robot.aim(p[None], q)  # the batch path
    # With the default limits the other eye would also have to turn ~80 deg; widen them, so
    # that only the lens check stands between this point and a (wrong) answer.
    import dataclasses

    wide = Robot("puma761")
    wide.head_geometry = dataclasses.replace(G, lower=(-3.0,) * 3, upper=(3.0,) * 3)
    p_f = np.array([G.eye_x(eye), G.neck - 30.0, 62.0])  # phi ~ -45 deg, own z ~ 22 mm
    p = T[:3, :3] @ p_f + T[:3, 3]
    for point in (p, p[None]):
        with pytest.raises(CannotAim, match=match):
            wide.aim(point, q)


@pytest.mark.parametrize("rel", [-1e-9, 0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3])
def test_aim_as_h_approaches_alt_offset(robots: dict[str, Robot], rel: float) -> None:
    """h -> |ALT| from either side: a clear CannotAim (never NaN, a warning or a ValueError)."""
    d = abs(G.alt)
    h = d * (1.0 + rel)
    for ang in (0.0, 0.3, -0.3):  # directions around the pitch axis, in front of the head
        p_f = np.array([G.left, G.neck - h * math.sin(ang), h * math.cos(ang)])
        with pytest.raises(CannotAim, match=r"ALT_OFFSET|closer to a camera's yaw axis"):
            aim_in_flange(p_f)
        angles, valid = aim_in_flange(p_f[None], return_mask=True)
        assert not valid[0] and np.isnan(angles).all()
        robot = robots["puma761"]
        T = robot.placement("flange", np.zeros(6))
        with pytest.raises(CannotAim):
            robot.aim(T[:3, :3] @ p_f + T[:3, 3], np.zeros(6))


def test_aim_just_beyond_the_lens_still_centres() -> None:
    """The nearest aimable points: the eye's own depth just past AZ_OFFSET.

    So close, the other eye would turn ~80 deg: widen the limits to see the geometry alone.
    """
    import dataclasses

    wide = dataclasses.replace(G, lower=(-3.0, -3.0, -3.0), upper=(3.0, 3.0, 3.0))
    for eye in ("left", "right"):
        for zr in (G.az + 1e-4, G.az + 1e-3, G.az + 1.0):
            p_f = np.array([G.eye_x(eye), G.neck + G.alt, zr])  # phi = 0 looks at it
            a = aim_in_flange(p_f, wide)
            k = 1 if eye == "left" else 2
            np.testing.assert_allclose(_pixel(p_f, a[0], a[k], eye), [255, 255], atol=1e-6)


def test_aim_bad_input(robot: Robot) -> None:
    with pytest.raises(BadInput, match="point must be finite"):
        robot.aim([np.nan, 0, 1000], np.zeros(6))
    with pytest.raises(BadInput, match=r"point must have shape \(3,\)"):
        robot.aim([0, 1000], np.zeros(6))
    with pytest.raises(BadInput, match="eye must be one of"):
        robot.project([0, 0, 1000], np.zeros(6), np.zeros(3), "centre")


def test_rays_pass_through_the_projected_point(robot: Robot, rng: np.random.Generator) -> None:
    q, head = random_q(robot, rng), random_head(robot, rng) * 0.3
    T = robot.placement("cam_left", q, head)
    p = (
        T[:3, :3] @ np.column_stack([rng.uniform(-200, 200, (20, 2)), rng.uniform(500, 3000, 20)]).T
        + T[:3, 3:4]
    )
    p = p.T
    origin, d = robot.rays(robot.project(p, q, head, "left"), q, head, "left")
    np.testing.assert_allclose(origin, T[:3, 3])
    v = p - origin
    np.testing.assert_allclose(d, v / np.linalg.norm(v, axis=1, keepdims=True), atol=1e-9)


def test_the_head_constants_are_section_13s() -> None:
    """Read from the YAML inside the test (the module-level copy was read before any mutant)."""
    g = HeadGeometry.from_config()
    assert (g.neck, g.left, g.right, g.alt, g.az) == (-149.2, -12.7, 152.4, -65.1, 34.9)
    np.testing.assert_allclose(g.lower, np.radians([-60.0] * 3))
    np.testing.assert_allclose(g.upper, np.radians([60.0] * 3))
    assert g.eye_x("left") == -12.7 and g.eye_x("right") == 152.4
    assert HeadGeometry.default() == g


def test_a_campos_a_micron_off_is_not_a_head_pose() -> None:
    T = campos_from_angles(0.2, 0.1, "left")
    T[1, 3] += 1e-3  # 1 micron: far above the 1e-6 tolerance, far below any rotation entry
    with pytest.raises(NotAHeadPose, match="off by 0.001"):
        angles_from_campos(T, "left")
    np.testing.assert_allclose(angles_from_campos(T, "left", tol=2e-3), [0.2, 0.1])
