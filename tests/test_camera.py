"""The camera model (TR 259 §4, §11, §13.2; notes items 10-11)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from puma_head.camera import MEASURED_PIXELS_PER_DEGREE, Camera
from puma_head.description import head_config
from puma_head.exceptions import BadInput, BehindCamera

from .conftest import examples

CAM = Camera()


def test_defaults_are_the_section_13_constants() -> None:
    cfg = head_config()["camera"]
    assert (CAM.f, CAM.s, CAM.center, CAM.size) == (980.5, 1.289, (255.0, 255.0), (512, 512))
    assert CAM.f == cfg["f_px"] and CAM.s == cfg["s"]
    np.testing.assert_allclose(CAM.K, [[980.5, 0, 255], [0, 980.5 * 1.289, 255], [0, 0, 1]])


def test_the_reports_C_matrix_and_physpixel() -> None:
    # §11: (x^, y^) = P(norm(C x)), P shifts by 255.
    p = np.array([120.0, -40.0, 1300.0, 1.0])
    h = CAM.C @ p
    h /= h[3]
    np.testing.assert_allclose(h[:2] + 255.0, CAM.project(p[:3]), atol=1e-12)
    np.testing.assert_allclose(h[2], CAM.f)


def test_axes_right_and_down() -> None:
    px = CAM.project([[10.0, 0, 1000], [0, 10.0, 1000], [0, 0, 1000]])
    assert px[0, 0] > 255 and px[0, 1] == 255  # +X is right
    assert px[1, 1] > 255 and px[1, 0] == 255  # +Y is down
    np.testing.assert_allclose(px[2], (255, 255))


coords = st.floats(-3000, 3000, allow_nan=False)


@settings(max_examples=examples(300))
@given(coords, coords, st.floats(1.0, 5000.0))
def test_project_and_rays_are_inverse(x: float, y: float, z: float) -> None:
    p = np.array([x, y, z])
    ray = CAM.rays(CAM.project(p))
    np.testing.assert_allclose(ray, p / np.linalg.norm(p), atol=1e-9)


@settings(max_examples=examples(200))
@given(st.floats(-1000, 1500), st.floats(-1000, 1500))
def test_rays_then_project_returns_the_pixel(u: float, v: float) -> None:
    px = np.array([u, v])
    np.testing.assert_allclose(CAM.project(CAM.rays(px) * 1234.5), px, atol=1e-8)


def test_project_agrees_with_opencv(rng: np.random.Generator) -> None:
    cv2 = pytest.importorskip("cv2")
    pts = np.column_stack([rng.uniform(-800, 800, (1000, 2)), rng.uniform(100, 5000, 1000)])
    ours = CAM.project(pts)
    theirs, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), CAM.K, None)
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-9)


def test_behind_the_lens_raises_or_masks() -> None:
    pts = np.array([[0, 0, 1000.0], [0, 0, 0.0], [10, 10, -5.0]])
    with pytest.raises(
        BehindCamera, match=r"at or behind the lens plane \(z <= 1e-06 mm\): index 1, 2"
    ):
        CAM.project(pts)
    px, valid = CAM.project(pts, return_mask=True)
    assert valid.tolist() == [True, False, False]
    assert np.isnan(px[1:]).all() and np.isfinite(px[0]).all()


def test_in_image() -> None:
    assert CAM.in_image([[0, 0], [511.9, 511.9], [512, 100], [-0.1, 5]]).tolist() == [
        True,
        True,
        False,
        False,
    ]


def test_bad_input() -> None:
    with pytest.raises(BadInput, match=r"points must have shape \(3,\) or \(\.\.\., 3\)"):
        CAM.project(np.zeros((4, 2)))
    with pytest.raises(BadInput, match="pixels must be finite"):
        CAM.rays([np.nan, 1.0])
    with pytest.raises(BadInput, match="f and s must be positive"):
        Camera(f=-1.0)
    with pytest.raises(BadInput, match=r"within \(-90, 90\) deg"):
        CAM.pixels_from_angles([2.0, 0.0])
    with pytest.raises(BehindCamera, match="project_jacobian needs z > ") as e:
        CAM.project_jacobian([[0.0, 0.0, 100.0], [1.0, 2.0, 0.0], [0.0, 0.0, -5.0]])
    assert e.value.indices == [1, 2]


def test_projection_jacobian_matches_finite_differences(rng: np.random.Generator) -> None:
    pts = np.column_stack([rng.uniform(-500, 500, (50, 2)), rng.uniform(300, 3000, 50)])
    J = CAM.project_jacobian(pts)
    h = 1e-4
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (CAM.project(pts + e) - CAM.project(pts - e)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], fd, rtol=1e-7, atol=1e-9)
    with pytest.raises(BehindCamera, match="needs z > 1e-06 mm"):
        CAM.project_jacobian([0, 0, -1.0])


def test_pixel_angle_conversions_both_ways(rng: np.random.Generator) -> None:
    px = rng.uniform(0, 512, (100, 2))
    np.testing.assert_allclose(CAM.pixels_from_angles(CAM.angles_from_pixels(px)), px, atol=1e-9)
    np.testing.assert_allclose(
        CAM.pixels_from_angles_measured(CAM.angles_from_pixels_measured(px)), px, atol=1e-9
    )
    # a ray's exact angle, compared with the model's
    ray = CAM.rays(px)
    np.testing.assert_allclose(
        CAM.angles_from_pixels(px)[:, 0], np.arctan2(ray[:, 0], ray[:, 2]), atol=1e-12
    )


def test_pixels_per_degree_model_versus_measured() -> None:
    # Notes item 11: the model gives 17.11 and 22.06 px/deg, the report measured 17.75 and
    # 22.79: about 3.7 % more, with the same ratio (s).
    mx, my = CAM.pixels_per_degree_model()
    assert mx == pytest.approx(17.11, abs=0.005) and my == pytest.approx(22.06, abs=0.005)
    kx, ky = MEASURED_PIXELS_PER_DEGREE
    assert (kx, ky) == (17.75, 22.79)
    assert kx / mx == pytest.approx(1.037, abs=0.001)
    assert ky / my == pytest.approx(1.033, abs=0.001)
    assert ky / kx == pytest.approx(CAM.s, abs=0.006)
    # the measured constants are linear: 5 deg off-axis they differ from the model by ~3 px
    five = np.radians([5.0, 5.0])
    diff = CAM.pixels_from_angles_measured(five) - CAM.pixels_from_angles(five)
    assert 2.0 < diff[0] < 4.0 and 2.0 < diff[1] < 4.5


def test_bad_camera_construction() -> None:
    with pytest.raises(BadInput, match="size positive"):
        Camera(size=(512, 0))
    with pytest.raises(BadInput, match=r"center must have shape \(2,\)"):
        Camera(center=(1.0, 2.0, 3.0))


# ------------------------------------------------------------------ found by mutation testing
def test_an_off_centre_principal_point_is_used_on_each_axis(rng) -> None:
    """cx != cy: x uses cx and y uses cy, in every conversion (a default of 255, 255 hides it)."""
    cam = Camera(center=(240.0, 270.0))
    p = np.column_stack([rng.uniform(-300, 300, (50, 2)), rng.uniform(500, 3000, 50)])
    px = cam.project(p)
    np.testing.assert_allclose(px[:, 0], cam.f * p[:, 0] / p[:, 2] + 240.0)
    np.testing.assert_allclose(px[:, 1], cam.fy * p[:, 1] / p[:, 2] + 270.0)
    np.testing.assert_allclose(cam.rays(px), p / np.linalg.norm(p, axis=1, keepdims=True))
    ang = cam.angles_from_pixels(px)
    np.testing.assert_allclose(ang, np.arctan(p[:, :2] / p[:, 2:]) * [1, 1], atol=0)
    np.testing.assert_allclose(cam.pixels_from_angles(ang), px, atol=1e-9)
    np.testing.assert_allclose(cam.angles_from_pixels([240.0, 270.0]), [0.0, 0.0])
    m = cam.angles_from_pixels_measured([[240.0 + 17.75, 270.0 + 22.79]])
    np.testing.assert_allclose(np.degrees(m), [[1.0, 1.0]])
    np.testing.assert_allclose(cam.pixels_from_angles_measured(m), [[257.75, 292.79]])
    assert cam.angles_from_pixels(px).shape == (50, 2)


def test_wide_angles_convert_and_the_image_edge_is_exclusive() -> None:
    cam = Camera()
    a = np.radians([[70.0, -80.0]])  # far outside the image, still a ray in front
    np.testing.assert_allclose(cam.angles_from_pixels(cam.pixels_from_angles(a)), a)
    edges = [[0.0, 0.0], [511.999, 511.999], [512.0, 10.0], [10.0, 512.0], [-0.001, 10.0]]
    assert cam.in_image(edges).tolist() == [True, True, False, False, False]


# ------------------------------------------------------------------ lens distortion
DIST = (-0.21, 0.13, 0.0011, -0.0007, -0.03)  # a real wide-ish lens: barrel, slight tangential


def _points_in_view(rng, n=500):
    """Camera-frame points that image inside the 512 x 512 frame, 0.5-4 m away."""
    z = rng.uniform(500, 4000, n)
    u, v = rng.uniform(0, 511, n), rng.uniform(0, 511, n)
    return np.column_stack([(u - 255) / 980.5 * z * 0.9, (v - 255) / 1263.9 * z * 0.9, z])


def test_distortion_projects_as_opencv(rng) -> None:
    cv2 = pytest.importorskip("cv2")
    cam = Camera(distortion=DIST, cx=250.0, cy=262.0)
    assert cam.has_distortion and cam.center == (250.0, 262.0)
    P = _points_in_view(rng)
    theirs, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), cam.K, np.array(DIST))
    np.testing.assert_allclose(cam.project(P), theirs[:, 0], atol=1e-9)
    plain = Camera()
    np.testing.assert_array_equal(Camera(distortion=(0,) * 5).project(P), plain.project(P))


def test_undistort_is_opencvs_and_inverts_project(rng) -> None:
    cv2 = pytest.importorskip("cv2")
    cam = Camera(distortion=DIST, cx=250.0, cy=262.0)
    P = _points_in_view(rng)
    seen = cam.project(P)
    ideal = cam.pinhole().project(P)
    np.testing.assert_allclose(cam.undistort(seen), ideal, atol=1e-9)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14)
    theirs = cv2.undistortPoints(
        seen[:, None], cam.K, np.array(DIST), R=np.eye(3), P=cam.K, criteria=crit
    )
    np.testing.assert_allclose(cam.undistort(seen), theirs[:, 0], atol=1e-6)
    # rays from seen pixels pass through the points
    np.testing.assert_allclose(
        cam.rays(seen), P / np.linalg.norm(P, axis=1, keepdims=True), atol=1e-9
    )
    with pytest.raises(BadInput, match="undistort did not converge"):
        Camera(distortion=(-5.0, 0, 0, 0, 0)).undistort([[0.0, 0.0]])
    with pytest.raises(BadInput, match=r"distortion must have shape \(5,\)"):
        Camera(distortion=(0.1, 0.2))


def test_distorted_projection_jacobian_matches_finite_differences(rng) -> None:
    cam = Camera(distortion=DIST)
    P = _points_in_view(rng, 20)
    J = cam.project_jacobian(P)
    h = 1e-4
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        fd = (cam.project(P + d) - cam.project(P - d)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], fd, rtol=1e-6, atol=1e-8)
