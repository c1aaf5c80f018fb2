"""The kinematic core: one Pinocchio model of arm and head, and the state every capability needs.

:class:`Kinematics` is what the capabilities (``ik``, ``gaze``, ``dynamics``, ``collision``)
take, as pink's tasks take a ``Configuration``. It holds:

- the SI ``model`` and a millimetre copy for forward kinematics at the boundary;
- the frames and the joint limits;
- TOOL and BASE;
- the per-eye cameras, the head's geometry and its encoder zeros;
- the motor parameters, and the IK's parameters as one record (:class:`IKParams`).

Every member a capability reads is public. Poses come back as fresh (4, 4) copies in mm.

Threads: each thread gets its own ``pinocchio.Data`` (:attr:`Kinematics.data`), made on its first
call, so queries from many threads give exactly the one-thread answers. Changing the robot
(``set_tool``, ``set_base``, ``set_payload``, ``head_zeros``) while other threads query it is
not supported: make those changes first, then share it.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from . import description
from ._checks import as_array, check_rigid, choice, invert
from .camera import Camera
from .exceptions import BadInput, FrameNotFound, OutsideLimits
from .head import EYES, HEAD_JOINTS, HeadGeometry, read_head
from .records import NULLTOOL, Loc, loc_from_matrix, matrix_from_loc

_F64 = np.dtype(np.float64)

__all__ = [
    "HEAD_ZERO",
    "IKParams",
    "Kinematics",
    "Motors",
    "base_from_val",
    "motor_parameters",
]

#: The default head angles (0, 0, 0) [rad], an array so that calls skip a conversion.
HEAD_ZERO = np.zeros(3)
HEAD_ZERO.flags.writeable = False
_ZERO6 = np.zeros(6)
_ZERO6.flags.writeable = False


class IKParams(NamedTuple):
    """What the closed-form IK needs of an arm, as plain floats (its hot path is scalar Python).

    Attributes:
        a2: shoulder to elbow [mm].
        a3: the forearm offset [mm].
        d3: the shoulder offset [mm].
        d4: elbow to wrist centre [mm].
        flange: wrist centre to T6 [mm].
        sense: (6,) each joint's sign (+1 right-handed about its axis).
        lower: (6,) [rad] the arm's lower joint limits.
        upper: (6,) [rad] the arm's upper joint limits.
    """

    a2: float
    a3: float
    d3: float
    d4: float
    flange: float
    sense: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    @property
    def lengths(self) -> tuple[float, float, float, float, float]:
        """(a2, a3, d3, d4, flange) [mm], in the solvers' argument order."""
        return (self.a2, self.a3, self.d3, self.d4, self.flange)


@dataclass
class Motors:
    """A robot's motor terms, on the joint side of the gears.

    Attributes:
        terms: (nv,) each of ``armature`` [kg m^2], ``viscous`` [N m s/rad],
            ``coulomb_pos`` and ``coulomb_neg`` [N m]; read-only (``friction_terms`` holds
            the last three as floats, made once).
        link6: link 6's inertia without a payload (kept by the first ``set_payload``).
    """

    terms: dict[str, np.ndarray]
    link6: Any = None

    def __post_init__(self) -> None:
        for v in self.terms.values():  # read-only: the friction below is made from them once
            v.flags.writeable = False
        #: (viscous, coulomb_pos, coulomb_neg) as tuples of floats, for the per-call friction
        self.friction_terms = tuple(
            tuple(self.terms[k].tolist()) for k in ("viscous", "coulomb_pos", "coulomb_neg")
        )
        #: the same (3, nv) as one float64 array, for the compiled friction
        self.friction_array = np.array(self.friction_terms, dtype=float)
        self.friction_array.flags.writeable = False


