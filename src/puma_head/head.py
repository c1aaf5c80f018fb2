"""The Rochester head: CamPos both ways (TR 259 §6, §8) and aiming at a point (§10).

The per-eye chain, in FLANGE, with the Section 13.1 constants from ``rochester_head.yaml``:

    CamPos = Tr(0,NECK,0) . Tr(EYE_X,0,0) . Rx(phi) . Tr(0,ALT,0) . Ry(theta) . Tr(0,0,AZ).

Aiming (§10, corrected, notes item 9): with the point (x, y, z) measured from the eye's CamAxis
point (FLANGE minus (EYE_X, NECK, 0)),

    h = sqrt(y^2 + z^2),   phi = atan2(-y, z) - asin(|ALT| / h),
    theta = atan2(x, z cos(phi) - y sin(phi)).

The report's formula is this one, with d = 65.1 mm the distance from the pitch axis to the camera
axis, but with (x, y, z) measured from the FLANGE origin: that misses by ~128 px (errata, §10).
Both cameras get the same phi: their CamAxis points lie on the one pitch axis.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._checks import as_array, check_rigid, choice
from .camera import Camera
from .description import head_config
from .exceptions import BadInput, CannotAim

_F64 = np.dtype(np.float64)

__all__ = [
    "EYES",
    "HEAD_JOINTS",
    "HeadGeometry",
    "NotAHeadPose",
    "aim_from_flange_pose",
    "aim_in_flange",
    "angles_from_campos",
    "campos_from_angles",
    "read_head",
]

#: The two eyes, in the order every per-eye array uses: left, then right.
EYES = ("left", "right")
#: The head's joint names: the shared altitude phi, then theta_L and theta_R.
HEAD_JOINTS = ("altitude", "azimuth_left", "azimuth_right")


class NotAHeadPose(BadInput):
    """A CamPos matrix that no (phi, theta) of the head produces."""


@dataclass(frozen=True)
class HeadGeometry:
    """The Section 13.1 head constants [mm], in FLANGE axes, and the head's limits [rad]."""

    neck: float
    left: float
    right: float
    alt: float
    az: float
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    #: per-eye AZ_OFFSET [mm] of a calibrated head; None: both are ``az``
    az_left: float | None = None
    az_right: float | None = None

    @classmethod
    def default(cls) -> HeadGeometry:
        """The head of ``urdf/config/rochester_head.yaml``, parsed once per process."""
        return _default_geometry()

    @classmethod
    def from_config(cls, cfg: dict[str, Any] | None = None) -> HeadGeometry:
        """Read a head YAML's constants: ``urdf/config/rochester_head.yaml`` by default."""
        cfg = head_config() if cfg is None else cfg
        h, j = cfg["head"], cfg["joints"]
        names = HEAD_JOINTS
        return cls(
            neck=float(h["neck_offset_mm"]),
            left=float(h["left_offset_mm"]),
            right=float(h["right_offset_mm"]),
            alt=float(h["alt_offset_mm"]),
            az=float(h["az_offset_mm"]),
            lower=tuple(math.radians(j[n]["lower_deg"]) for n in names),  # type: ignore[arg-type]
            upper=tuple(math.radians(j[n]["upper_deg"]) for n in names),  # type: ignore[arg-type]
            az_left=float(h["az_offset_left_mm"]) if "az_offset_left_mm" in h else None,
            az_right=float(h["az_offset_right_mm"]) if "az_offset_right_mm" in h else None,
        )

    def eye_x(self, eye: str) -> float:
        """EYE_X [mm]: LEFT_OFFSET or RIGHT_OFFSET."""
        return self.left if choice(eye, "eye", EYES) == "left" else self.right

    def aim_one(self, x: float, y: float, z: float) -> np.ndarray | None:
        """The scalar fast path of :func:`aim_in_flange` for one FLANGE point [mm].

        Returns (3,) [rad], or None when the point cannot be aimed at (the caller then asks
        :func:`aim_in_flange` for the reason).
        """
        neck, alt, d, left, right, az_l, az_r, lo0, hi0, lo1, hi1, lo2, hi2 = self._aim_constants
        yr = y - neck
        h = math.hypot(yr, z)
        if not h > d or not z > 0.0:
            return None
        phi = math.atan2(-yr, z) + math.asin(alt / h)
        zr = z * math.cos(phi) - yr * math.sin(phi)
        xl, xr = x - left, x - right
        if not zr > 0.0 or math.hypot(xl, zr) <= az_l or math.hypot(xr, zr) <= az_r:
            return None
        th_l, th_r = math.atan2(xl, zr), math.atan2(xr, zr)
        if not (lo0 <= phi <= hi0 and lo1 <= th_l <= hi1 and lo2 <= th_r <= hi2):
            return None
        return np.array((phi, th_l, th_r))

    @functools.cached_property
    def _aim_constants(self) -> tuple[float, ...]:
        """:meth:`aim_one`'s constants in one tuple: one lookup, not thirteen.

        (neck, alt, |alt|, left, right, AZ left, AZ right, then each head joint's limits
        widened by 1e-12 rad, as :func:`aim_in_flange` takes them).
        """
        eps = 1e-12
        lo, hi = self.lower, self.upper
        return (
            self.neck,
            self.alt,
            abs(self.alt),
            self.left,
            self.right,
            self.az_for("left"),
            self.az_for("right"),
            lo[0] - eps,
            hi[0] + eps,
            lo[1] - eps,
            hi[1] + eps,
            lo[2] - eps,
            hi[2] + eps,
        )

    def az_for(self, eye: str) -> float:
        """AZ_OFFSET [mm] of an eye (a calibrated head may have two)."""
        own = self.az_left if choice(eye, "eye", EYES) == "left" else self.az_right
        return self.az if own is None else own


