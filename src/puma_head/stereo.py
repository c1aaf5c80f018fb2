"""Stereo triangulation: TR 259 §11 (pseudo-inverse) and §12 (Duda-Hart midpoint).

Also an optimal two-view method (Lindstrom 2010), N views, and first-order covariances.

Every function takes CamPos matrices (camera poses, (4, 4) [mm]) in one frame, FLANGE or LAB,
and returns points in that same frame. Work is done in the left camera's frame, which keeps
the numbers small and the normal equations well scaled.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from . import _kernels
from ._checks import as_array, blocks, check_finite, check_rigid, choice, indices_text, invert, skew
from .camera import Camera
from .exceptions import BadInput, BehindCamera, ParallelRays

__all__ = ["METHODS", "fundamental_matrix", "noise_study", "triangulate", "triangulate_views"]

METHODS = ("pinv", "midpoint", "optimal")
#: Default smallest angle between two rays [rad] that still gives a depth (about 0.2").
MIN_RAY_ANGLE = 1e-6


@functools.cache
def _default_camera() -> Camera:
    """The Section 4 camera, made once (35 us a call): read here, never changed."""
    return Camera()


def _pose(T: Any, name: str) -> np.ndarray:
    M = as_array(T, name, (4, 4))
    if M.ndim != 2:
        raise BadInput(f"{name} must be one pose of shape (4, 4), got {M.shape}")
    check_rigid(M, name)
    return M


def _pixels(px: Any, name: str, finite: bool = True) -> np.ndarray:
    a = as_array(px, name, (2,), finite=finite)
    if a.ndim > 2:
        raise BadInput(f"{name} must have shape (2,) or (N, 2), got {a.shape}")
    return a.reshape(-1, 2)


def fundamental_matrix(
    campos_left: Any, campos_right: Any, camera: Camera | None = None
) -> np.ndarray:
    """F (3, 3) with x_R^T F x_L = 0 for homogeneous pixels (x^, y^, 1) of one scene point."""
    cam = camera or _default_camera()
    T_lr = invert(_pose(campos_left, "campos_left")) @ _pose(campos_right, "campos_right")
    R_rl = T_lr[:3, :3].T  # left-camera coordinates to right-camera coordinates
    t_rl = -R_rl @ T_lr[:3, 3]
    tx = skew(t_rl)
    Kinv = np.linalg.inv(cam.K)
    return Kinv.T @ (tx @ R_rl) @ Kinv


def _normalised(px: np.ndarray, cam: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Ray directions (x~/f, y~/(f s), 1), unnormalised, as two (N,) arrays x and y."""
    return (px[:, 0] - cam.center[0]) / cam.f, (px[:, 1] - cam.center[1]) / cam.fy