def motor_parameters(config: dict[str, Any], nv: int) -> dict[str, np.ndarray]:
    """Joint-side motor terms (nv,) from a preset's YAML: armature, viscous, Coulomb +/-.

    SI: armature Jm G^2 [kg m^2], viscous B G^2 [N m s/rad], Coulomb |G| Tc [N m]. The head's
    motors are not modelled (zeros).
    """
    out = {k: np.zeros(nv) for k in ("armature", "viscous", "coulomb_pos", "coulomb_neg")}
    motors = config["dynamics"]["motors"]
    for i, j in enumerate(description.ARM_JOINTS):
        m = motors[j]
        g = float(m["gear"])
        out["armature"][i] = float(m["jm_kgm2"]) * g * g
        out["viscous"][i] = float(m["viscous_nms"]) * g * g
        out["coulomb_pos"][i] = abs(g) * float(m["coulomb_pos_nm"])
        out["coulomb_neg"][i] = abs(g) * float(m["coulomb_neg_nm"])
    return out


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


def _in_mm(M: pin.SE3) -> pin.SE3:
    return pin.SE3(M.rotation, M.translation * 1000.0)


class _Datas(threading.local):
    """One thread's own data, made on its first call.

    The ``pinocchio.Data`` of the SI model and of the mm copy, and the configuration buffer.
    """

    def __init__(self, model: pin.Model, mm_model: pin.Model) -> None:
        self.si = model.createData()
        self.mm = mm_model.createData()
        self.x = np.zeros(model.nq)