@functools.cache
def _default_geometry() -> HeadGeometry:
    return HeadGeometry.from_config()


def campos_from_angles(
    phi: Any, theta: Any, eye: str, geometry: HeadGeometry | None = None
) -> np.ndarray:
    """CamPos in FLANGE from (phi, theta) [rad], written out (§6); batched over any shape.

    :meth:`Kinematics.campos` computes the same from the Pinocchio model; this closed form serves
    batches and tests.

    Args:
        phi: altitude [rad], any shape.
        theta: the eye's azimuth [rad], broadcastable with ``phi``.
        eye: ``"left"`` or ``"right"``.
        geometry: the head's constants; default from the YAML.

    Returns:
        (..., 4, 4) [mm].
    """
    g = geometry or HeadGeometry.default()
    ph = np.asarray(phi, dtype=float)
    th = np.asarray(theta, dtype=float)
    ph, th = np.broadcast_arrays(ph, th)
    cp, sp, ct, st = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th)
    T = np.zeros(ph.shape + (4, 4))
    # Rx(phi) . Ry(theta)
    T[..., 0, 0], T[..., 0, 2] = ct, st
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2] = sp * st, cp, -sp * ct
    T[..., 2, 0], T[..., 2, 1], T[..., 2, 2] = -cp * st, sp, cp * ct
    # origin: (EYE_X, NECK, 0) + Rx(phi) (0, ALT, 0) + Rx(phi) Ry(theta) (0, 0, AZ)
    az = g.az_for(eye)
    T[..., 0, 3] = g.eye_x(eye) + az * st
    T[..., 1, 3] = g.neck + g.alt * cp - az * sp * ct
    T[..., 2, 3] = g.alt * sp + az * cp * ct
    T[..., 3, 3] = 1.0
    return T