def triangulate(
    px_left: Any,
    px_right: Any,
    campos_left: Any,
    campos_right: Any,
    *,
    method: str = "pinv",
    camera: Camera | None = None,
    on_degenerate: str = "raise",
    min_angle: float = MIN_RAY_ANGLE,
    return_cov: bool = False,
    sigma: float = 1.0,
    camera_right: Camera | None = None,
) -> Any:
    """3-D points from pixel pairs seen by the two cameras.

    Args:
        px_left: (N, 2) or (2,) [px] in the left camera.
        px_right: (N, 2) or (2,) [px] in the right camera, the same scene points in order.
        campos_left: (4, 4) [mm] the left camera's pose (CamPos) in some frame F.
        campos_right: (4, 4) [mm] the right camera's pose in the same frame F.
        method: ``"pinv"`` (§11's four linear equations by least squares), ``"midpoint"``
            (§12, Duda and Hart: the midpoint of the common perpendicular, with u_R rotated by
            CamPosL^-1 CamPosR for verged cameras) or ``"optimal"`` (Lindstrom's 2010 two-step
            correction of both pixels onto the epipolar constraint, minimising the squared
            pixel error, then the exact intersection).
        camera: the intrinsics (of the left eye, if ``camera_right`` is given); default
            :class:`Camera` ().
        camera_right: the right eye's intrinsics when they differ (a calibrated head:
            ``Robot.camera_for("right")``); default ``camera``. Each eye's pixels are then
            undistorted by its own lens, and the right eye's are carried onto the left's
            pinhole through their rays, so ``"midpoint"`` is exact; ``"pinv"`` and
            ``"optimal"`` weigh the right eye's equations as if it had the left's focal length
            (a difference of f_R / f_L - 1, about 1 % for a real pair).
        on_degenerate: ``"raise"`` (default) or ``"nan"``: return NaN rows and a mask for
            parallel rays and points behind a camera instead of raising.
        min_angle: rays closer than this to parallel [rad] are degenerate.
        return_cov: also return each point's first-order covariance (N, 3, 3) [mm^2], from
            the method's own Jacobian, for isotropic pixel noise ``sigma`` [px].
        sigma: the pixel noise's standard deviation [px] for ``return_cov``.

    Returns:
        points (N, 3) [mm] in frame F ((3,) for a single pair); then ``cov`` if
        ``return_cov``; then ``valid`` (N,) if ``on_degenerate="nan"``.

    Raises:
        ParallelRays: rays (nearly) parallel, naming the offending indices.
        BehindCamera: a point that triangulates behind either camera.
        BadInput: shapes that do not match, NaN or inf, an unknown method.
    """
    _check_options(method, on_degenerate, min_angle, sigma)
    single = np.ndim(px_left) == 1 and np.ndim(px_right) == 1
    # NaN and inf are found by the compiled kernel in its own pass, where it is taken (a
    # numpy check of both arrays costs 2.7 ms of a million pairs' 19 ms); else here
    pl = _pixels(px_left, "px_left", finite=False)
    pr = _pixels(px_right, "px_right", finite=False)
    compiled = method != "optimal" and _kernels.enabled(len(pl))
    if pl.shape != pr.shape:
        raise BadInput(
            f"px_left and px_right must have the same length, got {len(pl)} and {len(pr)}"
        )
    cam_l = camera or _default_camera()
    cam_r = cam_l if camera_right is None else camera_right
    if not isinstance(cam_l, Camera) or not isinstance(cam_r, Camera):
        raise BadInput("camera and camera_right must be Camera objects")
    # a lens with distortion, or two eyes: undistort each eye by its own lens, carry the right
    # eye's pixels onto the left's pinhole, then the pinhole equations of §11 and §12
    undistorted = cam_l.has_distortion or cam_r.has_distortion or cam_r is not cam_l
    if undistorted or not compiled:
        check_finite(pl, "px_left")
        check_finite(pr, "px_right")
    pl_seen, pr_seen = pl, pr
    cam, pl, pr = _onto_left_pinhole(pl, pr, cam_l, cam_r) if undistorted else (cam_l, pl, pr)
    CL, CR = _pose(campos_left, "campos_left"), _pose(campos_right, "campos_right")
    T_lr = invert(CL) @ CR  # the right camera in the left camera's frame
    sin2 = np.sin(min_angle) ** 2
    if compiled:
        X_out, parallel, behind, nonfinite = _kernels.triangulate(
            pl, pr, cam, CL, T_lr, invert(T_lr), sin2, method == "pinv"
        )
        if nonfinite:
            check_finite(pl, "px_left")
            check_finite(pr, "px_right")
        X = None  # in the left camera's frame: only the covariance needs it
    else:
        n = len(pl)
        X, X_out = np.empty((n, 3)), np.empty((n, 3))
        parallel, behind = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        for s in blocks(n):  # cache-sized blocks: these formulas are bound by memory traffic
            X[s], parallel[s], behind[s] = _triangulate_left_frame(
                pl[s], pr[s], cam, T_lr, CL, CR, method, sin2
            )
            with np.errstate(invalid="ignore", over="ignore"):
                X_out[s] = _transform(CL, X[s])

    if on_degenerate == "raise":
        _refuse_degenerate(parallel, behind, min_angle)
    valid = ~(parallel | behind)
    out: list[Any] = []
    if on_degenerate == "nan":
        X_out[~valid] = np.nan
    out.append(X_out[0] if single else X_out)
    if return_cov:
        if X is None:
            X = _transform(invert(CL), X_out)
        J = _jacobian(method, X, *_normalised(pl, cam), *_normalised(pr, cam), T_lr, cam)
        if undistorted:  # chain through d(pixel used)/d(pixel seen) of each eye
            J = J @ _seen_jacobian(pl_seen, pr_seen, cam, cam_l, cam_r)
        J = np.einsum("ij,njk->nik", CL[:3, :3], J)  # (N, 3, 4): in frame F
        cov = sigma**2 * np.einsum("nik,njk->nij", J, J)
        if on_degenerate == "nan":
            cov[~valid] = np.nan
        out.append(cov[0] if single else cov)
    if on_degenerate == "nan":
        out.append(valid[0] if single else valid)
    return out[0] if len(out) == 1 else tuple(out)