class Kinematics:
    """The kinematic core of a Puma arm with the Rochester head (see the module docstring).

    Args:
        arm: ``"puma560"`` (default) or ``"puma761"`` (the Rochester lab's arm).
        head: False for the bare arm, up to ``flange`` (``urdf/<arm>.urdf``): its q has six
            entries and the head's methods raise :class:`BadInput`.
        tool: the TOOL transform relative to T6 (a :class:`Loc`, mm and deg); it places the
            ``tool`` frame. VAL's default is NULLTOOL, the identity.
        base: VAL's BASE as a (4, 4) [mm] transform, a translation and a rotation about Z
            (see :func:`base_from_val`); LAB placements follow it. ``None`` is the identity.
        head_config: a calibrated head YAML (its path); its constants, per-eye cameras and
            encoder zeros replace the report's.

    Attributes:
        model: the ``pinocchio.Model`` (SI).
        mm_model: the same model in millimetres, for forward kinematics at the boundary.
        arm: the preset's name.
        has_head: whether the model carries the head.
        frames: every frame name (links, and ``tool``).
        joint_names: j1..j6, then (with the head) altitude, azimuth_left, azimuth_right.
        lower, upper: (nq,) [rad] the joint limits, in ``joint_names``' order.
        x_shape: ``(nq,)``, the shape of a generalised vector (as ``dynamics`` takes one).
        geometry: the arm's lengths a2, a3, d3, d4, flange [mm], from the preset's YAML.
        sense: (6,) each arm joint's sign.
        ik_params: the :class:`IKParams` the closed-form IK takes.
        tool: the TOOL transform in force (a relative :class:`Loc`); ``tool_matrix`` its
            (4, 4) [mm] T_t6_tool.
        base, base_inv: (4, 4) [mm] BASE (T_lab_base) and its inverse; ``base_is_identity``.
        camera: the :class:`Camera` of an eye with no camera of its own.
        eye_cameras: per-eye cameras (after calibration); an eye not here uses ``camera``.
        head_geometry: the head's Section 13.1 constants and limits.
        motors: the :class:`Motors` (armature, friction) of the arm.
        payload: ``(mass [kg], com (3,) [mm], inertia (3, 3) [kg m^2])`` or None.
        urdf: the URDF text the model was built from.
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
        self.head_config_path = None if head_config is None else str(head_config)
        self.head_config = description.head_config(head_config)
        self.urdf = description.urdf_string(arm, head, str(head_config or ""))
        self.model = pin.buildModelFromXML(self.urdf)
        body = {pin.FrameType.BODY, pin.FrameType.OP_FRAME}
        self._fid: dict[str, int] = {
            f.name: i for i, f in enumerate(self.model.frames) if f.type in body
        }
        self.frames: tuple[str, ...] = tuple(self._fid)
        names = description.ARM_JOINTS + (HEAD_JOINTS if head else ())
        self.joint_names = names
        # Pinocchio orders joints depth-first; our description gives j1..j6, altitude,
        # azimuth_left, azimuth_right, so its q and v vectors are exactly (q, head).
        order = [self.model.joints[self.model.getJointId(n)].idx_q for n in names]
        assert order == list(range(len(names))) and self.model.nv == len(names), order
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        k = self.config["kinematics"]
        self.geometry = {n: float(k[f"{n}_mm"]) for n in ("a2", "a3", "d3", "d4", "flange")}
        joints = self.config["joints"]
        self.sense = np.array([float(joints[j]["sense"]) for j in description.ARM_JOINTS])
        g = self.geometry
        self.ik_params = IKParams(
            g["a2"],
            g["a3"],
            g["d3"],
            g["d4"],
            g["flange"],
            sense=tuple(self.sense.tolist()),
            lower=tuple(self.lower[:6].tolist()),
            upper=tuple(self.upper[:6].tolist()),
        )
        self.motors = Motors(motor_parameters(self.config, self.model.nv))
        self.model.armature = self.motors.terms["armature"]  # Jm G^2, joint side
        self.payload: tuple[float, np.ndarray, np.ndarray] | None = None
        self._t6_joint_placement = self.model.frames[self._fid["t6"]].placement.copy()
        self._root = [
            (f.name, i)
            for i, f in enumerate(self.model.frames)
            if f.parentJoint == 0 and f.name not in ("universe", "lab")
        ]
        self._base_placements = {
            "joint": self.model.jointPlacements[1].copy(),
            **{n: self.model.frames[i].placement.copy() for n, i in self._root},
        }
        self.mm_model = pin.Model(self.model)
        for i in range(self.mm_model.njoints):
            self.mm_model.jointPlacements[i] = _in_mm(self.mm_model.jointPlacements[i])
        for f in self.mm_model.frames:
            f.placement = _in_mm(f.placement)
        self._datas = _Datas(self.model, self.mm_model)
        #: (nq,), the shape of a generalised vector: fast paths compare with this tuple
        #: rather than build one per call
        self.x_shape: tuple[int] = (self.model.nq,)
        self.base = np.eye(4)
        self.base_inv = np.eye(4)
        self.base_is_identity = True
        if base is not None:
            self.set_base(base)
        self.tool = NULLTOOL
        self.tool_matrix = np.eye(4)
        self.set_tool(tool)
        self.camera = Camera()
        self.eye_cameras: dict[str, Camera] = {}
        self.head_geometry = (
            HeadGeometry.default()
            if head_config is None
            else HeadGeometry.from_config(self.head_config)
        )
        self.head_zeros = np.zeros(3)
        if head_config is not None:  # per-eye cameras and encoder zeros, if it has them
            self.eye_cameras, self.head_zeros = read_head(self.head_config)

    @property
    def data(self) -> pin.Data:
        """The calling thread's ``pinocchio.Data`` of :attr:`model` (SI), made on first use."""
        return self._datas.si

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
        self._head_zeros.flags.writeable = False
        self.zeros_set = bool(np.any(z != 0.0))

    # ----------------------------------------------------------------- TOOL and BASE
    def set_tool(self, tool: Any) -> None:
        """Set the TOOL transform (relative to T6) that places the ``tool`` frame.

        Args:
            tool: (6,) [mm, deg] a relative :class:`Loc`; a remote point in front of the
                cameras is allowed (TR 259 §3.2).
        """
        T = matrix_from_loc(tool)
        if T.ndim != 2:
            raise BadInput(f"tool must be one Loc of shape (6,), got {np.shape(tool)}")
        fid = self._fid["tool"]
        M = self._t6_joint_placement * _se3_from_mm(T)
        self.model.frames[fid].placement = M
        self.mm_model.frames[fid].placement = _in_mm(M)
        self.tool = Loc(*(float(v) for v in np.asarray(tool, dtype=float)))
        self.tool_matrix = T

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
        J = M * self._base_placements["joint"]
        self.model.jointPlacements[1] = J
        self.mm_model.jointPlacements[1] = _in_mm(J)
        for name, i in self._root:
            F = M * self._base_placements[name]
            self.model.frames[i].placement = F
            self.mm_model.frames[i].placement = _in_mm(F)
        self.base = B.copy()
        self.base_inv = invert(B)
        self.base_is_identity = bool(np.array_equal(B, np.eye(4)))

    # ----------------------------------------------------------------- configurations
    def config_vector(self, q: Any, head: Any = HEAD_ZERO) -> np.ndarray:
        """The full configuration (nq,) [rad] Pinocchio takes: q, then the *true* head angles.

        Args:
            q: (6,) [rad] arm joints.
            head: (3,) [rad] head readings (phi, theta_L, theta_R); must be zero on a bare arm.

        Returns:
            A new array: j1..j6 and, with the head, reading + :attr:`head_zeros`.

        Raises:
            BadInput: a wrong shape, not numbers, NaN or inf, or head angles on a bare arm.
        """
        return self._config(q, head, self._datas).copy()

    def _config(self, q: Any, head: Any, datas: _Datas) -> np.ndarray:
        """:meth:`config_vector` in this thread's own buffer (no allocation on the FK path)."""
        qa = q if type(q) is np.ndarray else np.asarray(q, dtype=np.float64)
        ha = head if type(head) is np.ndarray else np.asarray(head, dtype=np.float64)
        if qa.shape != (6,):
            raise BadInput(f"q must have shape (6,) [rad], got {qa.shape}")
        if ha.shape != (3,):
            raise BadInput(
                f"head must have shape (3,) [rad] (phi, theta_L, theta_R), got {ha.shape}"
            )
        x = datas.x
        try:
            x[:6] = qa
            if self.has_head:
                x[6:] = ha
                if self.zeros_set:
                    x[6:] += self._head_zeros
                total = sum(x.tolist())
            elif ha is HEAD_ZERO:  # the bare arm's every call: no numpy reduction on it
                total = sum(x.tolist())
            else:
                hl = ha.astype(np.float64).tolist()
                total = sum(x.tolist()) + sum(hl)
        except (TypeError, ValueError):
            raise BadInput(f"q and head must be numbers, got {q!r} and {head!r}") from None
        if not self.has_head and ha is not HEAD_ZERO and any(v != 0.0 for v in hl):
            self.need_head("Head angles")
        if not math.isfinite(total):
            raise BadInput(f"q and head must be finite, got q={qa}, head={ha}")
        return x

    def need_head(self, what: str) -> None:
        """Raise :class:`BadInput` on a bare arm: ``what`` needs the head."""
        if not self.has_head:
            raise BadInput(
                f"{what} need the head, and this is the bare {self.arm} "
                f"(Robot({self.arm!r}, head=False)); use Robot({self.arm!r}) for the arm with "
                "the head"
            )

    def check_limits(self, q: Any, head: Any = HEAD_ZERO) -> None:
        """Raise :class:`OutsideLimits` unless ``q`` (6,) and ``head`` (3,) [rad] are in limits.

        ``head`` is a reading: its limits are on the true angles (reading + zero).
        """
        if type(q) is np.ndarray and type(head) is np.ndarray and self._within(q, head):
            return  # the common case, in floats: 2 us against numpy's 15
        x = np.concatenate([as_array(q, "q", (6,)).ravel(), as_array(head, "head", (3,)).ravel()])
        if x.shape != (9,):
            raise BadInput(f"q must be (6,) and head (3,), got {np.shape(q)} and {np.shape(head)}")
        if not self.has_head:
            if np.any(x[6:] != 0.0):
                self.need_head("head angles")
            x = x[:6]
        else:
            x[6:] += self._head_zeros
        bad = (x < self.lower - 1e-12) | (x > self.upper + 1e-12)
        if bad.any():
            parts = [
                f"{n}={math.degrees(v):.3f} deg not in [{math.degrees(lo):.1f}, "
                f"{math.degrees(hi):.1f}]"
                for n, v, lo, hi, b in zip(self.joint_names, x, self.lower, self.upper, bad)
                if b
            ]
            arm = np.flatnonzero(bad[:6])
            raise OutsideLimits(
                "outside joint limits: " + "; ".join(parts),
                [n for n, b in zip(self.joint_names, bad) if b],
                joint=int(arm[0]) + 1 if arm.size else None,
            )

    def _within(self, q: np.ndarray, head: np.ndarray) -> bool:
        """Whether (6,) ``q`` and (3,) ``head`` [rad] are finite and in limits (else False)."""
        if q.shape != (6,) or head.shape != (3,) or q.dtype != _F64 or head.dtype != _F64:
            return False
        x = q.tolist()
        if self.has_head:
            x += (head + self._head_zeros).tolist()
        elif head.any():
            return False
        lo, hi = (self.lower - 1e-12).tolist(), (self.upper + 1e-12).tolist()
        return all(a <= v <= b for v, a, b in zip(x, lo, hi))  # NaN is in no range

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
        return self.placement_se3(frame, q, head).homogeneous

    def placement_se3(self, frame: str, q: Any, head: Any = HEAD_ZERO) -> pin.SE3:
        """:meth:`placement` as Pinocchio's ``SE3`` [mm]: the caller's own copy.

        For code that acts with the pose (``SE3.actInv`` takes a LAB point into the frame in
        0.4 us), where reading a (4, 4) back into floats costs 0.6 us.

        Args:
            frame: a name from :attr:`frames`.
            q: (6,) [rad] arm joints j1..j6.
            head: (3,) [rad] (phi, theta_L, theta_R).

        Returns:
            T_lab_frame, rotation and translation [mm].
        """
        fid = self.frame_id(frame)
        return pin.updateFramePlacement(self.mm_model, self._fk(q, head), fid)

    def _fk(self, q: Any, head: Any, frames: bool = False) -> pin.Data:
        """This thread's mm data after forward kinematics at ``q`` and ``head``.

        ``q`` (6,) [rad], ``head`` (3,) [rad]: the joints' placements, and with ``frames``
        every frame's too.
        """
        d = self._datas
        x = self._config(q, head, d)
        fk = pin.framesForwardKinematics if frames else pin.forwardKinematics
        fk(self.mm_model, d.mm, x)
        return d.mm

    def placements(self, q: Any, head: Any = HEAD_ZERO) -> dict[str, np.ndarray]:
        """Every frame's pose in LAB, from one forward-kinematics call.

        Args:
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).

        Returns:
            ``{name: (4, 4) [mm]}`` for every name in :attr:`frames`.
        """
        oMf = self._fk(q, head, frames=True).oMf
        return {n: oMf[i].homogeneous for n, i in self._fid.items()}

    def relative(self, frame: str, to: str, q: Any, head: Any = HEAD_ZERO) -> np.ndarray:
        """(4, 4) [mm] T_to_frame: ``frame``'s pose expressed in frame ``to``."""
        a, b = self.frame_id(frame), self.frame_id(to)
        data = self._fk(q, head)
        Ma = pin.updateFramePlacement(self.mm_model, data, a)
        Mb = pin.updateFramePlacement(self.mm_model, data, b)
        return Mb.actInv(Ma).homogeneous

    def loc(self, q: Any, tool: Any = NULLTOOL) -> Loc:
        """The :class:`Loc` VAL would report for TOOL at arm joints ``q`` (6,) [rad].

        Args:
            q: (6,) [rad].
            tool: the TOOL transform in force (relative Loc, mm and deg).
        """
        out = loc_from_matrix(self.placement("t6", q) @ matrix_from_loc(tool))
        assert isinstance(out, Loc)
        return out

    # ----------------------------------------------------------------- the eyes
    def campos(self, head: Any, eye: str) -> np.ndarray:
        """CamPos: the camera's pose in FLANGE (TR 259 §6), from the Pinocchio model.

        Args:
            head: (3,) [rad] (phi, theta_L, theta_R) readings.
            eye: ``"left"`` or ``"right"``.

        Returns:
            (4, 4) [mm] T_flange_cam.
        """
        self.need_head("CamPos and the cameras")
        cam = "cam_" + choice(eye, "eye", EYES)
        return self.relative(cam, "flange", _ZERO6, head)

    def camera_for(self, eye: str) -> Camera:
        """That eye's :class:`Camera`: ``eye_cameras[eye]`` if set, else the shared ``camera``."""
        return self.eye_cameras.get(choice(eye, "eye", EYES), self.camera)

    def cameras(self) -> tuple[Camera, Camera]:
        """The left and the right eye's :class:`Camera`, as :meth:`camera_for` gives them."""
        return self.camera_for("left"), self.camera_for("right")