def angles_from_campos(
    T: Any, eye: str, geometry: HeadGeometry | None = None, tol: float = 1e-6
) -> np.ndarray:
    """(phi, theta) [rad] from a CamPos matrix in FLANGE (§8): atan2(E21, E11), atan2(E02, E00).

    Args:
        T: (4, 4) or (..., 4, 4) [mm], CamPos in FLANGE.
        eye: ``"left"`` or ``"right"``.
        geometry: the head's constants; default from the YAML.
        tol: how far [mm, and rad-ish for the rotation] T may be from the head's pose.

    Returns:
        (2,) or (..., 2) [rad].

    Raises:
        NotRigid: T is not a rigid transform.
        NotAHeadPose: no (phi, theta) of this eye gives T (e.g. a rolled camera or a wrong
            offset); the message gives the distance.
    """
    g = geometry or HeadGeometry.default()
    E = as_array(T, "CamPos", (4, 4))
    check_rigid(E, "CamPos")
    phi = np.arctan2(E[..., 2, 1], E[..., 1, 1])
    theta = np.arctan2(E[..., 0, 2], E[..., 0, 0])
    err = np.abs(campos_from_angles(phi, theta, eye, g) - E)
    worst = float(err.max(initial=0.0))
    if worst > tol:
        raise NotAHeadPose(
            f"CamPos is not a pose of the {eye} eye: the nearest (phi, theta) is off by "
            f"{worst:.3g} (mm or rotation entries); tolerance {tol:g}"
        )
    return np.stack([phi, theta], axis=-1)


def aim_from_flange_pose(
    T_lab_flange: np.ndarray,
    point: Any,
    geometry: HeadGeometry,
    zeros: np.ndarray | None = None,
    *,
    return_mask: bool = False,
) -> Any:
    """Head readings [rad] that centre LAB points in both cameras, given FLANGE's pose.

    ``Robot.aim`` and the workspace maps both come here. One point without ``return_mask``
    takes a scalar fast path (about a placement's cost); a batch goes through
    :func:`aim_in_flange`. The angles are in front of both lenses by construction: a point
    that aims is on each optical axis, at its range minus the nodal offset AZ (> 0).

    Args:
        T_lab_flange: (4, 4) [mm] FLANGE in LAB, or (N, 4, 4), one per point.
        point: (3,) or (N, 3) [mm] in LAB.
        geometry: the head's constants.
        zeros: (3,) [rad] the encoders' zeros (a reading is the true angle minus its zero);
            None for zero zeros.
        return_mask: if True, return ``(angles, valid)`` with NaN rows instead of raising.

    Returns:
        (3,) or (N, 3) [rad] (phi, theta_L, theta_R), as encoder readings.

    Raises:
        CannotAim: as :func:`aim_in_flange`.
    """
    T = T_lab_flange
    one = False
    if T.ndim == 2 and not return_mask:
        # one point: scalar floats, no numpy temporaries. A float64 (3,) is read in one
        # tolist (0.1 us); anything else of length 3 float by float (0.5 us)
        if type(point) is np.ndarray and point.shape == (3,) and point.dtype is _F64:
            px, py, pz = point.tolist()
            one = True
        elif np.ndim(point) == 1 and len(point) == 3:
            try:
                px, py, pz = float(point[0]), float(point[1]), float(point[2])
            except (TypeError, ValueError):
                px = py = pz = math.nan
            one = True
    if one:
        (a, b, c, tx), (d, e, f, ty), (g, h, i, tz), _ = T.tolist()
        px, py, pz = px - tx, py - ty, pz - tz
        out = geometry.aim_one(
            px * a + py * d + pz * g, px * b + py * e + pz * h, px * c + py * f + pz * i
        )
        if out is not None:
            return out if zeros is None else out - zeros
    p = as_array(point, "point", (3,))
    local = np.einsum("...ji,...j->...i", T[..., :3, :3], p - T[..., :3, 3])
    res = aim_in_flange(local, geometry, return_mask=return_mask)
    if zeros is None:
        return res
    if return_mask:  # the encoder readings that give these true angles
        return res[0] - zeros, res[1]
    return res - zeros


