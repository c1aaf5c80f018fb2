"""Stereo (TR 259 §11, §12; notes items 12-13), against OpenCV."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import Robot
from puma_head.camera import Camera
from puma_head.exceptions import BadInput, BehindCamera, ParallelRays
from puma_head.head import aim_in_flange, campos_from_angles
from puma_head.stereo import METHODS, fundamental_matrix, triangulate, triangulate_views

CAM = Camera()


def rig(verged: bool, fixate=(69.85, -149.2, 1500.0)) -> tuple[np.ndarray, np.ndarray]:
    """CamPosL and CamPosR in FLANGE: parallel (head = 0) or verged on a point."""
    a = aim_in_flange(fixate) if verged else np.zeros(3)
    return campos_from_angles(a[0], a[1], "left"), campos_from_angles(a[0], a[2], "right")


def project(C: np.ndarray, p: np.ndarray) -> np.ndarray:
    return CAM.project((p - C[:3, 3]) @ C[:3, :3])


def scene(rng: np.random.Generator, n: int) -> np.ndarray:
    """Points 0.5-4 m in front of the head, in FLANGE [mm]."""
    return np.column_stack(
        [rng.uniform(-250, 400, n), rng.uniform(-400, 100, n), rng.uniform(500, 4000, n)]
    )


@pytest.mark.parametrize("verged", [False, True])
@pytest.mark.parametrize("method", METHODS)
def test_exact_pixels_give_the_point_back(
    method: str, verged: bool, rng: np.random.Generator
) -> None:
    CL, CR = rig(verged)
    P = scene(rng, 2000)
    X = triangulate(project(CL, P), project(CR, P), CL, CR, method=method)
    assert X.shape == (2000, 3)
    assert np.abs(X - P).max() < 1e-6


@pytest.mark.parametrize("method", METHODS)
def test_frame_is_whatever_the_campos_are_in(
    method: str, robots: dict[str, Robot], rng: np.random.Generator
) -> None:
    robot = robots["puma761"]
    q = np.radians([10, -30, 60, 5, -20, 15])
    T = robot.placement("flange", q)
    p_lab = T[:3, :3] @ np.array([100.0, -120.0, 1800.0]) + T[:3, 3]
    head = robot.aim(p_lab, q)
    CL, CR = robot.placement("cam_left", q, head), robot.placement("cam_right", q, head)
    pl, pr = robot.project(p_lab, q, head, "left"), robot.project(p_lab, q, head, "right")
    X = triangulate(pl, pr, CL, CR, method=method)
    assert X.shape == (3,)
    np.testing.assert_allclose(X, p_lab, atol=1e-6)
    # the same pixels with the CamPos in FLANGE give the point in FLANGE
    X_f = triangulate(
        pl, pr, robot.campos(head, "left"), robot.campos(head, "right"), method=method
    )
    np.testing.assert_allclose(T[:3, :3] @ X_f + T[:3, 3], p_lab, atol=1e-6)


def opencv_dlt(pl: np.ndarray, pr: np.ndarray, CL: np.ndarray, CR: np.ndarray) -> np.ndarray:
    cv2 = pytest.importorskip("cv2")
    P1 = CAM.K @ np.linalg.inv(CL)[:3]
    P2 = CAM.K @ np.linalg.inv(CR)[:3]
    Xh = cv2.triangulatePoints(P1, P2, pl.T.copy(), pr.T.copy())
    return (Xh[:3] / Xh[3]).T


@pytest.mark.parametrize("verged", [False, True])
def test_noise_pinv_matches_opencv_and_optimal_beats_pinv(
    verged: bool, rng: np.random.Generator
) -> None:
    CL, CR = rig(verged)
    P = scene(rng, 20000)
    pl = project(CL, P) + rng.normal(0, 0.5, (len(P), 2))
    pr = project(CR, P) + rng.normal(0, 0.5, (len(P), 2))
    err = {
        m: np.median(np.linalg.norm(triangulate(pl, pr, CL, CR, method=m) - P, axis=1))
        for m in METHODS
    }
    err["opencv"] = np.median(np.linalg.norm(opencv_dlt(pl, pr, CL, CR) - P, axis=1))
    print("median errors [mm], sigma = 0.5 px:", {k: round(v, 3) for k, v in err.items()})
    assert err["pinv"] <= 1.05 * err["opencv"]
    assert err["optimal"] <= err["pinv"]
    assert err["midpoint"] < 2 * err["pinv"]  # reported, not a goal: within a factor of two


def test_two_views_equal_pinv_and_more_views_help(robot: Robot, rng: np.random.Generator) -> None:
    CL, CR = rig(True)
    P = scene(rng, 500)
    pl, pr = project(CL, P), project(CR, P)
    np.testing.assert_allclose(
        triangulate_views(np.stack([pl, pr]), np.stack([CL, CR])),
        triangulate(pl, pr, CL, CR, method="pinv"),
        atol=1e-9,
    )
    # noisy: the head looks from six places (the arm moves it sideways between views)
    views = []
    for dx in (-300, -150, 0, 150, 300, 450):
        shift = np.eye(4)
        shift[0, 3] = dx
        views += [shift @ CL, shift @ CR]
    C = np.stack(views)
    noisy = np.stack([project(c, P) + rng.normal(0, 0.5, (len(P), 2)) for c in C])
    e2 = np.median(np.linalg.norm(triangulate_views(noisy[:2], C[:2]) - P, axis=1))
    e12 = np.median(np.linalg.norm(triangulate_views(noisy, C) - P, axis=1))
    assert e12 < 0.5 * e2


@pytest.mark.parametrize("method", METHODS)
def test_covariance_predicts_the_monte_carlo_scatter(method: str, rng: np.random.Generator) -> None:
    CL, CR = rig(True)
    p = np.array([[150.0, -200.0, 2000.0]])
    sigma = 0.5
    _, cov = triangulate(
        project(CL, p), project(CR, p), CL, CR, method=method, return_cov=True, sigma=sigma
    )
    n = 20000
    pl = project(CL, p) + rng.normal(0, sigma, (n, 2))
    pr = project(CR, p) + rng.normal(0, sigma, (n, 2))
    X = triangulate(pl, pr, CL, CR, method=method)
    mc = np.cov((X - p).T)
    # compare along the predicted principal axes: the standard deviations within 10 %
    w, V = np.linalg.eigh(cov[0])
    mc_std = np.sqrt(np.einsum("ij,jk,ki->i", V.T, mc, V))
    np.testing.assert_allclose(mc_std, np.sqrt(w), rtol=0.10)


def test_fundamental_matrix_epipolar_constraint(rng: np.random.Generator) -> None:
    CL, CR = rig(True)
    P = scene(rng, 100)
    F = fundamental_matrix(CL, CR)
    xl = np.column_stack([project(CL, P), np.ones(100)])
    xr = np.column_stack([project(CR, P), np.ones(100)])
    assert np.abs(np.einsum("ni,ij,nj->n", xr, F, xl)).max() < 1e-9 * np.abs(F).max() * 1e6


def test_parallel_rays_raise_with_indices() -> None:
    CL, CR = rig(False)
    far = np.array([[0.0, 0.0, 1000.0], [0.0, 0.0, 2000.0], [50.0, 20.0, 1000.0]])
    pl, pr = project(CL, far), project(CR, far)
    pr[1] = pl[1]  # identical pixels in parallel cameras: rays parallel
    for method in METHODS:
        with pytest.raises(ParallelRays, match=r"nearly\) parallel.*pair index 1$") as info:
            triangulate(pl, pr, CL, CR, method=method)
        assert info.value.indices == [1]
        X, valid = triangulate(pl, pr, CL, CR, method=method, on_degenerate="nan")
        assert valid.tolist() == [True, False, True]
        assert np.isnan(X[1]).all() and np.isfinite(X[[0, 2]]).all()


def test_point_behind_a_camera_raises() -> None:
    CL, CR = rig(False)
    behind = np.array([20.0, 30.0, -800.0])
    # pixels a pinhole would give for a point behind both cameras (OpenCV does this silently)
    pl = [CAM.f * (behind - CL[:3, 3])[k] / (behind - CL[:3, 3])[2] + 255 for k in (0, 1)]
    pr = [CAM.f * (behind - CR[:3, 3])[k] / (behind - CR[:3, 3])[2] + 255 for k in (0, 1)]
    pl[1] = (pl[1] - 255) * CAM.s + 255
    pr[1] = (pr[1] - 255) * CAM.s + 255
    for method in METHODS:
        with pytest.raises(BehindCamera, match="triangulate behind a camera: pair index 0"):
            triangulate([pl], [pr], CL, CR, method=method)
        X, valid = triangulate([pl], [pr], CL, CR, method=method, on_degenerate="nan")
        assert not valid[0] and np.isnan(X).all()


def test_bad_input() -> None:
    CL, CR = rig(True)
    with pytest.raises(BadInput, match="px_left must be finite"):
        triangulate([[np.nan, 1.0]], [[1.0, 1.0]], CL, CR)
    with pytest.raises(BadInput, match="same length, got 2 and 3"):
        triangulate(np.zeros((2, 2)), np.zeros((3, 2)), CL, CR)
    with pytest.raises(BadInput, match="method must be one of 'pinv', 'midpoint', 'optimal'"):
        triangulate([1.0, 1.0], [1.0, 1.0], CL, CR, method="svd")
    with pytest.raises(BadInput, match=r"campos_right must be one pose of shape \(4, 4\)"):
        triangulate([1.0, 1.0], [1.0, 1.0], CL, np.stack([CR, CR]))
    with pytest.raises(BadInput, match="not rigid"):
        triangulate([1.0, 1.0], [1.0, 1.0], CL, CR * np.array([2, 1, 1, 1.0])[:, None])
    with pytest.raises(BadInput, match="need at least two views"):
        triangulate_views(np.zeros((1, 3, 2)), np.stack([CL]))
    with pytest.raises(BadInput, match="same V"):
        triangulate_views(np.zeros((3, 3, 2)), np.stack([CL, CR]))


def test_report_noise_claim_is_reproduced() -> None:
    """§11: 1 px in x^ gives ~20 mm of depth at 2 m. The constants give ~25 mm (parallel)."""
    b = 152.4 - (-12.7)
    dz_per_px = 2000.0**2 / (CAM.f * b)
    assert b == pytest.approx(165.1)
    assert dz_per_px == pytest.approx(24.7, abs=0.1)
    CL, CR = rig(False)
    p = np.array([[69.85, -214.3, 2000.0]])
    pl, pr = project(CL, p), project(CR, p)
    for method in METHODS:
        up = triangulate(pl + [1.0, 0.0], pr, CL, CR, method=method)[0, 2]
        down = triangulate(pl - [1.0, 0.0], pr, CL, CR, method=method)[0, 2]
        # the least-squares methods spread a one-pixel error over both cameras' equations
        assert abs(up - down) / 2 == pytest.approx(dz_per_px, rel=0.06)
        assert abs(up - down) / 2 > 20.0


def test_noise_study_reproduces_the_reports_figures() -> None:
    from puma_head.stereo import noise_study

    s = noise_study(distances=(1000.0, 2000.0, 3000.0), sigma=1.0, samples=4000)
    np.testing.assert_allclose(s["depth_std_mc"], s["depth_std_cov"], rtol=0.1)
    assert s["depth_per_px"][1] == pytest.approx(24.3, abs=0.5)  # report: ~20 mm
    assert s["x_err_1deg"][1] == pytest.approx(14.4, abs=0.5)  # report: ~20 mm
    assert s["depth_err_1deg"][1] > 300  # what the report does not say
    assert np.all(np.diff(s["depth_std_cov"]) > 0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"min_angle": -1.0}, r"min_angle must be in \[0, pi/2\)"),
        ({"sigma": float("nan")}, "sigma must be a finite, non-negative number"),
        ({"on_degenerate": "ignore"}, "on_degenerate must be one of 'raise', 'nan'"),
    ],
)
def test_bad_options(kwargs, match: str) -> None:
    CL, CR = rig(True)
    with pytest.raises(BadInput, match=match):
        triangulate([300.0, 255.0], [200.0, 255.0], CL, CR, **kwargs)