def _check_options(method: str, on_degenerate: str, min_angle: Any, sigma: Any) -> None:
    """:func:`triangulate`'s options, checked: ``min_angle`` [rad], ``sigma`` [px]."""
    choice(method, "method", METHODS)
    choice(on_degenerate, "on_degenerate", ("raise", "nan"))
    if not (isinstance(min_angle, int | float) and 0.0 <= min_angle < np.pi / 2):
        raise BadInput(f"min_angle must be in [0, pi/2) [rad], got {min_angle!r}")
    if not (isinstance(sigma, int | float) and math.isfinite(sigma) and sigma >= 0.0):
        raise BadInput(f"sigma must be a finite, non-negative number [px], got {sigma!r}")


def _refuse_degenerate(parallel: np.ndarray, behind: np.ndarray, min_angle: float) -> None:
    """Raise for the pairs (N,) with parallel rays (within ``min_angle`` [rad]) or behind a camera.

    The exception names them.
    """
    if parallel.any():
        raise ParallelRays(
            f"rays (nearly) parallel, closer than {min_angle:g} rad: pair index "
            f"{indices_text(parallel)}",
            np.flatnonzero(parallel),
        )
    if behind.any():
        raise BehindCamera(
            f"point(s) triangulate behind a camera: pair index {indices_text(behind)}",
            np.flatnonzero(behind),
        )


def _onto_left_pinhole(pl: np.ndarray, pr: np.ndarray, cam_l: Camera,
                       cam_r: Camera) -> tuple[Camera, np.ndarray, np.ndarray]:  # fmt: skip
    """Both eyes' pixels (N, 2) [px] on the left eye's pinhole, and that pinhole camera.

    Each eye's are undistorted by its own lens; the right eye's are carried through its rays.
    """
    if cam_l.has_distortion:
        pl = cam_l.undistort(pl)
    if cam_r.has_distortion:
        pr = cam_r.undistort(pr)
    cam = cam_l.pinhole()
    if cam_r is not cam_l:
        pr = cam.project(cam_r.pinhole().rays(pr))
    return cam, pl, pr


def _seen_jacobian(pl_seen: np.ndarray, pr_seen: np.ndarray, cam: Camera, cam_l: Camera,
                   cam_r: Camera) -> np.ndarray:  # fmt: skip
    """(N, 4, 4) d(pixels used)/d(pixels seen) of both eyes [px/px], for the covariance."""
    D = np.zeros((len(pl_seen), 4, 4))
    D[:, :2, :2] = _undistort_jacobian(cam_l, pl_seen) if cam_l.has_distortion else np.eye(2)
    D[:, 2:, 2:] = _undistort_jacobian(cam_r, pr_seen) if cam_r.has_distortion else np.eye(2)
    if cam_r is not cam_l:  # the right eye's pinhole onto the left's: a scaling of each axis
        D[:, 2:, 2:] = np.diag([cam.f / cam_r.f, cam.fy / cam_r.fy]) @ D[:, 2:, 2:]
    return D


