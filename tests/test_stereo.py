"""Stereo (TR 259 §11, §12; notes items 12-13), against OpenCV."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from puma_head import Robot
from puma_head.camera import Camera
from puma_head.exceptions import BadInput, BehindCamera, ParallelRays
from puma_head.head import aim_in_flange, campos_from_angles
from puma_head.stereo import METHODS, fundamental_matrix, triangulate, triangulate_views

from .conftest import examples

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
    # Along the predicted principal axes, the sample variance of n draws has a relative
    # standard error of sqrt(2 / (n - 1)) = 1.0 %; allow four of them, plus 1 % for the
    # first-order model's own error at this noise (depth error ~0.6 % of the depth).
    w, V = np.linalg.eigh(cov[0])
    mc_var = np.einsum("ij,jk,ki->i", V.T, mc, V)
    rtol = 4 * np.sqrt(2 / (n - 1)) + 0.01
    np.testing.assert_allclose(mc_var, w, rtol=rtol)
    # and the cross terms vanish in that basis: the covariance's axes are the scatter's
    off = V.T @ mc @ V - np.diag(mc_var)
    assert np.abs(off).max() < rtol * np.sqrt(np.outer(w, w)).max()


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
    """§11 at 2 m: "~20 mm" of depth per pixel and "~20 mm" of x per degree of azimuth.

    "~20" is read as 20 mm within 25 % (15 to 25 mm): the figures the report's analysis
    would have given, to the one significant figure it quotes. What it does not say, and the
    docs do: one degree of azimuth moves the depth by 350 mm (+1 deg) or 537 mm (-1 deg).
    """
    from puma_head.stereo import noise_study

    n = 4000
    s = noise_study(distances=(1000.0, 2000.0, 3000.0), sigma=1.0, samples=n)
    # the sample std of n draws has a relative standard error of 1 / sqrt(2 (n - 1)) = 1.1 %
    np.testing.assert_allclose(
        s["depth_std_mc"], s["depth_std_cov"], rtol=4 / np.sqrt(2 * (n - 1)) + 0.01
    )
    at_2m = {k: s[k][1] for k in s if isinstance(s[k], np.ndarray)}
    assert 15.0 <= at_2m["depth_per_px"] <= 25.0  # the report's ~20 mm holds
    assert 15.0 <= at_2m["x_per_deg"] <= 25.0  # linearised, ~17.5 mm/deg: ~20 mm holds
    for sign in ("plus", "minus"):  # each sign alone is 14.4 and 22.2 mm
        assert 10.0 <= at_2m[f"x_err_1deg_{sign}"] <= 30.0
    assert at_2m["x_err_1deg_plus"] == pytest.approx(14.4, abs=0.05)
    assert at_2m["x_err_1deg_minus"] == pytest.approx(22.2, abs=0.05)
    assert at_2m["depth_err_1deg_plus"] == pytest.approx(350.0, abs=1.0)  # docs/tr259-errata
    assert at_2m["depth_err_1deg_minus"] == pytest.approx(537.0, abs=1.0)
    assert at_2m["depth_per_deg"] == pytest.approx(423.0, abs=1.0)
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


def _verged_in(az: float = 0.9) -> tuple[np.ndarray, np.ndarray]:
    """Cameras turned toward each other: the left eye right, the right eye left [rad]."""
    return campos_from_angles(0.0, az, "left"), campos_from_angles(0.0, -az, "right")


def _pinhole(C: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Pixels by the bare pinhole formula, with no check: a point behind images flipped."""
    c = (p - C[:3, 3]) @ C[:3, :3]
    return np.column_stack([CAM.f * c[:, 0] / c[:, 2] + 255.0, CAM.fy * c[:, 1] / c[:, 2] + 255.0])


@pytest.mark.parametrize("n", [1, 20_000])  # the numpy path, and the compiled one if present
@pytest.mark.parametrize("method", METHODS)
def test_a_point_behind_the_right_camera_only(method: str, n: int) -> None:
    """500 mm behind the right camera and well in front of the left one: flagged."""
    CL, CR = _verged_in()
    p = CR[:3, 3] - 500.0 * CR[:3, 2] + 30.0 * CR[:3, 1]
    assert ((p - CL[:3, 3]) @ CL[:3, 2]) > 150.0  # in front of the left camera
    P = np.repeat(p[None], n, axis=0)
    pl, pr = _pinhole(CL, P), _pinhole(CR, P)
    with pytest.raises(BehindCamera, match="triangulate behind a camera: pair index 0"):
        triangulate(pl, pr, CL, CR, method=method)
    X, valid = triangulate(pl, pr, CL, CR, method=method, on_degenerate="nan")
    assert not valid.any() and np.isnan(X).all()
    # the mirror case: behind the left camera only
    q = CL[:3, 3] - 500.0 * CL[:3, 2] + 30.0 * CL[:3, 1]
    Q = np.repeat(q[None], n, axis=0)
    with pytest.raises(BehindCamera, match="pair index 0"):
        triangulate(_pinhole(CL, Q), _pinhole(CR, Q), CL, CR, method=method)


