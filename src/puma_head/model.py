"""The Pinocchio model of a Puma arm with the Rochester head, in the report's frames.

:class:`Robot` owns Pinocchio's ``model`` and ``data``. Pinocchio works in SI; the boundary
speaks mm and rad, and every pose returned is a fresh (4, 4) copy.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from . import collision, description, dynamics, gaze, ik
from ._checks import as_array, check_rigid, choice, invert
from .camera import Camera
from .exceptions import BadInput, FrameNotFound, OutsideLimits
from .frames import REPORT_FRAMES, frame_table
from .head import EYES, HeadGeometry, aim_from_flange_pose
from .val import NULLTOOL, Loc, loc_from_matrix, matrix_from_loc

__all__ = [
    "ARM_JOINTS",
    "HEAD_JOINTS",
    "REPORT_FRAMES",
    "IKSolution",
    "Robot",
    "base_from_val",
    "frame_table",
]

#: The arm's joint names, in VAL's order.
ARM_JOINTS = ("j1", "j2", "j3", "j4", "j5", "j6")
#: The head's joint names: the shared altitude phi, then theta_L and theta_R.
HEAD_JOINTS = ("altitude", "azimuth_left", "azimuth_right")

_ZERO6 = np.zeros(6)
#: The default head angles (0, 0, 0) [rad], an array so that calls skip a conversion.
HEAD_ZERO = np.zeros(3)
HEAD_ZERO.flags.writeable = False


class IKSolution(NamedTuple):
    """One inverse-kinematics solution.

    Attributes:
        q: (6,) [rad] arm joint angles.
        config: VAL's configuration words, e.g. ``"LEFTY ABOVE NOFLIP"``.
    """

    q: np.ndarray
    config: str


def base_from_val(dx: float, dy: float, dz: float, rz: float) -> np.ndarray:
    """The (4, 4) [mm] transform of VAL's ``BASE dx, dy, dz, rz`` (TR 259 §3.1).

    Args:
        dx: translation along LAB X [mm].
        dy: translation along LAB Y [mm].
        dz: translation along LAB Z [mm].
        rz: rotation about Z [deg].

    Returns:
        T_lab_base = Tr(dx, dy, dz) . Rz(rz): the Puma's base frame in LAB.
    """
    v = as_array([dx, dy, dz, rz], "BASE", (4,))
    c, s = math.cos(math.radians(v[3])), math.sin(math.radians(v[3]))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = v[:3]
    return T


def _se3_from_mm(T: np.ndarray) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), T[:3, 3] / 1000.0)


class Robot:
    """A Puma arm with the Rochester head, as a Pinocchio model.

    Args:
        arm: ``"puma560"`` (default) or ``"puma761"`` (the Rochester lab's arm).
        head: False for the bare arm, up to ``flange`` (``urdf/<arm>.urdf``): its q has six
            entries and the head's methods raise :class:`BadInput`.
        tool: the TOOL transform relative to T6 (a :class:`Loc`, mm and deg); it places the
            ``tool`` frame. VAL's default is NULLTOOL, the identity.
        base: VAL's BASE as a (4, 4) [mm] transform, a translation and a rotation about Z
            (see :func:`base_from_val`); LAB placements follow it. ``None`` is the identity.

    Attributes:
        model: the ``pinocchio.Model`` (SI).
        data: its ``pinocchio.Data``, owned by this object.
        arm: the preset's name.
        frames: every frame name (links, and ``tool``).
        geometry: the arm's lengths a2, a3, d3, d4, flange [mm], from the preset's YAML.
        lower, upper: (nq,) [rad] joint limits of j1..j6, then (with the head) altitude,
            azimuth_left, azimuth_right.
        has_head: whether the model carries the head.
        camera: the :class:`Camera` both eyes use.
        head_geometry: the head's Section 13.1 constants and limits.
    """

    def __init__(
        self,
        arm: str = "puma560",
        *,
        head: bool = True,
        tool: Any = NULLTOOL,
        base: Any = None,
        head_config: Any = None,
    ) -> None:
        self.arm = choice(arm, "arm", description.ARMS)
        if not isinstance(head, bool):
            raise BadInput(f"head must be True or False, got {head!r}")
        self.has_head = head
        self.config = description.arm_config(arm)
        self.head_config = description.head_config(head_config)
        self.urdf = description.urdf_string(arm, head, str(head_config or ""))
        self.model = pin.buildModelFromXML(self.urdf)
        self._visual_model: pin.GeometryModel | None = None
        self._collision: Any = None
        self._wrapper: Any = None
        body = {pin.FrameType.BODY, pin.FrameType.OP_FRAME}
        self._fid: dict[str, int] = {
            f.name: i for i, f in enumerate(self.model.frames) if f.type in body
        }
        t6_frame = self.model.frames[self._fid["t6"]]
        self.frames: tuple[str, ...] = tuple(self._fid)
        names = ARM_JOINTS + (HEAD_JOINTS if head else ())
        self.joint_names = names
        # Pinocchio orders joints depth-first; our description gives j1..j6, altitude,
        # azimuth_left, azimuth_right, so its q and v vectors are exactly (q, head).
        order = [self.model.joints[self.model.getJointId(n)].idx_q for n in names]
        assert order == list(range(len(names))) and self.model.nv == len(names), order
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        k = self.config["kinematics"]
        self.geometry = {n: float(k[f"{n}_mm"]) for n in ("a2", "a3", "d3", "d4", "flange")}
        self._sense = np.array([float(self.config["joints"][j]["sense"]) for j in ARM_JOINTS])
        self._t6_joint_placement = t6_frame.placement.copy()
        self._base_placements = {
            "joint": self.model.jointPlacements[1].copy(),
            **{n: self.model.frames[i].placement.copy() for n, i in self._root_frames()},
        }
        self.base = np.eye(4)
        self._base_inv = np.eye(4)
        self._base_is_identity = True
        self._sense_list = self._sense.tolist()
        self._lo_list = self.lower[:6].tolist()
        self._hi_list = self.upper[:6].tolist()
        if base is not None:
            self.set_base(base)
        self.tool = NULLTOOL
        self.set_tool(tool)
        self.payload: tuple[float, np.ndarray, np.ndarray] | None = None
        self._motors = dynamics.attach(self)  # armature and friction, before the data is made
        self.data = self.model.createData()
        self._q = pin.neutral(self.model)
        self.camera = Camera()
        #: per-eye cameras (e.g. after calibration); an eye not here uses ``camera``
        self.eye_cameras: dict[str, Camera] = {}
        self.head_geometry = (
            HeadGeometry.default()
            if head_config is None
            else HeadGeometry.from_config(self.head_config)
        )
        self.head_zeros = np.zeros(3)
        if head_config is not None:  # per-eye cameras and encoder zeros, if it has them
            from .calibration import read_head

            self.eye_cameras, self.head_zeros = read_head(self.head_config)

    @property
    def head_zeros(self) -> np.ndarray:
        """(3,) [rad] the head encoders' zeros: a true angle is the reading plus its zero.

        Every head argument of this robot is a reading (``project``, ``placement``, ``aim``'s
        result, ...). Zero for the report's head; a calibrated head sets them.
        """
        return self._head_zeros.copy()

    @head_zeros.setter
    def head_zeros(self, zeros: Any) -> None:
        z = as_array(zeros, "head_zeros", (3,))
        if z.ndim != 1:
            raise BadInput(f"head_zeros must have shape (3,), got {z.shape}")
        self._head_zeros = z.copy()
        self._zeros_set = bool(np.any(z != 0.0))

    # ----------------------------------------------------------------- TOOL and BASE
    def _root_frames(self) -> list[tuple[str, int]]:
        return [
            (f.name, i)
            for i, f in enumerate(self.model.frames)
            if f.parentJoint == 0 and f.name not in ("universe", "lab")
        ]

    def _rebuild_mm_model(self) -> None:
        """A private copy of the model in millimetres, for forward kinematics at the boundary.

        Placements then come out of Pinocchio in mm with no per-call conversion. ``model``
        stays SI; this copy is rebuilt whenever the TOOL or BASE changes it.
        """
        mm = pin.Model(self.model)
        for i in range(mm.njoints):
            M = mm.jointPlacements[i]
            mm.jointPlacements[i] = pin.SE3(M.rotation, M.translation * 1000.0)
        for f in mm.frames:
            f.placement = pin.SE3(f.placement.rotation, f.placement.translation * 1000.0)
        self._mm_model = mm
        self._mm_data = mm.createData()

    def set_tool(self, tool: Any) -> None:
        """Set the TOOL transform (relative to T6) that places the ``tool`` frame.

        Args:
            tool: (6,) [mm, deg] a relative :class:`Loc`; a remote point in front of the
                cameras is allowed (TR 259 §3.2).
        """
        T = matrix_from_loc(tool)
        if T.ndim != 2:
            raise BadInput(f"tool must be one Loc of shape (6,), got {np.shape(tool)}")
        self.model.frames[self._fid["tool"]].placement = self._t6_joint_placement * _se3_from_mm(T)
        self.tool = Loc(*(float(v) for v in np.asarray(tool, dtype=float)))
        self._T_t6_tool = T
        self._rebuild_mm_model()

    def set_base(self, base: Any) -> None:
        """Set VAL's BASE: the Puma's base frame in LAB, (4, 4) [mm], a rotation about Z only.

        Raises:
            BadInput: not (4, 4), not rigid, or rotating about anything but Z.
        """
        B = as_array(base, "base", (4, 4))
        if B.ndim != 2:
            raise BadInput(f"base must have shape (4, 4), got {B.shape}")
        check_rigid(B, "base")
        tilt = float(np.abs(B[:3, 2] - (0.0, 0.0, 1.0)).max())
        if tilt > 1e-9:
            raise BadInput(f"VAL's BASE only rotates about Z; this one tilts Z by {tilt:.3g}")
        M = _se3_from_mm(B)
        self.model.jointPlacements[1] = M * self._base_placements["joint"]
        for name, i in self._root_frames():
            self.model.frames[i].placement = M * self._base_placements[name]
        self.base = B.copy()
        self._rebuild_mm_model()
        self._base_inv = invert(B)
        self._base_is_identity = bool(np.array_equal(B, np.eye(4)))

    # ----------------------------------------------------------------- configurations
    def _config_vector(self, q: Any, head: Any) -> np.ndarray:
        qa = q if type(q) is np.ndarray else np.asarray(q, dtype=np.float64)
        ha = head if type(head) is np.ndarray else np.asarray(head, dtype=np.float64)
        if qa.shape != (6,):
            raise BadInput(f"q must have shape (6,) [rad], got {qa.shape}")
        if ha.shape != (3,):
            raise BadInput(
                f"head must have shape (3,) [rad] (phi, theta_L, theta_R), got {ha.shape}"
            )
        x = self._q
        try:
            x[:6] = qa
            if self.has_head:
                x[6:] = ha
                if self._zeros_set:
                    x[6:] += self._head_zeros
            else:
                moved = ha is not HEAD_ZERO and bool(np.any(ha.astype(np.float64) != 0.0))
        except (TypeError, ValueError):
            raise BadInput(f"q and head must be numbers, got {q!r} and {head!r}") from None
        if not self.has_head and moved:
            self._need_head("Head angles")
        if not math.isfinite(sum(x.tolist()) + (0.0 if self.has_head else sum(ha.tolist()))):
            raise BadInput(f"q and head must be finite, got q={qa}, head={ha}")
        return x

    def _need_head(self, what: str) -> None:
        """Raise :class:`BadInput` on a bare arm: ``what`` needs the head."""
        if not self.has_head:
            raise BadInput(
                f"{what} need the head, and this is the bare {self.arm} "
                f"(Robot({self.arm!r}, head=False)); use Robot({self.arm!r}) for the arm with "
                "the head"
            )

    def check_limits(self, q: Any, head: Any = HEAD_ZERO) -> None:
        """Raise :class:`OutsideLimits` unless ``q`` (6,) and ``head`` (3,) [rad] are in limits."""
        x = np.concatenate([as_array(q, "q", (6,)).ravel(), as_array(head, "head", (3,)).ravel()])
        if x.shape != (9,):
            raise BadInput(f"q must be (6,) and head (3,), got {np.shape(q)} and {np.shape(head)}")
        if not self.has_head:
            if np.any(x[6:] != 0.0):
                self._need_head("head angles")
            x = x[:6]
        else:
            x[6:] += self._head_zeros  # the limits are on the true angles
        bad = (x < self.lower - 1e-12) | (x > self.upper + 1e-12)
        if bad.any():
            parts = [
                f"{n}={math.degrees(v):.3f} deg not in [{math.degrees(lo):.1f}, "
                f"{math.degrees(hi):.1f}]"
                for n, v, lo, hi, b in zip(self.joint_names, x, self.lower, self.upper, bad)
                if b
            ]
            raise OutsideLimits(
                "outside joint limits: " + "; ".join(parts),
                [n for n, b in zip(self.joint_names, bad) if b],
            )

    def frame_id(self, frame: str) -> int:
        """Pinocchio's id of a frame. Raises :class:`FrameNotFound` (never ``nframes``)."""
        try:
            return self._fid[frame]
        except (KeyError, TypeError):
            raise FrameNotFound(str(frame), self.frames) from None

    # ----------------------------------------------------------------- forward kinematics
    def placement(self, frame: str, q: Any, head: Any = HEAD_ZERO) -> np.ndarray:
        """One frame's pose in LAB.

        Args:
            frame: a name from :attr:`frames`, e.g. ``"flange"`` or ``"cam_left"``.
            q: (6,) [rad] arm joints j1..j6.
            head: (3,) [rad] (phi, theta_L, theta_R).

        Returns:
            (4, 4) [mm] T_lab_frame.
        """
        fid = self.frame_id(frame)
        x = self._config_vector(q, head)
        pin.forwardKinematics(self._mm_model, self._mm_data, x)
        return pin.updateFramePlacement(self._mm_model, self._mm_data, fid).homogeneous

    def placements(self, q: Any, head: Any = HEAD_ZERO) -> dict[str, np.ndarray]:
        """Every frame's pose in LAB, from one forward-kinematics call.

        Args:
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).

        Returns:
            ``{name: (4, 4) [mm]}`` for every name in :attr:`frames`.
        """
        x = self._config_vector(q, head)
        pin.framesForwardKinematics(self._mm_model, self._mm_data, x)
        oMf = self._mm_data.oMf
        return {n: oMf[i].homogeneous for n, i in self._fid.items()}

    def relative(self, frame: str, to: str, q: Any, head: Any = HEAD_ZERO) -> np.ndarray:
        """(4, 4) [mm] T_to_frame: ``frame``'s pose expressed in frame ``to``."""
        a, b = self.frame_id(frame), self.frame_id(to)
        x = self._config_vector(q, head)
        pin.forwardKinematics(self._mm_model, self._mm_data, x)
        Ma = pin.updateFramePlacement(self._mm_model, self._mm_data, a)
        Mb = pin.updateFramePlacement(self._mm_model, self._mm_data, b)
        return Mb.actInv(Ma).homogeneous

    def loc(self, q: Any, tool: Any = NULLTOOL) -> Loc:
        """The :class:`Loc` VAL would report for TOOL at arm joints ``q`` (6,) [rad].

        Args:
            q: (6,) [rad].
            tool: the TOOL transform in force (relative Loc, mm and deg).
        """
        T_lab_t6 = self.placement("t6", q)
        out = loc_from_matrix(T_lab_t6 @ matrix_from_loc(tool))
        assert isinstance(out, Loc)
        return out

    # ----------------------------------------------------------------- inverse kinematics
    def ik_solutions(
        self,
        loc: Any,
        tool: Any = NULLTOOL,
        *,
        config: str | None = None,
        near: Any = None,
        collision_free: bool = False,
    ) -> list[IKSolution]:
        """Every arm solution for a TOOL location, within the joint limits, with VAL's config.

        Closed form for the Puma family (shoulder offset d3, forearm offset a3, spherical
        wrist). Joint angles are unwrapped by 2 pi wherever the limits allow it (J6 spans more
        than a turn), and each is a separate solution.

        At the wrist singularity (|sin J5| < 1e-9) only J4 + J6 is determined: J4 is kept at
        ``near[3]`` (or 0 when ``near`` is None) and J6 takes the rest.

        Args:
            loc: (6,) [mm, deg] the absolute TOOL location, or a (4, 4) [mm] TOOL in LAB.
            tool: the TOOL transform in force (relative Loc).
            config: keep only solutions whose configuration contains these words, e.g.
                ``"RIGHTY"`` or ``"LEFTY BELOW FLIP"``.
            near: (6,) [rad]; if given, solutions are sorted by distance to it.
            collision_free: drop the solutions in which the arm (and head, at zero) strikes
                itself (:meth:`in_collision`).

        Returns:
            The solutions; an empty list if there are none.
        """
        sols = ik.robot_solutions(self, loc, tool, config, near, collision_free)[0]
        return [IKSolution(np.array(q), w) for q, w in sols]

    def ik(
        self,
        loc: Any,
        tool: Any = NULLTOOL,
        *,
        config: str | None = None,
        near: Any = None,
        collision_free: bool = False,
    ) -> np.ndarray:
        """Every arm solution within the joint limits, as an array (k, 6) [rad]; k may be 0.

        See :meth:`ik_solutions` for the arguments and the wrist-singularity choice.
        """
        sols = ik.robot_solutions(self, loc, tool, config, near, collision_free)[0]
        return np.array([q for q, _ in sols]).reshape(len(sols), 6)

    def ik_or_raise(
        self,
        loc: Any,
        tool: Any = NULLTOOL,
        *,
        config: str | None = None,
        near: Any = None,
        collision_free: bool = False,
    ) -> IKSolution:
        """The solution nearest ``near`` (or the first), or raise :class:`Unreachable`.

        Raises:
            Unreachable: with ``reason`` "out of reach", "outside joint limits",
                "configuration not available" or "self-collision".
        """
        q, words = ik.first_or_raise(self, loc, tool, config, near, collision_free)
        return IKSolution(np.array(q), words)

    def ik_batch(self, locs: Any, tool: Any = NULLTOOL, *, configs: bool = False) -> Any:
        """Every in-limit arm solution of N TOOL locations at once: :meth:`ik`, pose by pose.

        Slot k of a row is one fixed branch (:func:`puma_head.ik.solve_batch` gives the
        layout); its valid slots, in order, are ``ik(locs[i], tool)``. numba-compiled for
        20 000 poses or more, else numpy in blocks: no Python loop over poses.

        Args:
            locs: (N, 6) [mm, deg] absolute TOOL Locs, or (N, 4, 4) [mm] TOOL in LAB.
            tool: the TOOL transform in force, a relative Loc [mm, deg].
            configs: also return each slot's VAL configuration, a code 0..7 that
                ``puma_head.ik.config_words`` spells.

        Returns:
            ``(q (N, K, 6) [rad], valid (N, K))``, NaN where not valid, K = 16 for the Puma's
            limits; with ``configs``, also ``config (N, K)`` uint8.

        Raises:
            BadInput: not (N, 6) or (N, 4, 4), NaN or inf; NotRigid: a matrix not rigid.
        """
        q, valid, config = ik.robot_batch(self, locs, tool)
        return (q, valid, config) if configs else (q, valid)

    # ----------------------------------------------------------------- head and cameras
    def campos(self, head: Any, eye: str) -> np.ndarray:
        """CamPos: the camera's pose in FLANGE (TR 259 §6), from the Pinocchio model.

        Args:
            head: (3,) [rad] (phi, theta_L, theta_R).
            eye: ``"left"`` or ``"right"``.

        Returns:
            (4, 4) [mm] T_flange_cam.
        """
        self._need_head("CamPos and the cameras")
        cam = "cam_" + choice(eye, "eye", EYES)
        return self.relative(cam, "flange", _ZERO6, head)

    def camera_for(self, eye: str) -> Camera:
        """That eye's :class:`Camera`: ``eye_cameras[eye]`` if set, else the shared ``camera``."""
        return self.eye_cameras.get(choice(eye, "eye", EYES), self.camera)

    def _world_to_cam(self, q: Any, head: Any, eye: str) -> tuple[np.ndarray, np.ndarray]:
        self._need_head("Projection and rays")
        T = self.placement("cam_" + choice(eye, "eye", EYES), q, head)
        return T[:3, :3], T[:3, 3]

    def project(self, point: Any, q: Any, head: Any, eye: str, *, return_mask: bool = False) -> Any:
        """Pixels of LAB points through the whole LAB-to-camera chain (TR 259 §11).

        Args:
            point: (3,) or (N, 3) [mm] in LAB.
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).
            eye: ``"left"`` or ``"right"``.
            return_mask: as in :meth:`Camera.project`.

        Returns:
            (2,) or (N, 2) [px].

        Raises:
            BehindCamera: a point at or behind the lens plane.
        """
        p = as_array(point, "point", (3,))
        R, t = self._world_to_cam(q, head, eye)
        return self.camera_for(eye).project((p - t) @ R, return_mask=return_mask)

    def rays(self, pixels: Any, q: Any, head: Any, eye: str) -> tuple[np.ndarray, np.ndarray]:
        """Viewing rays of pixels, in LAB.

        Args:
            pixels: (2,) or (N, 2) [px].
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).
            eye: ``"left"`` or ``"right"``.

        Returns:
            ``(origin, directions)``: the lens centre (3,) [mm] and unit directions (N, 3).
        """
        R, t = self._world_to_cam(q, head, eye)
        return t, self.camera_for(eye).rays(pixels) @ R.T

    def aim(self, point: Any, q: Any, *, return_mask: bool = False) -> Any:
        """Head angles (phi, theta_L, theta_R) [rad] that centre a LAB point in both cameras.

        Closed form (TR 259 §10 with the notes' corrections), no iteration: one forward
        kinematics call for FLANGE, then the head geometry.

        Args:
            point: (3,) or (N, 3) [mm] in LAB.
            q: (6,) [rad] arm joints.
            return_mask: if True, return ``(angles, valid)`` with NaN rows instead of raising.

        Returns:
            (3,) or (N, 3) [rad].

        Raises:
            CannotAim: within |ALT_OFFSET| of the pitch axis, behind the head, closer than the
                lens, or outside the head's limits; the message says which.
        """
        self._need_head("Aiming")
        zeros = self._head_zeros if self._zeros_set else None
        return aim_from_flange_pose(
            self.placement("flange", q), point, self.head_geometry, zeros, return_mask=return_mask
        )

    # ----------------------------------------------------------------- Jacobians and gaze
    def image_jacobian(self, point: Any, q: Any, head: Any, eye: str) -> np.ndarray:
        """(2, 9) [px/rad]: d(pixel)/d(j1..j6, phi, theta_L, theta_R) of a static LAB point.

        See :func:`puma_head.gaze.image_jacobian`.
        """
        return gaze.image_jacobian(self, point, q, head, eye)

    def gaze_rates(self, point: Any, q: Any, head: Any, qdot: Any) -> np.ndarray:
        """(3,) [rad/s] head rates keeping the fixated LAB point centred while the arm moves.

        Args:
            point: (3,) [mm] in LAB.
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).
            qdot: (6,) [rad/s] the arm's joint rates.

        See :func:`puma_head.gaze.gaze_rates` for the residual.
        """
        return gaze.gaze_rates(self, point, q, head, qdot).rates

    def arm_rates_for_head(self, point: Any, q: Any, head: Any, head_rates: Any) -> np.ndarray:
        """(6,) [rad/s] minimum-norm arm rates that keep the point still while the head moves."""
        return gaze.arm_rates_for_head(self, point, q, head, head_rates)

    def jacobian(self, q: Any, frame: str = "tool", *, warn: bool = True) -> np.ndarray:
        """(6, 6) arm Jacobian of ``frame`` in LAB: rows v [mm/s] then w [rad/s]."""
        return gaze.arm_jacobian(self, q, frame, warn=warn)

    def singularity(self, q: Any) -> gaze.Singularity:
        """Wrist, elbow and shoulder singularity measures at ``q`` (6,) [rad]."""
        return gaze.singularity(self, q)

    # ----------------------------------------------------------------- dynamics
    def gravity(self, x: Any) -> np.ndarray:
        """(nv,) [N m] the torques that hold ``x`` (nq,) [rad] against gravity; see dynamics."""
        return dynamics.gravity(self, x)

    def mass_matrix(self, x: Any) -> np.ndarray:
        """(nv, nv) [kg m^2] the joint-space inertia at ``x`` (nq,), armature included."""
        return dynamics.mass_matrix(self, x)

    def inverse_dynamics(self, x: Any, v: Any, a: Any, *, friction: bool = True) -> np.ndarray:
        """(nv,) [N m] the torques for ``a`` [rad/s^2] at ``x`` [rad], ``v`` [rad/s] (RNEA)."""
        return dynamics.inverse_dynamics(self, x, v, a, friction_on=friction)

    def forward_dynamics(self, x: Any, v: Any, tau: Any, *, friction: bool = True) -> np.ndarray:
        """(nv,) [rad/s^2] the accelerations that ``tau`` [N m] gives at ``x``, ``v`` (ABA)."""
        return dynamics.forward_dynamics(self, x, v, tau, friction_on=friction)

    def friction(self, v: Any) -> np.ndarray:
        """(nv,) [N m] viscous plus Coulomb friction at joint rates ``v`` (nv,) [rad/s]."""
        return dynamics.friction(self, v)

    def set_payload(self, mass_kg: float, com_mm: Any, inertia: Any = None) -> None:
        """Carry a payload at TOOL: [kg], its centre of mass (3,) [mm] and inertia (3, 3)."""
        dynamics.set_payload(self, mass_kg, com_mm, inertia)

    # ----------------------------------------------------------------- collision, SRDF
    def _checker(self) -> Any:
        if self._collision is None:
            from .collision import SelfCollisionChecker

            self._collision = SelfCollisionChecker(self)
        return self._collision

    def collisions(self, q: Any, head: Any = HEAD_ZERO) -> list[tuple[str, str]]:
        """The colliding ``(link_a, link_b)`` pairs among those the SRDF enables; see collision."""
        return self._checker().collisions(self._config_vector(q, head).copy())

    def in_collision(self, q: Any, head: Any = HEAD_ZERO) -> bool:
        """True if the robot strikes itself at ``q`` (6,) and ``head`` (3,) [rad]."""
        return self._checker().in_collision(self._config_vector(q, head).copy())

    def distance(self, q: Any, head: Any = HEAD_ZERO) -> float:
        """[mm] The least distance between the enabled pairs (0 or less when touching)."""
        return self._checker().distance(self._config_vector(q, head).copy())

    @property
    def named_states(self) -> tuple[str, ...]:
        """The SRDF's group states: ``zero``, ``ready`` and (puma761) ``init``."""
        return tuple(collision.named_states(self))

    def named_state(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``(q (6,), head (3,))`` [rad] of an SRDF group state, e.g. ``"ready"``."""
        return collision.named_state(self, name)

    @property
    def wrapper(self) -> Any:
        """A ``pinocchio.RobotWrapper`` of this robot (model, collision and visual models)."""
        if self._wrapper is None:
            checker = self._checker()
            self._wrapper = pin.RobotWrapper(self.model, checker.geometry, self.visual_model)
        return self._wrapper

    # ----------------------------------------------------------------- visuals
    @property
    def visual_model(self) -> pin.GeometryModel:
        """Pinocchio's visual ``GeometryModel`` (primitives), built on first use."""
        if self._visual_model is None:
            gm = pin.buildGeomFromUrdfString(self.model, self.urdf, pin.GeometryType.VISUAL)
            self._visual_model = gm
        return self._visual_model
