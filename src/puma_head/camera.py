"""The pinhole camera of TR 259 §4 and §11, with the Section 13.2 constants.

Camera frame (CamPos): origin at the lens's front principal point, Z along the optic axis,
X right, Y down; the same axes as a ROS optical frame. A point (x, y, z) with z > 0 images at

    x^ = f x'' + cx,     y^ = f s y'' + cy,

in pixels with x^ right and y^ down, origin at the image's upper-left corner (PhysPixel shifts
the centre by (255, 255)). So K = [[f, 0, cx], [0, f s, cy], [0, 0, 1]]. Without distortion
(x'', y'') = (x', y') = (x / z, y / z), the report's model (§4). With OpenCV's Brown-Conrady
coefficients (k1, k2, p1, p2, k3), r^2 = x'^2 + y'^2 and

    x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2),
    y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y',

exactly as ``cv2.projectPoints`` (tested to 1e-9 px).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _kernels
from ._checks import as_array, indices_text
from .description import head_config
from .exceptions import BadInput, BehindCamera

__all__ = ["MEASURED_PIXELS_PER_DEGREE", "MIN_DEPTH", "Camera"]

#: [mm] Points nearer the lens plane than this are "at the lens": they have no pixel. Rounding
#: in a placement leaves ~1e-13 mm where the exact depth is 0, and 1 / z would then give a
#: pixel of ~1e18; 1e-6 mm is far below any depth a pixel means (at 1e-6 mm a point 1 nm off
#: the axis is already 1000 px from the centre).
MIN_DEPTH = 1e-6

_CAM = head_config()["camera"]

#: TR 259 §13.2's measured CAM_X_P_D and CAM_Y_P_D [px/deg], near the image centre at the
#: 134 cm standard focus distance. About 3.7 % above the model's f tan(1 deg).
MEASURED_PIXELS_PER_DEGREE = (
    float(_CAM["x_pixels_per_degree"]),
    float(_CAM["y_pixels_per_degree"]),
)


class Camera:
    """The report's camera model (§4), the same for both eyes.

    Args:
        f: effective focal length [px] (CAM_F).
        s: aspect ratio y/x (CAM_S).
        center: (cx, cy) [px], PhysPixel's shift.
        size: (width, height) [px] of the image. 512 x 512 is our reading: the report gives
            only the centre, 255.
        focus_distance: [mm] §15's ``Ca_Focus_Dist``; default the report's "standard focus
            distance" of 134 cm (§13.2), at which f and the pixels per degree were measured.
        fstop: §15's ``Ca_Fstop``; ``None`` (the report gives no value). Neither enters the
            pinhole model: they record the lens setting the intrinsics belong to.
        distortion: (k1, k2, p1, p2, k3), OpenCV's order; default none (the report's model).
        cx: [px] the principal point's x, if given instead of ``center``.
        cy: [px] the principal point's y, if given instead of ``center``.
    """

    def __init__(
        self,
        f: float = float(_CAM["f_px"]),
        s: float = float(_CAM["s"]),
        center: Any = tuple(_CAM["center_px"]),
        size: Any = tuple(_CAM["image_size_px"]),
        *,
        focus_distance: float = 1340.0,
        fstop: float | None = None,
        distortion: Any = (0.0, 0.0, 0.0, 0.0, 0.0),
        cx: float | None = None,
        cy: float | None = None,
    ) -> None:
        if cx is not None or cy is not None:
            center = (
                float(center[0]) if cx is None else cx,
                float(center[1]) if cy is None else cy,
            )
        vals = as_array([f, s], "f and s", (2,))
        if vals[0] <= 0 or vals[1] <= 0:
            raise BadInput(f"f and s must be positive, got f={f}, s={s}")
        c = as_array(center, "center", (2,))
        sz = as_array(size, "size", (2,))
        if c.ndim != 1 or sz.ndim != 1 or np.any(sz <= 0):
            raise BadInput(f"center and size must be two numbers, size positive; got {c}, {sz}")
        self.f, self.s = float(vals[0]), float(vals[1])
        self.center = (float(c[0]), float(c[1]))
        self.size = (int(sz[0]), int(sz[1]))
        extra = as_array(
            [focus_distance, 1.0 if fstop is None else fstop], "focus and f-stop", (2,)
        )
        if np.any(extra <= 0):
            raise BadInput(
                f"focus_distance and fstop must be positive, got {focus_distance}, {fstop}"
            )
        self.focus_distance = float(extra[0])
        self.fstop = None if fstop is None else float(extra[1])
        dist = as_array(distortion, "distortion", (5,))
        if dist.ndim != 1:
            raise BadInput(f"distortion must be (k1, k2, p1, p2, k3), got shape {dist.shape}")
        self.distortion = tuple(float(v) for v in dist)
        self.has_distortion = bool(np.any(dist != 0.0))

    def __repr__(self) -> str:
        extra = f", distortion={self.distortion}" if self.has_distortion else ""
        return f"Camera(f={self.f}, s={self.s}, center={self.center}, size={self.size}{extra})"

    def pinhole(self) -> Camera:
        """The same camera without its distortion (what :meth:`undistort` maps onto)."""
        return Camera(
            self.f,
            self.s,
            self.center,
            self.size,
            focus_distance=self.focus_distance,
            fstop=self.fstop,
        )

    @property
    def cx(self) -> float:
        """[px] The principal point's x^."""
        return self.center[0]

    @property
    def cy(self) -> float:
        """[px] The principal point's y^."""
        return self.center[1]

    @property
    def fy(self) -> float:
        """F s [px]: the focal length in y."""
        return self.f * self.s

    @property
    def K(self) -> np.ndarray:
        """(3, 3): the intrinsic matrix, as OpenCV's ``cameraMatrix``."""
        cx, cy = self.center
        return np.array([[self.f, 0.0, cx], [0.0, self.fy, cy], [0.0, 0.0, 1.0]])

    @property
    def C(self) -> np.ndarray:
        """(4, 4): the report's C (§4). Normalising C (x, y, z, 1) gives (x~, y~, f, 1)."""
        return np.array(
            [[self.f, 0, 0, 0], [0, self.fy, 0, 0], [0, 0, self.f, 0], [0, 0, 1, 0]], dtype=float
        )

    def project(self, points: Any, *, return_mask: bool = False) -> Any:
        """Pixels of camera-frame points.

        Args:
            points: (3,) or (N, 3) [mm] in the camera frame.
            return_mask: if True, points at or behind the lens plane (z <= :data:`MIN_DEPTH`)
                give NaN pixels and the call returns ``(pixels, valid)``; if False (default)
                they raise.

        Returns:
            (2,) or (N, 2) [px] (x^ right, y^ down), and with ``return_mask`` a bool (N,).

        Raises:
            BehindCamera: some z <= :data:`MIN_DEPTH`, naming their indices (unless
                ``return_mask``).
        """
        p = as_array(points, "points", (3,))
        if p.ndim == 2 and not self.has_distortion and _kernels.enabled(len(p)):
            out, valid = _kernels.project(p, self.f, self.fy, *self.center, MIN_DEPTH)
        else:
            out, valid = self._project_numpy(p)
        if not return_mask and not valid.all():
            raise BehindCamera(
                f"point(s) at or behind the lens plane (z <= {MIN_DEPTH:g} mm): index "
                f"{indices_text(~valid)}",
                np.flatnonzero(~valid),
            )
        return (out, valid) if return_mask else out

    def _project_numpy(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        z = p[..., 2]
        valid = z > MIN_DEPTH
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(valid, 1.0 / np.where(valid, z, 1.0), np.nan)
        x, y = p[..., 0] * inv, p[..., 1] * inv
        if self.has_distortion:
            x, y = self._distort(x, y)
        out = np.empty((*p.shape[:-1], 2))
        out[..., 0] = self.f * x + self.center[0]
        out[..., 1] = self.fy * y + self.center[1]
        return out, valid

    def _distort(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Brown-Conrady on normalised coordinates (x', y') -> (x'', y'')."""
        k1, k2, p1, p2, k3 = self.distortion
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xy = x * y
        return (
            x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * xy,
        )

    def distortion_jacobian(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The lens's Jacobian d(x'', y'')/d(x', y'): (..., 2, 2), unitless.

        Args:
            x: (...) normalised image x' = X / Z of undistorted points (no units).
            y: (...) normalised y' = Y / Z, the same shape.

        Returns:
            (..., 2, 2): the derivative of the distorted normalised point by the undistorted.
        """
        k1, k2, p1, p2, k3 = self.distortion
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d(radial)/d(r^2)
        J = np.empty((*np.shape(x), 2, 2))
        J[..., 0, 0] = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x
        J[..., 0, 1] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
        J[..., 1, 0] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
        J[..., 1, 1] = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x
        return J

    def undistort(self, pixels: Any, *, iterations: int = 20) -> np.ndarray:
        """The pixels a distortion-free camera (same f, s, cx, cy) would see: (..., 2) [px].

        Newton's method on the distortion, from the distorted point; it converges to ~1e-12 px
        inside the image for the moderate distortion of real lenses (tested against
        ``cv2.undistortPoints``).

        Args:
            pixels: (2,) or (N, 2) [px], as the camera recorded them.
            iterations: Newton steps (each is a few vectorised operations).

        Raises:
            BadInput: the inversion did not converge (a distortion too strong for the pixel).
        """
        px = as_array(pixels, "pixels", (2,))
        if not self.has_distortion:
            return px.copy()
        xd = (px[..., 0] - self.center[0]) / self.f
        yd = (px[..., 1] - self.center[1]) / self.fy
        x, y = xd.copy(), yd.copy()
        for _ in range(iterations):
            fx, fy_ = self._distort(x, y)
            ex, ey = fx - xd, fy_ - yd
            J = self.distortion_jacobian(x, y)
            det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                x = x - (J[..., 1, 1] * ex - J[..., 0, 1] * ey) / det
                y = y - (-J[..., 1, 0] * ex + J[..., 0, 0] * ey) / det
        fx, fy_ = self._distort(x, y)
        err = np.hypot(fx - xd, fy_ - yd) * self.f
        J = self.distortion_jacobian(x, y)
        # on the lens's own side of its fold the map keeps its orientation (det > 0) and does
        # not turn the image inside out (trace > 0): near the centre J is the identity
        det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
        unfolded = (det > 0) & (J[..., 0, 0] + J[..., 1, 1] > 0)
        if not np.all(np.isfinite(err) & (err < 1e-6) & unfolded):
            raise BadInput(
                f"undistort did not converge (residual {float(np.nanmax(err)):.3g} px): the "
                "distortion folds the image there"
            )
        out = np.empty_like(px)
        out[..., 0] = self.f * x + self.center[0]
        out[..., 1] = self.fy * y + self.center[1]
        return out

    def rays(self, pixels: Any) -> np.ndarray:
        """Unit viewing directions of pixels, in the camera frame.

        Args:
            pixels: (2,) or (N, 2) [px].

        Returns:
            (3,) or (N, 3): unit vectors with z > 0 (TR 259 §12's u).
        """
        px = self.undistort(pixels) if self.has_distortion else as_array(pixels, "pixels", (2,))
        d = np.empty(px.shape[:-1] + (3,))
        d[..., 0] = (px[..., 0] - self.center[0]) / self.f
        d[..., 1] = (px[..., 1] - self.center[1]) / self.fy
        d[..., 2] = 1.0
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        return d

    def in_image(self, pixels: Any) -> np.ndarray:
        """True for pixels inside the image, 0 <= x^ < width and 0 <= y^ < height."""
        px = as_array(pixels, "pixels", (2,))
        w, h = self.size
        return (px[..., 0] >= 0) & (px[..., 0] < w) & (px[..., 1] >= 0) & (px[..., 1] < h)

    def project_jacobian(self, points: Any) -> np.ndarray:
        """d(pixel)/d(point): (N, 2, 3) [px/mm] at camera-frame points (N, 3) [mm], z > 0."""
        p = as_array(points, "points", (3,))
        if not np.all(p[..., 2] > MIN_DEPTH):
            raise BehindCamera(
                f"project_jacobian needs z > {MIN_DEPTH:g} mm",
                np.flatnonzero(p[..., 2] <= MIN_DEPTH),
            )
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        # d(x', y')/d(point), then the distortion, then the focal lengths
        N = np.zeros(p.shape[:-1] + (2, 3))
        N[..., 0, 0] = 1.0 / z
        N[..., 0, 2] = -x / z**2
        N[..., 1, 1] = 1.0 / z
        N[..., 1, 2] = -y / z**2
        if self.has_distortion:
            N = self.distortion_jacobian(x / z, y / z) @ N
        N[..., 0, :] *= self.f
        N[..., 1, :] *= self.fy
        return N

    # ------------------------------------------------------------- pixels and angles
    def angles_from_pixels(self, pixels: Any) -> np.ndarray:
        """Exact (model) angles of pixels off the optic axis: atan(x~/f), atan(y~/(f s)) [rad].

        Args:
            pixels: (2,) or (N, 2) [px].

        Returns:
            (2,) or (N, 2) [rad]: the azimuth (right positive) and elevation (down positive)
            of each pixel's ray, each measured in its own plane through the optic axis.
        """
        px = as_array(pixels, "pixels", (2,))
        return np.stack(
            [
                np.arctan((px[..., 0] - self.center[0]) / self.f),
                np.arctan((px[..., 1] - self.center[1]) / self.fy),
            ],
            axis=-1,
        )

    def pixels_from_angles(self, angles: Any) -> np.ndarray:
        """Exact (model) inverse of :meth:`angles_from_pixels`: angles (…, 2) [rad] to px."""
        a = as_array(angles, "angles", (2,))
        if np.any(np.abs(a) >= np.pi / 2):
            raise BadInput("angles must be within (-90, 90) deg of the optic axis")
        return np.stack(
            [
                self.f * np.tan(a[..., 0]) + self.center[0],
                self.fy * np.tan(a[..., 1]) + self.center[1],
            ],
            axis=-1,
        )

    def angles_from_pixels_measured(self, pixels: Any) -> np.ndarray:
        """Angles [rad] from pixels with the report's measured CAM_X_P_D / CAM_Y_P_D (linear).

        TR 259 §13.2: accurate near the image centre, off by a few pixels in the periphery.
        """
        px = as_array(pixels, "pixels", (2,))
        kx, ky = MEASURED_PIXELS_PER_DEGREE
        return np.radians(
            np.stack(
                [(px[..., 0] - self.center[0]) / kx, (px[..., 1] - self.center[1]) / ky], axis=-1
            )
        )

    def pixels_from_angles_measured(self, angles: Any) -> np.ndarray:
        """Pixels from angles [rad] with the measured CAM_X_P_D / CAM_Y_P_D (linear)."""
        a = np.degrees(as_array(angles, "angles", (2,)))
        kx, ky = MEASURED_PIXELS_PER_DEGREE
        return np.stack([a[..., 0] * kx + self.center[0], a[..., 1] * ky + self.center[1]], -1)

    def pixels_per_degree_model(self) -> tuple[float, float]:
        """The model's pixels per degree at the image centre, f tan(1 deg) and f s tan(1 deg)."""
        t = float(np.tan(np.radians(1.0)))
        return (self.f * t, self.fy * t)