def _undistort_jacobian(cam: Camera, seen: np.ndarray) -> np.ndarray:
    """(N, 2, 2) d(undistorted pixel)/d(seen pixel): the inverse of the distortion's Jacobian."""
    ideal = cam.undistort(seen)
    x = (ideal[:, 0] - cam.center[0]) / cam.f
    y = (ideal[:, 1] - cam.center[1]) / cam.fy
    S = np.diag([cam.f, cam.fy])
    Dp = S @ cam.distortion_jacobian(x, y) @ np.linalg.inv(S)  # d(seen)/d(ideal), in pixels
    return np.linalg.inv(Dp)


def _transform(T: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Apply a (4, 4) transform to points (N, 3), column by column (no BLAS call)."""
    out = np.empty_like(X)
    for k in range(3):
        out[:, k] = T[k, 0] * X[:, 0] + T[k, 1] * X[:, 1] + T[k, 2] * X[:, 2] + T[k, 3]
    return out


def _directions(pl: np.ndarray, pr: np.ndarray, cam: Camera, R: np.ndarray) -> tuple:
    """Both rays in the left camera's frame, unnormalised, and their dot products.

    d_L = (x_L, y_L, 1) and d_R = R (x_R, y_R, 1) (§12's u_R rotated for verged cameras).
    Returns x_L, y_L, x_R, y_R (ray units, right camera), d_R's three components, d_L.d_L,
    d_R.d_R and d_L.d_R.
    """
    xl, yl = _normalised(pl, cam)
    xr0, yr0 = _normalised(pr, cam)
    xr = R[0, 0] * xr0 + R[0, 1] * yr0 + R[0, 2]
    yr = R[1, 0] * xr0 + R[1, 1] * yr0 + R[1, 2]
    zr = R[2, 0] * xr0 + R[2, 1] * yr0 + R[2, 2]
    dll = xl * xl + yl * yl + 1.0
    drr = xr * xr + yr * yr + zr * zr
    dlr = xl * xr + yl * yr + zr
    return xl, yl, xr0, yr0, xr, yr, zr, dll, drr, dlr


def _triangulate_left_frame(pl, pr, cam, T_lr, CL, CR, method, sin2):
    """The numpy path: (X in the left camera's frame, parallel, behind), each per pair."""
    R, t = T_lr[:3, :3], T_lr[:3, 3]
    xl, yl, xr0, yr0, xr, yr, zr, dll, drr, dlr = _directions(pl, pr, cam, R)
    # d_L x d_R vanishes for parallel rays: |d_L x d_R|^2 = dll drr - dlr^2
    parallel = ~(dll * drr - dlr * dlr > sin2 * dll * drr)
    if method == "optimal":
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            pl_c, pr_c = _lindstrom(pl, pr, fundamental_matrix(CL, CR, cam))
        xl, yl, xr0, yr0, xr, yr, zr, dll, drr, dlr = _directions(pl_c, pr_c, cam, R)
    # degenerate pairs give inf/NaN here; they are flagged, never returned silently
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if method == "pinv":
            X = _pinv_left_frame(xl, yl, xr0, yr0, T_lr, cam)
        else:
            X = _midpoint(xl, yl, xr, yr, zr, dll, drr, dlr, t)
        # depth in each camera: z in the left frame, and in the right camera's frame
        z_right = (X - t) @ R[:, 2]
        behind = ~((X[:, 2] > 0) & (z_right > 0)) & ~parallel
    return X, parallel, behind


def _midpoint(xl, yl, xr, yr, zr, dll, drr, dlr, t) -> np.ndarray:
    """§12 with unnormalised directions d_L, d_R (the same midpoint as with unit u)."""
    # a_L d_L - (delta + a_R d_R) minimal: [dll, -dlr; -dlr, drr] (aL, aR) = (dL.delta, -dR.delta)
    bl = xl * t[0] + yl * t[1] + t[2]
    br = xr * t[0] + yr * t[1] + zr * t[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / (dll * drr - dlr * dlr)
        a_l = (drr * bl - dlr * br) * inv
        a_r = (dlr * bl - dll * br) * inv
    X = np.empty((xl.shape[0], 3))
    X[:, 0] = 0.5 * (a_l * xl + t[0] + a_r * xr)
    X[:, 1] = 0.5 * (a_l * yl + t[1] + a_r * yr)
    X[:, 2] = 0.5 * (a_l + t[2] + a_r * zr)
    return X


def _pinv_rows(x, y, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """§11's two equations for one camera, in ray units (divided by f and f s).

    (x T2 - T0) . X = T03 - x T23 and (y T2 - T1) . X = T13 - y T23, T world->camera.
    """
    A = np.empty((x.shape[0], 2, 3))
    b = np.empty((x.shape[0], 2))
    A[:, 0, :] = x[:, None] * T[2, :3] - T[0, :3]
    A[:, 1, :] = y[:, None] * T[2, :3] - T[1, :3]
    b[:, 0] = T[0, 3] - x * T[2, 3]
    b[:, 1] = T[1, 3] - y * T[2, 3]
    return A, b


def _solve_normal(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least squares of stacked rows (N, k, 3) X = (N, k), by the 3x3 normal equations."""
    M = np.einsum("nki,nkj->nij", A, A)
    r = np.einsum("nki,nk->ni", A, b)
    return _solve3(
        M[:, 0, 0],
        M[:, 0, 1],
        M[:, 0, 2],
        M[:, 1, 1],
        M[:, 1, 2],
        M[:, 2, 2],
        r[:, 0],
        r[:, 1],
        r[:, 2],
    )


def _solve3(a, b, c, d, e, f, r0, r1, r2) -> np.ndarray:
    """Solve symmetric 3x3 systems [[a, b, c], [b, d, e], [c, e, f]] X = r by the adjugate.

    Every argument is an (N,) array: contiguous columns, vectorised, no per-point loop.
    """
    A00 = d * f - e * e
    A01 = c * e - b * f
    A02 = b * e - c * d
    A11 = a * f - c * c
    A12 = b * c - a * e
    A22 = a * d - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / (a * A00 + b * A01 + c * A02)
    X = np.empty((a.shape[0], 3))
    X[:, 0] = (A00 * r0 + A01 * r1 + A02 * r2) * inv
    X[:, 1] = (A01 * r0 + A11 * r1 + A12 * r2) * inv
    X[:, 2] = (A02 * r0 + A12 * r1 + A22 * r2) * inv
    return X


def _pinv_left_frame(xl, yl, xr, yr, T_lr, cam) -> np.ndarray:
    """§11 in the left camera's frame, where the left camera's T is the identity.

    The four rows, in pixel units (TR 259 multiplies by f and f s), are
    f (-1, 0, x_L), f s (0, -1, y_L), f (x_R T2 - T0), f s (y_R T2 - T1), with right-hand
    sides 0, 0, f (T03 - x_R T23), f s (T13 - y_R T23); T = the right camera's world->camera.
    The 3x3 normal equations are formed entry by entry, with no (N, 4, 3) temporaries.
    """
    T = invert(T_lr)
    f, fy = cam.f, cam.fy
    f2, fy2 = f * f, fy * fy
    # right rows: u = f (xr T2 - T0), w = fy (yr T2 - T1)
    u0, u1, u2 = (
        f * (xr * T[2, 0] - T[0, 0]),
        f * (xr * T[2, 1] - T[0, 1]),
        f * (xr * T[2, 2] - T[0, 2]),
    )
    w0, w1, w2 = (
        fy * (yr * T[2, 0] - T[1, 0]),
        fy * (yr * T[2, 1] - T[1, 1]),
        fy * (yr * T[2, 2] - T[1, 2]),
    )
    bu = f * (T[0, 3] - xr * T[2, 3])
    bw = fy * (T[1, 3] - yr * T[2, 3])
    return _solve3(
        f2 + u0 * u0 + w0 * w0,
        u0 * u1 + w0 * w1,
        -f2 * xl + u0 * u2 + w0 * w2,
        fy2 + u1 * u1 + w1 * w1,
        -fy2 * yl + u1 * u2 + w1 * w2,
        f2 * xl * xl + fy2 * yl * yl + u2 * u2 + w2 * w2,
        u0 * bu + w0 * bw,
        u1 * bu + w1 * bw,
        u2 * bu + w2 * bw,
    )


def _lindstrom(pl: np.ndarray, pr: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lindstrom (2010) niter2: the pixel pair nearest (pl, pr) with pr^T F pl = 0."""
    # In the paper's notation x^T E x' = 0 with x = pr, x' = pl, E = F.
    E = F
    Et = E[:2, :2]
    x = np.column_stack([pr, np.ones(len(pr))])
    xp = np.column_stack([pl, np.ones(len(pl))])
    n = (xp @ E.T)[:, :2]  # S E x'
    npr = (x @ E)[:, :2]  # S E^T x
    a = np.einsum("ni,ij,nj->n", n, Et, npr)
    b = 0.5 * (np.einsum("ni,ni->n", n, n) + np.einsum("ni,ni->n", npr, npr))
    c = np.einsum("ni,ij,nj->n", x, E, xp)
    d = np.sqrt(np.maximum(b * b - a * c, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = c / (b + d)
        dx = lam[:, None] * n
        dxp = lam[:, None] * npr
        n = n - dxp @ Et.T
        npr = npr - dx @ Et
        lam = lam * 2.0 * d / (np.einsum("ni,ni->n", n, n) + np.einsum("ni,ni->n", npr, npr))
    dx = lam[:, None] * n
    dxp = lam[:, None] * npr
    return pl - dxp, pr - dx


def _jacobian(method, X, xl, yl, xr0, yr0, T_lr, cam) -> np.ndarray:
    """dX/d(x^_L, y^_L, x^_R, y^_R): (N, 3, 4) [mm/px], X in the left camera's frame."""
    n = X.shape[0]
    R, t = T_lr[:3, :3], T_lr[:3, 3]
    T_rl = invert(T_lr)
    if method == "pinv":
        # Implicit differentiation of the normal equations A^T (A X - b) = 0 (§11). Pixel p_i
        # changes row i of A by T2[:3] (in ray units) and b_i by -T23: so d(A X - b)_i = z_c.
        A = np.empty((n, 4, 3))
        b = np.empty((n, 4))
        A[:, 0, :], A[:, 1, :] = (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0)
        A[:, 0, 2], A[:, 1, 2] = xl, yl
        b[:, :2] = 0.0
        A[:, 2:], b[:, 2:] = _pinv_rows(xr0, yr0, T_rl)
        scale = np.array([cam.f, cam.fy, cam.f, cam.fy])
        A *= scale[None, :, None]
        b *= scale[None, :]
        r = np.einsum("nki,ni->nk", A, X) - b
        M = np.einsum("nki,nkj->nij", A, A)
        z_l = X[:, 2]
        z_r = X @ T_rl[2, :3] + T_rl[2, 3]
        T2 = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], T_rl[2, :3], T_rl[2, :3]])
        z = np.stack([z_l, z_l, z_r, z_r], axis=1)  # (N, 4)
        # Row i in pixel units is scale_i (x_i T2 - T0) with x_i = (x^ - c) / scale_i: so
        # d(row_i)/d(pixel_i) = T2 and d(b_i)/d(pixel_i) = -T23, whatever the scale.
        rhs = r[:, :, None] * T2[None] + A * z[:, :, None]  # (N, 4, 3), one per pixel
        Minv = np.linalg.inv(M)
        return -np.einsum("nij,nkj->nik", Minv, rhs)
    if method == "optimal":
        # First order, the optimal estimate's covariance is the Fisher bound (J^T J)^-1 J^T:
        # its Jacobian is the pseudo-inverse of the projection's Jacobian.
        Jp = np.zeros((n, 4, 3))
        Jp[:, :2] = cam.project_jacobian(X)
        Xr = X @ T_rl[:3, :3].T + T_rl[:3, 3]
        Jp[:, 2:] = cam.project_jacobian(Xr) @ T_rl[:3, :3]
        return np.linalg.pinv(Jp)
    # midpoint: X minimises sum_c |(I - u u^T)(X - o_c)|^2 over the two rays. Implicitly,
    # (P_L + P_R) dX = -(dP_L (X - o_L) + dP_R (X - o_R)), dP v = -(du (u.v) + u (du.v)).
    dl = np.stack([xl, yl, np.ones(n)], axis=1)
    dr = np.stack([xr0, yr0, np.ones(n)], axis=1) @ R.T
    out = np.zeros((n, 3, 4))
    P = np.zeros((n, 3, 3))
    terms = []
    for d, o, Rc, k in ((dl, np.zeros(3), np.eye(3), 0), (dr, t, R, 2)):
        norm = np.linalg.norm(d, axis=1, keepdims=True)
        u = d / norm
        P += np.eye(3) - u[:, :, None] * u[:, None, :]
        v = X - o
        uv = np.einsum("ni,ni->n", u, v)
        for j, fj in ((0, cam.f), (1, cam.fy)):
            dd = np.zeros((n, 3))
            dd[:] = Rc[:, j] / fj  # d(direction)/d(pixel j)
            du = (dd - u * np.einsum("ni,ni->n", u, dd)[:, None]) / norm
            dPv = -(du * uv[:, None] + u * np.einsum("ni,ni->n", du, v)[:, None])
            terms.append((k + j, dPv))
    Pinv = np.linalg.inv(P)
    for col, dPv in terms:
        out[:, :, col] = -np.einsum("nij,nj->ni", Pinv, dPv)
    return out


def triangulate_views(pixels: Any, campos: Any, *, camera: Camera | None = None) -> np.ndarray:
    """Points from V >= 2 views by §11's pseudo-inverse, extended to all 2V equations.

    Args:
        pixels: (V, N, 2) [px]: view v's pixel of point n.
        campos: (V, 4, 4) [mm]: each view's camera pose in one frame F.
        camera: the intrinsics of every view; default :class:`Camera` ().

    Returns:
        (N, 3) [mm] in frame F. With two views it equals ``triangulate(method="pinv")``.

    Raises:
        BadInput: shapes that do not match, fewer than two views, NaN or inf.
    """
    px = as_array(pixels, "pixels", (2,))
    C = as_array(campos, "campos", (4, 4))
    if px.ndim != 3 or C.ndim != 3 or px.shape[0] != C.shape[0]:
        raise BadInput(
            f"pixels must be (V, N, 2) and campos (V, 4, 4) with the same V, got "
            f"{px.shape} and {C.shape}"
        )
    if px.shape[0] < 2:
        raise BadInput(f"need at least two views, got {px.shape[0]}")
    check_rigid(C, "campos")
    cam = camera or _default_camera()
    V, N = px.shape[:2]
    base = C[0]
    A = np.empty((N, 2 * V, 3))
    b = np.empty((N, 2 * V))
    for v in range(V):  # a loop over the few views, never over the N points
        T = invert(invert(base) @ C[v])  # frame of view 0 -> camera v
        x, y = _normalised(px[v], cam)
        Av, bv = _pinv_rows(x, y, T)
        A[:, 2 * v : 2 * v + 2] = Av
        b[:, 2 * v : 2 * v + 2] = bv
    A[:, 0::2] *= cam.f
    b[:, 0::2] *= cam.f
    A[:, 1::2] *= cam.fy
    b[:, 1::2] *= cam.fy
    X = _solve_normal(A, b)
    return X @ base[:3, :3].T + base[:3, 3]


def noise_study(
    distances: Any = (500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 4000.0),
    *,
    sigma: float = 1.0,
    samples: int = 4000,
    method: str = "pinv",
    verged: bool = True,
    seed: int = 259,
) -> dict[str, Any]:
    """Depth and lateral error of the Rochester head's stereo against distance (§11's claim).

    Points straight ahead of the head, midway between the eyes, at each distance [mm]. The
    cameras are verged on each point (``verged``) or parallel. For each, the first-order
    covariance from :func:`triangulate` and a Monte Carlo with pixel noise ``sigma`` [px].
    Also the report's second figure: the x error from a 1 degree error in one azimuth.

    Returns:
        A mapping of arrays (one entry per distance): ``distance`` [mm];
        ``depth_std_cov``, ``depth_std_mc``, ``x_std_cov``, ``x_std_mc`` [mm] for ``sigma``
        px on all four pixel coordinates; ``depth_per_px`` [mm], the depth error from 1 px in
        the left x^ alone (half the spread of +-1 px); for 1 degree of left azimuth error,
        ``x_err_1deg_plus`` / ``x_err_1deg_minus`` and ``depth_err_1deg_plus`` /
        ``depth_err_1deg_minus`` [mm] (the eye believes theta_L + 1 deg, or - 1 deg: the
        error is not symmetric) and the linearised slopes ``x_per_deg`` and ``depth_per_deg``
        [mm/deg]; ``x_err_1deg`` and ``depth_err_1deg`` are the + 1 deg values; plus
        ``baseline`` [mm] and the settings.
    """
    from .head import HeadGeometry, aim_in_flange, campos_from_angles

    g = HeadGeometry.default()
    cam = Camera()
    rng = np.random.default_rng(seed)
    d = np.asarray(distances, dtype=float)
    mid_x = 0.5 * (g.left + g.right)
    keys = (
        "depth_std_cov",
        "depth_std_mc",
        "x_std_cov",
        "x_std_mc",
        "depth_per_px",
        "x_err_1deg",
        "depth_err_1deg",
        "x_err_1deg_plus",
        "x_err_1deg_minus",
        "depth_err_1deg_plus",
        "depth_err_1deg_minus",
        "x_per_deg",
        "depth_per_deg",
    )
    res: dict[str, Any] = {k: np.empty(d.shape) for k in keys}
    for i, z in enumerate(d):
        p = np.array([mid_x, g.neck + g.alt, z])
        a = aim_in_flange(p) if verged else np.zeros(3)
        CL = campos_from_angles(a[0], a[1], "left", g)
        CR = campos_from_angles(a[0], a[2], "right", g)
        pl = cam.project((p - CL[:3, 3]) @ CL[:3, :3])
        pr = cam.project((p - CR[:3, 3]) @ CR[:3, :3])
        _, cov = triangulate(
            pl, pr, CL, CR, method=method, return_cov=True, sigma=sigma, camera=cam
        )
        nl = pl + rng.normal(0.0, sigma, (samples, 2))
        nr = pr + rng.normal(0.0, sigma, (samples, 2))
        X = triangulate(nl, nr, CL, CR, method=method, camera=cam, on_degenerate="nan")[0]
        X = X[np.isfinite(X).all(axis=1)]
        res["depth_std_cov"][i] = np.sqrt(cov[2, 2])
        res["x_std_cov"][i] = np.sqrt(cov[0, 0])
        res["depth_std_mc"][i] = X[:, 2].std()
        res["x_std_mc"][i] = X[:, 0].std()
        # the report's "one-pixel error in x^": the left pixel off by +-1 px
        up = triangulate(pl + (1.0, 0.0), pr, CL, CR, method=method, camera=cam)
        down = triangulate(pl - (1.0, 0.0), pr, CL, CR, method=method, camera=cam)
        res["depth_per_px"][i] = 0.5 * abs(up[2] - down[2])
        # the report's "one degree error in azimuth": the left eye believes theta_L +- 1 deg;
        # 1e-4 deg either side gives the linearised slope at the true azimuth
        h = 1e-4
        errs = {}
        for deg in (1.0, -1.0, h, -h):
            CLe = campos_from_angles(a[0], a[1] + np.radians(deg), "left", g)
            errs[deg] = triangulate(pl, pr, CLe, CR, method=method, camera=cam) - p
        for sign, deg in (("plus", 1.0), ("minus", -1.0)):
            res[f"x_err_1deg_{sign}"][i] = abs(errs[deg][0])
            res[f"depth_err_1deg_{sign}"][i] = abs(errs[deg][2])
        slope = (errs[h] - errs[-h]) / (2 * h)
        res["x_per_deg"][i], res["depth_per_deg"][i] = abs(slope[0]), abs(slope[2])
        res["x_err_1deg"][i] = res["x_err_1deg_plus"][i]
        res["depth_err_1deg"][i] = res["depth_err_1deg_plus"][i]
    res.update(
        distance=d,
        baseline=g.right - g.left,
        sigma=sigma,
        samples=samples,
        method=method,
        verged=verged,
    )
    return res
