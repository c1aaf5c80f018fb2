"""Where the eyes look: projection, aiming, and the head Jacobians (TR 259 §1's "obvious lack").

Everything here takes the kinematic core (:class:`~puma_head.kinematics.Kinematics`, which a
``Robot`` is) and reads only its public members.

Jacobians come from Pinocchio's ``computeFrameJacobian``. The camera's is taken in its
``LOCAL`` frame: the projection needs the point's velocity in camera coordinates, and a static
LAB point p seen from a camera moving with twist (v, w) (both in camera axes) moves as
``dp_c/dt = -v - w x p_c``. The arm's 6x6 Jacobian is ``LOCAL_WORLD_ALIGNED``: the frame
origin's velocity and the angular velocity, both in LAB axes, as a user commanding the TOOL in
LAB expects.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from ._checks import as_array, choice, skew
from .exceptions import BadInput, SingularityWarning
from .head import EYES, aim_from_flange_pose
from .kinematics import HEAD_ZERO, Kinematics

_F64 = np.dtype(np.float64)

__all__ = [
    "GazeRates",
    "Singularity",
    "Stabilisation",
    "aim",
    "arm_jacobian",
    "arm_rates_for_head",
    "gaze_rates",
    "image_jacobian",
    "manipulability",
    "project",
    "rays",
    "singularity",
    "stabilise",
]

#: |sin J5| below this warns of the wrist singularity (5 deg).
WRIST_WARN = math.sin(math.radians(5.0))
#: The elbow measure below this warns of the elbow singularity (5 deg from stretched/folded).
ELBOW_WARN = math.sin(math.radians(5.0))
#: The wrist centre closer than this [mm] to the shoulder singularity warns.
SHOULDER_WARN_MM = 50.0


def _world_to_cam(robot: Kinematics, q: Any, head: Any, eye: str) -> tuple[np.ndarray, np.ndarray]:
    robot.need_head("Projection and rays")
    T = robot.placement("cam_" + choice(eye, "eye", EYES), q, head)
    return T[:3, :3], T[:3, 3]


def project(
    robot: Kinematics, point: Any, q: Any, head: Any, eye: str, *, return_mask: bool = False
) -> Any:
    """Pixels of LAB points through the whole LAB-to-camera chain (TR 259 §11).

    Args:
        robot: the model.
        point: (3,) or (N, 3) [mm] in LAB.
        q: (6,) [rad] arm joints.
        head: (3,) [rad] (phi, theta_L, theta_R) readings.
        eye: ``"left"`` or ``"right"``; its own camera (:meth:`Kinematics.camera_for`).
        return_mask: as in :meth:`Camera.project`.

    Returns:
        (2,) or (N, 2) [px].

    Raises:
        BehindCamera: a point at or behind the lens plane.
    """
    p = as_array(point, "point", (3,))
    R, t = _world_to_cam(robot, q, head, eye)
    return robot.camera_for(eye).project((p - t) @ R, return_mask=return_mask)


def rays(
    robot: Kinematics, pixels: Any, q: Any, head: Any, eye: str
) -> tuple[np.ndarray, np.ndarray]:
    """Viewing rays of pixels, in LAB, through the eye's own camera.

    Args:
        robot: the model.
        pixels: (2,) or (N, 2) [px].
        q: (6,) [rad] arm joints.
        head: (3,) [rad] (phi, theta_L, theta_R) readings.
        eye: ``"left"`` or ``"right"``.

    Returns:
        ``(origin, directions)``: the lens centre (3,) [mm] and unit directions (N, 3).
    """
    R, t = _world_to_cam(robot, q, head, eye)
    return t, robot.camera_for(eye).rays(pixels) @ R.T


def aim(robot: Kinematics, point: Any, q: Any, *, return_mask: bool = False) -> Any:
    """Head readings (phi, theta_L, theta_R) [rad] that centre a LAB point in both cameras.

    Closed form (TR 259 §10 with the notes' corrections), no iteration: one forward
    kinematics call for FLANGE, then the head geometry; the encoder zeros are taken off.

    Args:
        robot: the model.
        point: (3,) or (N, 3) [mm] in LAB.
        q: (6,) [rad] arm joints.
        return_mask: if True, return ``(angles, valid)`` with NaN rows instead of raising.

    Returns:
        (3,) or (N, 3) [rad].

    Raises:
        CannotAim: within |ALT_OFFSET| of the pitch axis, behind the head, closer than the
            lens, or outside the head's limits; the message says which.
    """
    if not robot.has_head:
        robot.need_head("Aiming")
    zeros = robot.head_zeros if robot.zeros_set else None
    M = robot.placement_se3("flange", q)
    if (
        not return_mask
        and type(point) is np.ndarray
        and point.shape == (3,)
        and point.dtype is _F64
    ):
        # one float64 point: Pinocchio takes it into FLANGE, then scalar floats. Anything
        # that cannot aim (NaN, behind the head, ...) takes the full path for its reason.
        x, y, z = M.actInv(point).tolist()
        out = robot.head_geometry.aim_one(x, y, z)
        if out is not None:
            return out if zeros is None else out - zeros
    return aim_from_flange_pose(
        M.homogeneous, point, robot.head_geometry, zeros, return_mask=return_mask
    )


def image_jacobian(robot: Kinematics, point: Any, q: Any, head: Any, eye: str) -> np.ndarray:
    """d(pixel)/d(j1..j6, phi, theta_L, theta_R) of a static LAB point: (2, 9) [px/rad].

    Args:
        robot: the model.
        point: (3,) [mm] in LAB.
        q: (6,) [rad] arm joints.
        head: (3,) [rad] (phi, theta_L, theta_R).
        eye: ``"left"`` or ``"right"``.

    Raises:
        BehindCamera: the point is at or behind the camera's lens plane.
    """
    J, _ = _image_jacobians(robot, point, q, head, (choice(eye, "eye", EYES),))
    return J


def _image_jacobians(
    robot: Kinematics, point: Any, q: Any, head: Any, eyes: tuple[str, ...] = EYES
) -> tuple[np.ndarray, np.ndarray]:
    """Stacked image Jacobians (2E, 9) and pixels (E, 2) of the eyes, from one kinematics pass.

    ``computeJointJacobians`` runs the forward kinematics (data.oMi) once for every eye;
    ``computeFrameJacobian`` alone leaves data.oMi stale, and the frame placements wrong.
    """
    robot.need_head("Image Jacobians and gaze rates")
    p = as_array(point, "point", (3,))
    if p.ndim != 1:
        raise BadInput(f"point must have shape (3,), got {p.shape}")
    x = robot.config_vector(q, head)
    data = robot.data
    pin.computeJointJacobians(robot.model, data, x)
    rows, pixels = [], []
    for eye in eyes:
        fid = robot.frame_id("cam_" + eye)
        M = pin.updateFramePlacement(robot.model, data, fid)
        J6 = pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL)  # v = (q, head)
        p_c = M.rotation.T @ (p - M.translation * 1000.0)
        dp = -1000.0 * J6[:3] + skew(p_c) @ J6[3:]  # [mm/rad]
        cam = robot.camera_for(eye)
        rows.append(cam.project_jacobian(p_c) @ dp)
        pixels.append(cam.project(p_c))
    return np.vstack(rows), np.array(pixels)


class GazeRates(NamedTuple):
    """Head rates and how well they satisfy the four image constraints.

    Attributes:
        rates: (3,) [rad/s] (phi, theta_L, theta_R) rates.
        residual: [px/s] the norm of the pixel velocity left in both cameras.
    """

    rates: np.ndarray
    residual: float


def gaze_rates(robot: Kinematics, point: Any, q: Any, head: Any, qdot: Any) -> GazeRates:
    """Head rates that keep a fixated point still in both cameras while the arm moves.

    Solves the four image constraints J_head h_dot = -J_arm q_dot (two per camera) by least
    squares. They are consistent for a fixated point, as both cameras share the pitch axis:
    ``residual`` is then ~0.

    Args:
        robot: the model.
        point: (3,) [mm] the fixated LAB point.
        q: (6,) [rad] arm joints.
        head: (3,) [rad] (phi, theta_L, theta_R).
        qdot: (6,) [rad/s] the arm's joint rates.
    """
    qd = as_array(qdot, "qdot", (6,))
    if qd.ndim != 1:
        raise BadInput(f"qdot must have shape (6,), got {qd.shape}")
    J, _ = _image_jacobians(robot, point, q, head)
    b = -J[:, :6] @ qd
    rates, *_ = np.linalg.lstsq(J[:, 6:], b, rcond=None)
    return GazeRates(rates, float(np.linalg.norm(J[:, 6:] @ rates - b)))


def arm_rates_for_head(
    robot: Kinematics, point: Any, q: Any, head: Any, head_rates: Any
) -> np.ndarray:
    """The "vice-versa": minimum-norm arm rates (6,) [rad/s] that keep the point still.

    For commanded head rates (3,) [rad/s], solves J_arm q_dot = -J_head h_dot (four
    equations, six unknowns) with the pseudo-inverse.
    """
    hd = as_array(head_rates, "head_rates", (3,))
    if hd.ndim != 1:
        raise BadInput(f"head_rates must have shape (3,), got {hd.shape}")
    J, _ = _image_jacobians(robot, point, q, head)
    return np.linalg.pinv(J[:, :6]) @ (-J[:, 6:] @ hd)


class Singularity(NamedTuple):
    """How near the arm is to its three singularities.

    Attributes:
        wrist: |sin J5| (0 at the wrist singularity, J4 and J6 aligned).
        elbow: |sin| of the angle between the upper arm and the elbow-to-wrist line (0 with
            the arm stretched or folded).
        shoulder: [mm] the wrist centre's distance, in the arm's plane, from the J1 axis
            (0 with the wrist centre over the shoulder).
        near: the names of the singularities within the warning thresholds.
    """

    wrist: float
    elbow: float
    shoulder: float
    near: tuple[str, ...]


def singularity(robot: Kinematics, q: Any) -> Singularity:
    """The arm's singularity measures at ``q`` (6,) [rad]."""
    qa = as_array(q, "q", (6,))
    if qa.ndim != 1:
        raise BadInput(f"q must have shape (6,), got {qa.shape}")
    qr = qa * robot.sense
    g = robot.geometry
    L = math.hypot(g["a3"], g["d4"])
    wrist = abs(math.sin(qr[4]))
    elbow = abs(g["a3"] * math.sin(qr[2]) + g["d4"] * math.cos(qr[2])) / L
    b = qr[1] + qr[2]
    shoulder = abs(g["a2"] * math.cos(qr[1]) - g["a3"] * math.cos(b) + g["d4"] * math.sin(b))
    near = tuple(
        n
        for n, v, lim in (
            ("wrist", wrist, WRIST_WARN),
            ("elbow", elbow, ELBOW_WARN),
            ("shoulder", shoulder, SHOULDER_WARN_MM),
        )
        if v < lim
    )
    return Singularity(wrist, elbow, shoulder, near)


def arm_jacobian(
    robot: Kinematics, q: Any, frame: str = "tool", *, warn: bool = True
) -> np.ndarray:
    """The arm's 6x6 Jacobian of a frame in LAB: rows (v [mm/s], w [rad/s]) per joint rate.

    Args:
        robot: the model.
        q: (6,) [rad].
        frame: ``"tool"``, ``"flange"``, or any frame rigid to link 6.
        warn: emit :class:`SingularityWarning` near the wrist, elbow or shoulder singularity.

    Returns:
        (6, 6): d(origin velocity in LAB [mm/s]; angular velocity in LAB [rad/s]) / d(q_dot).
    """
    fid = robot.frame_id(frame)
    x = robot.config_vector(q, HEAD_ZERO)
    data = robot.data
    pin.computeJointJacobians(robot.model, data, x)
    pin.updateFramePlacement(robot.model, data, fid)
    J = pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    J = J[:, :6].copy()  # the arm's columns
    J[:3] *= 1000.0
    if warn:
        s = singularity(robot, q)
        if s.near:
            warnings.warn(
                f"near the {', '.join(s.near)} singularity: {s}", SingularityWarning, stacklevel=2
            )
    return J


def manipulability(robot: Kinematics, q: Any, frame: str = "tool") -> Any:
    """Yoshikawa's measure sqrt(det(J J^T)) = |det J| of the 6x6 arm Jacobian, in SI [m^3].

    SI keeps the number independent of our mm convention's scaling of the linear rows. For a
    frame rigid to link 6 (``tool``, ``flange``, ``t6``, the head's frames with the head
    still) it is the closed form |a2 (a2 c2 - a3 c23 + d4 s23) (a3 s3 + d4 c3) s5|, the same for
    every such frame, and batched; another frame's Jacobian is taken from Pinocchio.

    Args:
        robot: the model (its lengths and joint senses).
        q: (6,) [rad], or (..., 6) where NaN rows (:meth:`Robot.ik_batch`'s empty slots) give
            NaN.
        frame: the frame whose Jacobian is measured.

    Returns:
        A float for (6,); an array (...) for a stack.

    Raises:
        BadInput: not (..., 6), or a single q that is not finite.
    """
    fid = robot.frame_id(frame)
    a = np.asarray(q, dtype=np.float64)
    if a.shape[-1:] != (6,):
        raise BadInput(f"q must have shape (..., 6) [rad], got {a.shape}")
    if a.ndim == 1 and not np.isfinite(a).all():
        raise BadInput(f"q must be finite, got {a}")
    if robot.model.frames[fid].parentJoint < robot.model.getJointId("j6"):
        J = arm_jacobian(robot, a, frame, warn=False)  # a frame before the wrist
        J[:3] /= 1000.0
        return float(abs(np.linalg.det(J)))
    p = robot.ik_params
    geo = a * np.asarray(p.sense)  # the solver's right-handed angles
    q2, q3, q5 = geo[..., 1], geo[..., 2], geo[..., 4]
    q23 = q2 + q3
    reach = p.a2 * np.cos(q2) - p.a3 * np.cos(q23) + p.d4 * np.sin(q23)
    elbow = p.a3 * np.sin(q3) + p.d4 * np.cos(q3)
    w = np.abs(p.a2 * reach * elbow * np.sin(q5)) * 1e-9  # mm^3 to m^3
    return float(w) if a.ndim == 1 else np.asarray(w)


class Stabilisation(NamedTuple):
    """A simulated gaze-stabilisation run.

    Attributes:
        t: (K,) [s] sample times.
        head: (K, 3) [rad] head angles.
        pixels: (K, 2, 2) [px] the fixated point in the left and right camera.
        drift: (K,) [px] the point's distance from its start pixel, the larger of the two
            cameras' (Euclidean, in the image).
    """

    t: np.ndarray
    head: np.ndarray
    pixels: np.ndarray
    drift: np.ndarray


def stabilise(
    robot: Kinematics,
    point: Any,
    qs: Any,
    qdots: Any,
    head0: Any,
    dt: float,
    *,
    update_every: int = 1,
    gain: float = 20.0,
    compensate: bool = True,
) -> Stabilisation:
    """Simulate the head holding a point still while the arm follows a trajectory.

    At every ``update_every``-th sample the controller computes head rates and holds them
    (zero-order hold) until the next update; the head angles follow them exactly between
    updates. The rates are the feedforward :func:`gaze_rates` from the arm's rates, plus
    ``gain`` [1/s] times the head correction that re-centres the point, found from its measured
    pixel error through the head columns of the image Jacobian (what a tracker would report).
    ``update_every = 1`` at dt = 1 ms is a 1 kHz loop; ``update_every = 33`` is about the
    30 Hz of video. Feedforward alone drifts by the hold's O(dt^2) error each step.

    Args:
        robot: the model.
        point: (3,) [mm] the fixated LAB point.
        qs: (K, 6) [rad] the arm's joints at each sample.
        qdots: (K, 6) [rad/s] the arm's joint rates at each sample.
        head0: (3,) [rad] the head at the start (e.g. from :meth:`Robot.aim`).
        dt: [s] the sample interval.
        update_every: samples between controller updates.
        gain: [1/s] the image-feedback gain; 0 is feedforward only. Keep gain * update
            interval below 2 for stability.
        compensate: False holds the head still (the uncompensated reference).
    """
    Q = as_array(qs, "qs", (6,))
    Qd = as_array(qdots, "qdots", (6,))
    if Q.ndim != 2 or Qd.shape != Q.shape:
        raise BadInput(f"qs and qdots must both be (K, 6), got {Q.shape} and {Qd.shape}")
    if update_every < 1 or not dt > 0 or not gain >= 0:
        raise BadInput("update_every must be >= 1, dt > 0 and gain >= 0")
    K = len(Q)
    head = np.empty((K, 3))
    px = np.empty((K, 2, 2))
    h = as_array(head0, "head0", (3,)).copy()
    rates = np.zeros(3)
    target = None
    for k in range(K):  # a time simulation: each step depends on the last
        head[k] = h
        J, px[k] = _image_jacobians(robot, point, Q[k], h)
        if target is None:
            target = px[0].copy()
        if compensate and k % update_every == 0:
            ff, *_ = np.linalg.lstsq(J[:, 6:], -J[:, :6] @ Qd[k], rcond=None)
            fb, *_ = np.linalg.lstsq(J[:, 6:], (target - px[k]).ravel(), rcond=None)
            rates = ff + gain * fb
        if compensate:
            h = h + dt * rates
    drift = np.linalg.norm(px - px[0], axis=-1).max(axis=1)
    return Stabilisation(np.arange(K) * dt, head, px, drift)