def aim_in_flange(
    points: Any, geometry: HeadGeometry | None = None, *, return_mask: bool = False
) -> Any:
    """(phi, theta_L, theta_R) [rad] that centre FLANGE points in both cameras (§10 corrected).

    Args:
        points: (3,) or (N, 3) [mm] in FLANGE.
        geometry: the head's constants; default from the YAML.
        return_mask: if True, points that cannot be aimed at give NaN rows and the call
            returns ``(angles, valid)``; if False (default) they raise.

    Returns:
        (3,) or (N, 3) [rad], and with ``return_mask`` a bool (N,).

    Raises:
        CannotAim: a point within |ALT_OFFSET| of the pitch axis, behind the head, closer
            than the lens, or needing head angles outside the limits.
    """
    g = geometry or HeadGeometry.default()
    p = as_array(points, "point", (3,))
    y = p[..., 1] - g.neck  # from the pitch axis, which holds both CamAxis points
    z = p[..., 2]
    h = np.hypot(y, z)
    d = abs(g.alt)
    ok_h = h > d
    with np.errstate(invalid="ignore", divide="ignore"):
        # Rotating by phi must bring the point onto the plane y = ALT of the turned platform:
        # h sin(phi - psi) = ALT, psi = atan2(-y, z).
        phi = np.arctan2(-y, z) + np.arcsin(np.where(ok_h, g.alt / np.where(ok_h, h, 1.0), 0.0))
        zr = z * np.cos(phi) - y * np.sin(phi)
        th_l = np.arctan2(p[..., 0] - g.left, zr)
        th_r = np.arctan2(p[..., 0] - g.right, zr)
    out = np.stack([phi, th_l, th_r], axis=-1)
    ahead = z > 0
    # distance from each yaw axis to the point must exceed the nodal offset AZ
    range_l = np.hypot(p[..., 0] - g.left, zr)
    range_r = np.hypot(p[..., 0] - g.right, zr)
    ok_range = (zr > 0) & (range_l > g.az_for("left")) & (range_r > g.az_for("right"))
    lo, hi = np.asarray(g.lower), np.asarray(g.upper)
    ok_lim = np.all((out >= lo - 1e-12) & (out <= hi + 1e-12), axis=-1)
    valid = ok_h & ahead & ok_range & ok_lim
    if return_mask:
        out = np.where(valid[..., None], out, np.nan)
        return out, valid
    if not valid.all():
        i = int(np.flatnonzero(~np.atleast_1d(valid))[0])
        pi = np.atleast_2d(p)[i]
        where = (
            f"point {i} {np.round(pi, 3).tolist()} mm in FLANGE"
            if p.ndim > 1
            else (f"{np.round(pi, 3).tolist()} mm in FLANGE")
        )
        if not np.atleast_1d(ok_h)[i]:
            reason = (
                f"within |ALT_OFFSET| = {d} mm of the pitch axis (distance "
                f"{float(np.atleast_1d(h)[i]):.1f} mm)"
            )
        elif not np.atleast_1d(ahead)[i]:
            reason = "behind the head (z <= 0 in FLANGE)"
        elif not np.atleast_1d(ok_range)[i]:
            reason = f"closer to a camera's yaw axis than its lens (AZ_OFFSET = {g.az} mm)"
        else:
            a = np.degrees(np.atleast_2d(out)[i])
            reason = (
                f"needs head angles (phi, theta_L, theta_R) = ({a[0]:.1f}, {a[1]:.1f}, "
                f"{a[2]:.1f}) deg, outside the limits [{np.degrees(lo).round(1).tolist()}, "
                f"{np.degrees(hi).round(1).tolist()}]"
            )
        raise CannotAim(where, reason)
    return out


def read_head(config: dict[str, Any]) -> tuple[dict[str, Camera], np.ndarray]:
    """The per-eye cameras and encoder zeros of a head YAML, as ``Calibration.save`` writes.

    Args:
        config: a parsed head YAML (``description.head_config(path)``).

    Returns:
        ``({eye: Camera}, zeros (3,) [rad])``: no cameras and zero zeros for the report's
        head; focal lengths and centres [px] and distortion as calibrated.
    """
    zeros = config["head"].get("encoder_zeros_rad", {})
    size = tuple(config["camera"]["image_size_px"])
    cameras = {
        eye: Camera(
            float(c["f_px"]),
            float(c["s"]),
            (float(c["cx_px"]), float(c["cy_px"])),
            size,
            distortion=tuple(c.get("distortion", (0.0,) * 5)),
        )
        for eye, c in config.get("cameras", {}).items()
    }
    return cameras, np.array([float(zeros.get(n, 0.0)) for n in HEAD_JOINTS])