def _report_pinv(pl: np.ndarray, pr: np.ndarray, CL: np.ndarray, CR: np.ndarray) -> np.ndarray:
    """§11 written out as printed, independently: four rows per point, f and f s, lstsq."""
    f, fs = CAM.f, CAM.f * CAM.s
    out = []
    for (xl, yl), (xr, yr) in zip(pl - 255.0, pr - 255.0):
        rows, rhs = [], []
        for C, xt, yt in ((CL, xl, yl), (CR, xr, yr)):
            T = np.linalg.inv(C)  # world -> camera
            rows.append([xt * T[2, j] - f * T[0, j] for j in range(3)])
            rhs.append(f * T[0, 3] - xt * T[2, 3])
            rows.append([yt * T[2, j] - fs * T[1, j] for j in range(3)])
            rhs.append(fs * T[1, 3] - yt * T[2, 3])
        out.append(np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0])
    return np.array(out)


@pytest.mark.parametrize("n", [300, 20_000])
@pytest.mark.parametrize("verged", [False, True])
def test_pinv_is_the_reports_four_equations_on_noisy_pixels(
    verged: bool, n: int, rng: np.random.Generator
) -> None:
    """The rows' weights (f for x, f s for y) matter only when the pixels disagree."""
    CL, CR = rig(verged)
    P = scene(rng, n)
    pl = project(CL, P) + rng.normal(0, 1.0, (n, 2))
    pr = project(CR, P) + rng.normal(0, 1.0, (n, 2))
    ours = triangulate(pl, pr, CL, CR, method="pinv")
    k = slice(0, n, max(1, n // 300))  # the reference loops in Python: check 300 of them
    ref = _report_pinv(pl[k], pr[k], CL, CR)
    np.testing.assert_allclose(ours[k], ref, rtol=1e-9, atol=1e-7)
    # and the weighting is not a no-op: unit weights give another answer
    assert np.abs(ours - P).max() > 1.0


def test_views_weight_their_rows_like_pinv_on_noisy_pixels(rng: np.random.Generator) -> None:
    CL, CR = rig(True)
    P = scene(rng, 300)
    noisy = [project(C, P) + rng.normal(0, 1.0, (300, 2)) for C in (CL, CR)]
    np.testing.assert_allclose(
        triangulate_views(np.stack(noisy), np.stack([CL, CR])),
        triangulate(noisy[0], noisy[1], CL, CR, method="pinv"),
        rtol=1e-9,
        atol=1e-7,
    )
    # three views: all six rows of the report's equations, by an independent lstsq
    shift = np.eye(4)
    shift[0, 3] = 200.0
    C3 = shift @ CL
    p3 = project(C3, P) + rng.normal(0, 1.0, (300, 2))
    f, fs = CAM.f, CAM.fy
    for i in range(0, 300, 30):
        rows, rhs = [], []
        for C, (xt, yt) in ((CL, noisy[0][i] - 255), (CR, noisy[1][i] - 255), (C3, p3[i] - 255)):
            T = np.linalg.inv(C)
            rows += [xt * T[2, :3] - f * T[0, :3], yt * T[2, :3] - fs * T[1, :3]]
            rhs += [f * T[0, 3] - xt * T[2, 3], fs * T[1, 3] - yt * T[2, 3]]
        ref = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
        got = triangulate_views(
            np.stack([noisy[0][i : i + 1], noisy[1][i : i + 1], p3[i : i + 1]]),
            np.stack([CL, CR, C3]),
        )[0]
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("method", METHODS)
def test_rays_at_the_parallel_threshold(method: str) -> None:
    """Just above min_angle a depth comes back; at or below it, ParallelRays, never inf."""
    CL, CR = rig(False)
    base = np.array([[300.0, 280.0]])
    for angle, ok in ((1e-4, True), (2e-6, True), (5e-7, False), (0.0, False)):
        # the right ray turned by `angle` toward the left about Y: it meets the left ray far out
        pr = base - [CAM.f * np.tan(angle), 0.0]
        if ok:
            X = triangulate(base, pr, CL, CR, method=method)
            assert np.isfinite(X).all() and X[0, 2] > 1000.0
        else:
            with pytest.raises(ParallelRays, match="pair index 0"):
                triangulate(base, pr, CL, CR, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_a_point_on_a_lens_plane(method: str) -> None:
    """A point on the right camera's lens plane (z = 0 there): not a point in front of it."""
    CL, CR = _verged_in()
    p = CR[:3, 3] + 400.0 * CR[:3, 0]  # beside the right lens, in its lens plane
    assert ((p - CL[:3, 3]) @ CL[:3, 2]) > 0.0
    pl = project(CL, p[None])
    # the right camera sees it at infinity; the nearest finite pixel: far off to the side
    pr = np.array([[255.0 + CAM.f * 1e6, 255.0]])
    X, valid = triangulate(pl, pr, CL, CR, method=method, on_degenerate="nan")
    if valid[0]:  # a finite answer must then be in front of both cameras
        assert ((X[0] - CR[:3, 3]) @ CR[:3, 2]) > 0 and ((X[0] - CL[:3, 3]) @ CL[:3, 2]) > 0
    else:
        assert np.isnan(X).all()


@settings(max_examples=examples(150))
@given(
    st.floats(-0.9, 0.9),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
    st.floats(200.0, 6000.0),
    st.sampled_from(METHODS),
)
def test_stereo_property_exact_pixels_give_the_point(
    phi: float, th_l: float, th_r: float, u: float, v: float, depth: float, method: str
) -> None:
    """Hypothesis: any head pose and any point seen by both eyes triangulates back exactly, or
    is refused as parallel rays; never a wrong point, a NaN or a warning."""
    CL, CR = campos_from_angles(phi, th_l, "left"), campos_from_angles(phi, th_r, "right")
    p = CL[:3, 3] + depth * (CL[:3, :3] @ np.array([u * 0.25, v * 0.25, 1.0]))
    in_front = [((p - C[:3, 3]) @ C[:3, 2]) > 1.0 for C in (CL, CR)]
    assume(all(in_front))
    pl, pr = project(CL, p[None]), project(CR, p[None])
    try:
        X = triangulate(pl, pr, CL, CR, method=method)
    except ParallelRays:
        # refused only where the rays really are within the threshold of parallel
        dl, dr = p - CL[:3, 3], p - CR[:3, 3]
        s = np.linalg.norm(np.cross(dl, dr)) / (np.linalg.norm(dl) * np.linalg.norm(dr))
        assert s < 1e-5
        return
    scale = max(1.0, np.linalg.norm(p - CL[:3, 3]) / 1000.0) ** 2
    np.testing.assert_allclose(X[0], p, atol=1e-6 * scale)


# ------------------------------------------------------------------ found by mutation testing
def _fd_jacobian(pl, pr, CL, CR, method, h=1e-4):
    """dX/d(x^_L, y^_L, x^_R, y^_R) by central differences of triangulate itself."""
    J = np.empty((len(pl), 3, 4))
    for k in range(4):
        d = np.zeros(4)
        d[k] = h
        up = triangulate(pl + d[:2], pr + d[2:], CL, CR, method=method)
        down = triangulate(pl - d[:2], pr - d[2:], CL, CR, method=method)
        J[:, :, k] = (up - down) / (2 * h)
    return J


@pytest.mark.parametrize(
    ("method", "noisy"), [("pinv", True), ("midpoint", True), ("optimal", False)]
)
def test_the_covariance_is_the_methods_own_first_order_spread(
    method: str, noisy: bool, rng: np.random.Generator
) -> None:
    """cov = sigma^2 J J^T with J the derivative of this method's estimate, checked by finite
    differences at noisy pixels too, where the residual of the equations is not zero."""
    CL, CR = rig(True)
    P = scene(rng, 20)
    pl, pr = project(CL, P), project(CR, P)
    if noisy:
        pl, pr = pl + rng.normal(0, 2.0, pl.shape), pr + rng.normal(0, 2.0, pr.shape)
    _, cov = triangulate(pl, pr, CL, CR, method=method, return_cov=True, sigma=1.5)
    J = _fd_jacobian(pl, pr, CL, CR, method)
    ref = 1.5**2 * np.einsum("nik,njk->nij", J, J)
    np.testing.assert_allclose(cov, ref, rtol=1e-5, atol=1e-6 * np.abs(ref).max())


def test_optimal_corrects_the_pixels_as_opencv_does(rng: np.random.Generator) -> None:
    """Lindstrom's niter2 against OpenCV's correctMatches (Hartley-Sturm, the exact optimum)."""
    cv2 = pytest.importorskip("cv2")
    from puma_head.stereo import _lindstrom

    CL, CR = rig(True)
    P = scene(rng, 200)
    pl = project(CL, P) + rng.normal(0, 1.5, (200, 2))
    pr = project(CR, P) + rng.normal(0, 1.5, (200, 2))
    F = fundamental_matrix(CL, CR)
    ours_l, ours_r = _lindstrom(pl, pr, F)
    # OpenCV's F maps points1 to lines in image 2: x2^T F x1 = 0, as ours (x_R^T F x_L = 0)
    cv_l, cv_r = cv2.correctMatches(F, pl[None], pr[None])
    np.testing.assert_allclose(ours_l, cv_l[0], atol=1e-6)
    np.testing.assert_allclose(ours_r, cv_r[0], atol=1e-6)
    xl = np.column_stack([ours_l, np.ones(200)])
    xr = np.column_stack([ours_r, np.ones(200)])
    assert np.abs(np.einsum("ni,ij,nj->n", xr, F, xl)).max() < 1e-9


def test_optimal_on_a_big_batch_is_still_optimal(rng: np.random.Generator) -> None:
    """20 000 pairs (the compiled kernels' size): the optimal method stays optimal."""
    CL, CR = rig(True)
    n = 20_000
    P = scene(rng, n)
    pl = project(CL, P) + rng.normal(0, 1.0, (n, 2))
    pr = project(CR, P) + rng.normal(0, 1.0, (n, 2))
    big = triangulate(pl, pr, CL, CR, method="optimal")
    small = np.vstack(
        [
            triangulate(pl[i : i + 500], pr[i : i + 500], CL, CR, method="optimal")
            for i in range(0, n, 500)
        ]
    )
    np.testing.assert_allclose(big, small, rtol=1e-12, atol=1e-9)
    assert not np.allclose(big, triangulate(pl, pr, CL, CR, method="midpoint"), atol=1e-3)


def test_noise_study_reports_every_field(rng: np.random.Generator) -> None:
    from puma_head.stereo import noise_study

    s = noise_study(distances=(1000.0, 2000.0), sigma=0.5, samples=3000, verged=False)
    assert s["sigma"] == 0.5 and s["samples"] == 3000 and s["verged"] is False
    assert s["method"] == "pinv" and s["baseline"] == pytest.approx(165.1)
    np.testing.assert_array_equal(s["distance"], [1000.0, 2000.0])
    # lateral spread: the covariance predicts the Monte Carlo (SE of a std: 1 / sqrt(2 n))
    np.testing.assert_allclose(s["x_std_mc"], s["x_std_cov"], rtol=4 / np.sqrt(6000) + 0.01)
    assert np.all(s["x_std_cov"] < s["depth_std_cov"])
    np.testing.assert_array_equal(s["x_err_1deg"], s["x_err_1deg_plus"])
    np.testing.assert_array_equal(s["depth_err_1deg"], s["depth_err_1deg_plus"])
    # sigma scales the spreads linearly
    s2 = noise_study(distances=(1000.0, 2000.0), sigma=1.0, samples=3000, verged=False)
    np.testing.assert_allclose(s2["depth_std_cov"], 2 * s["depth_std_cov"], rtol=1e-9)


def test_views_need_two_and_say_how_many_they_got() -> None:
    CL, _ = rig(True)
    with pytest.raises(BadInput, match="need at least two views, got 1$"):
        triangulate_views(np.zeros((1, 4, 2)), np.stack([CL]))


def test_views_refuse_mismatched_shapes() -> None:
    CL, CR = rig(True)
    with pytest.raises(BadInput, match=r"pixels must be \(V, N, 2\) and campos \(V, 4, 4\)"):
        triangulate_views(np.zeros((2, 5, 2)), CL)  # one pose, not a stack
    with pytest.raises(BadInput, match=r"pixels must be \(V, N, 2\)"):
        triangulate_views(np.zeros((5, 2)), np.stack([CL, CR]))


def test_triangulate_undistorts_first(rng: np.random.Generator) -> None:
    """Distorted pixels of exact points give the points back; the covariance chains through."""
    cam = Camera(distortion=(-0.21, 0.13, 0.0011, -0.0007, -0.03))
    CL, CR = rig(True)
    P = scene(rng, 200)
    pl = cam.project((P - CL[:3, 3]) @ CL[:3, :3])
    pr = cam.project((P - CR[:3, 3]) @ CR[:3, :3])
    for method in METHODS:
        np.testing.assert_allclose(
            triangulate(pl, pr, CL, CR, method=method, camera=cam), P, atol=1e-6
        )
    # the pinhole model on distorted pixels is far off: the undistortion matters
    assert np.abs(triangulate(pl, pr, CL, CR) - P).max() > 10.0
    k = slice(0, 10)
    _, cov = triangulate(pl[k], pr[k], CL, CR, camera=cam, return_cov=True)
    J = np.empty((10, 3, 4))
    h = 1e-4
    for c in range(4):
        d = np.zeros(4)
        d[c] = h
        up = triangulate(pl[k] + d[:2], pr[k] + d[2:], CL, CR, camera=cam)
        down = triangulate(pl[k] - d[:2], pr[k] - d[2:], CL, CR, camera=cam)
        J[:, :, c] = (up - down) / (2 * h)
    np.testing.assert_allclose(cov, np.einsum("nik,njk->nij", J, J), rtol=1e-5, atol=1e-9)


# ------------------------------------------------------------------------ two different eyes
def _two_eyes_scene(rng: np.random.Generator, n: int = 200):
    """Verged cameras with different intrinsics (the right with its own lens), and points."""
    left = Camera(985.0, 1.03, (250.0, 258.0))
    right = Camera(1012.0, 0.98, (262.0, 249.0), distortion=(-0.08, 0.02, 1e-4, -2e-4, 0.0))
    phi, th_l, th_r = 0.05, 0.04, -0.04
    CL = campos_from_angles(phi, th_l, "left")
    CR = campos_from_angles(phi, th_r, "right")
    X = np.column_stack(
        [rng.uniform(-150, 150, n), rng.uniform(-150, 150, n), rng.uniform(1200, 2500, n)]
    )
    local_l = (X - CL[:3, 3]) @ CL[:3, :3]
    local_r = (X - CR[:3, 3]) @ CR[:3, :3]
    return left, right, CL, CR, X, left.project(local_l), right.project(local_r)


@pytest.mark.parametrize("method", METHODS)
def test_each_eye_with_its_own_intrinsics(method: str, rng: np.random.Generator) -> None:
    left, right, CL, CR, X, pl, pr = _two_eyes_scene(rng)
    got = triangulate(pl, pr, CL, CR, method=method, camera=left, camera_right=right)
    np.testing.assert_allclose(got, X, atol=1e-6)
    # one camera for both, the old way, is several mm off: the test can tell
    shared = triangulate(pl, pr, CL, CR, method=method, camera=left)
    assert np.abs(shared - X).max() > 5.0


@pytest.mark.parametrize("method", ["pinv", "midpoint"])
def test_two_eyes_covariance_is_the_finite_difference_jacobian(method: str, rng) -> None:
    left, right, CL, CR, _, pl, pr = _two_eyes_scene(rng, 5)
    _, cov = triangulate(
        pl, pr, CL, CR, method=method, camera=left, camera_right=right, return_cov=True, sigma=0.7
    )
    h = 1e-4
    for i in range(5):
        J = np.empty((3, 4))
        for k in range(4):
            d = np.zeros(4)
            d[k] = h
            up = triangulate(
                pl[i] + d[:2], pr[i] + d[2:], CL, CR, method=method, camera=left, camera_right=right
            )
            dn = triangulate(
                pl[i] - d[:2], pr[i] - d[2:], CL, CR, method=method, camera=left, camera_right=right
            )
            J[:, k] = (up - dn) / (2 * h)
        np.testing.assert_allclose(cov[i], 0.49 * J @ J.T, rtol=1e-4, atol=1e-6)


def test_camera_right_must_be_a_camera() -> None:
    with pytest.raises(BadInput, match="camera and camera_right must be Camera objects"):
        triangulate([255, 255], [255, 255], np.eye(4), np.eye(4), camera_right="right")
