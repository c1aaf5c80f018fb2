"""The facade: :class:`Robot`, a Puma arm with the Rochester head, in the report's frames.

``Robot`` is the kinematic core (:class:`~puma_head.kinematics.Kinematics`: the model, frames,
TOOL, BASE, cameras and forward kinematics) with one method per capability, each a
delegation to the module that owns it: ``ik``, ``gaze``, ``dynamics``, ``collision``. The
capabilities take the core and read only its public members (``docs/architecture.md``).

Threads: a ``Robot`` shared by many threads gives exactly the answers of one thread; each
thread has its own ``pinocchio.Data`` and collision data. Changing it (``set_tool``,
``set_base``, ``set_payload``, ``head_zeros``) while other threads use it is not supported.
"""

from __future__ import annotations

import threading
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from . import collision, dynamics, gaze, ik
from ._checks import as_array
from .description import ARM_JOINTS
from .exceptions import BadInput
from .frames import REPORT_FRAMES, frame_table
from .head import HEAD_JOINTS
from .kinematics import HEAD_ZERO, Kinematics, base_from_val
from .records import NULLTOOL

__all__ = [
    "ARM_JOINTS",
    "HEAD_JOINTS",
    "REPORT_FRAMES",
    "IKSolution",
    "Robot",
    "base_from_val",
    "frame_table",
]


class IKSolution(NamedTuple):
    """One inverse-kinematics solution.

    Attributes:
        q: (6,) [rad] arm joint angles.
        config: VAL's configuration words, e.g. ``"LEFTY ABOVE NOFLIP"``.
    """

    q: np.ndarray
    config: str


class Robot(Kinematics):
    """A Puma arm with the Rochester head, as a Pinocchio model.

    Its arguments are :class:`~puma_head.kinematics.Kinematics`'s: ``arm`` (``"puma560"``, the
    default, or ``"puma761"``), and keyword-only ``head`` (False: the bare arm), ``tool`` (a
    relative :class:`Loc` [mm, deg]), ``base`` ((4, 4) [mm], VAL's BASE) and ``head_config``
    (a calibrated head YAML).

    Attributes:
        model: the ``pinocchio.Model`` (SI).
        data: the calling thread's ``pinocchio.Data`` (each thread has its own).
        arm: the preset's name.
        frames: every frame name (links, and ``tool``).
        geometry: the arm's lengths a2, a3, d3, d4, flange [mm], from the preset's YAML.
        lower, upper: (nq,) [rad] joint limits of j1..j6, then (with the head) altitude,
            azimuth_left, azimuth_right.
        has_head: whether the model carries the head.
        camera: the :class:`Camera` an eye without its own uses; ``eye_cameras`` the
            per-eye ones of a calibrated head (:meth:`Kinematics.camera_for`).
        head_geometry: the head's Section 13.1 constants and limits.

    The rest of the core's members are in :class:`~puma_head.kinematics.Kinematics`.

    Threads: one ``Robot`` shared by many threads gives, bit for bit, the answers of one thread,
    for every query (placements, IK, aiming, projection, the Jacobians, dynamics, collisions):
    each thread has its own ``pinocchio.Data`` and collision data, made on its first call.
    Changing the robot (``set_tool``, ``set_base``, ``set_payload``, ``head_zeros``) while other
    threads query it is not supported; make the changes first, then share it.
    """

    # built on first use (collision geometry, RobotWrapper, visuals); one lock builds each once
    _collision: collision.SelfCollisionChecker | None = None
    _wrapper: Any = None
    _visual_model: pin.GeometryModel | None = None
    _lazy = threading.Lock()

    def __repr__(self) -> str:
        return (
            f"Robot({self.arm!r}, head={self.has_head}, tool={tuple(self.tool)}, "
            f"head_config={self.head_config_path!r})"
        )

    def __str__(self) -> str:
        head = "the Rochester head" if self.has_head else "no head"
        if self.has_head and self.head_config_path:
            head += f", calibrated ({self.head_config_path})"
        base = "" if self.base_is_identity else f", BASE at {self.base[:3, 3].round(3).tolist()}"
        return f"Robot: {self.arm} with {head}; TOOL {self.tool}{base}"

    # ----------------------------------------------------------------- inverse kinematics
    def _solutions(
        self, loc: Any, tool: Any, config: str | None, near: Any, collision_free: bool
    ) -> ik.Solutions:
        sols = ik.robot_solutions(self, loc, tool, config, near)
        if collision_free and sols:
            free = [s for s in sols if not self.in_collision(np.array(s[0]))]
            if not free:
                return sols.none_because("self-collision", "every in-limit solution strikes itself")
            sols[:] = free
        return sols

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
            The solutions, an :class:`~puma_head.ik.Solutions` list; when it is empty, its
            ``reason`` and ``detail`` say why and ``error()`` is the :class:`Unreachable`.
        """
        sols = self._solutions(loc, tool, config, near, collision_free)
        sols[:] = [IKSolution(np.array(q), w) for q, w in sols]
        return sols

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
        if config is None and near is None and not collision_free:
            q = ik.compiled_q(self, loc, tool)  # once numba is loaded: 2.5 us, not 18
            if q is not None:
                return q
        sols = self._solutions(loc, tool, config, near, collision_free)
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
        q, words = self._solutions(loc, tool, config, near, collision_free).first()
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

    # ----------------------------------------------------------------- the eyes
    def project(self, point: Any, q: Any, head: Any, eye: str, *, return_mask: bool = False) -> Any:
        """(2,) or (N, 2) [px] of LAB points (3,) or (N, 3) [mm]; see :func:`gaze.project`."""
        return gaze.project(self, point, q, head, eye, return_mask=return_mask)

    def rays(self, pixels: Any, q: Any, head: Any, eye: str) -> tuple[np.ndarray, np.ndarray]:
        """``(origin (3,) [mm], directions (N, 3))`` in LAB of pixels; see :func:`gaze.rays`."""
        return gaze.rays(self, pixels, q, head, eye)

    def aim(self, point: Any, q: Any, *, return_mask: bool = False) -> Any:
        """Head readings (phi, theta_L, theta_R) [rad] that centre a LAB point in both cameras.

        See :func:`puma_head.gaze.aim`: closed form, (3,) or (N, 3) [mm] points in LAB.

        Raises:
            CannotAim: the point cannot be centred; the message says why.
        """
        return gaze.aim(self, point, q, return_mask=return_mask)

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
    # the dynamics' own functions, bound as methods: a delegating call costs 0.1 us, a tenth
    # of a CRBA (benchmarks/RESULTS.md)
    gravity = dynamics.gravity
    mass_matrix = dynamics.mass_matrix

    def inverse_dynamics(self, x: Any, v: Any, a: Any, *, friction: bool = True) -> np.ndarray:
        """(nv,) [N m] the torques for ``a`` [rad/s^2] at ``x`` [rad], ``v`` [rad/s] (RNEA)."""
        return dynamics.inverse_dynamics(self, x, v, a, friction_on=friction)

    def forward_dynamics(self, x: Any, v: Any, tau: Any, *, friction: bool = True) -> np.ndarray:
        """(nv,) [rad/s^2] the accelerations that ``tau`` [N m] gives at ``x``, ``v`` (ABA)."""
        return dynamics.forward_dynamics(self, x, v, tau, friction_on=friction)

    def friction(self, v: Any) -> np.ndarray:
        """(nv,) [N m] viscous plus Coulomb friction at joint rates ``v`` (nv,) [rad/s]."""
        return dynamics.friction(self, v)

    def set_base(self, base: Any) -> None:
        """Set VAL's BASE, (4, 4) [mm] (:meth:`Kinematics.set_base`); the collision shapes follow.

        The base's own shape hangs from the model's root, where the checker placed it when it
        was made: it is made again on the next query, with the base's shape where BASE put it.
        """
        super().set_base(base)
        self._collision = None

    def set_payload(self, mass_kg: float, com_mm: Any, inertia: Any = None) -> None:
        """Carry a payload at TOOL: [kg], its centre of mass (3,) [mm] and inertia (3, 3)."""
        dynamics.set_payload(self, mass_kg, com_mm, inertia)

    # ----------------------------------------------------------------- collision, SRDF
    def _checker(self) -> collision.SelfCollisionChecker:
        if self._collision is None:
            with self._lazy:
                if self._collision is None:
                    self._collision = collision.SelfCollisionChecker(self)
        return self._collision

    def collisions(self, q: Any, head: Any = HEAD_ZERO) -> list[tuple[str, str]]:
        """The colliding ``(link_a, link_b)`` pairs among those the SRDF enables; see collision."""
        return self._checker().collisions(self.config_vector(q, head))

    def in_collision(self, q: Any, head: Any = HEAD_ZERO) -> bool:
        """True if the robot strikes itself at ``q`` (6,) and ``head`` (3,) [rad]."""
        return self._checker().in_collision(self.config_vector(q, head))

    def distance(self, q: Any, head: Any = HEAD_ZERO) -> float:
        """[mm] The least distance between the enabled pairs (0 or less when touching)."""
        return self._checker().distance(self.config_vector(q, head))

    def first_collision(self, qs: Any, head: Any = HEAD_ZERO) -> int | None:
        """The index of the first of the arm's joints ``qs`` (M, 6) [rad] in collision, or None.

        The same answer as :meth:`in_collision` row by row, with the head at ``head`` (3,)
        [rad], but with a query every few rows (conservative advancement, see
        :meth:`~puma_head.collision.SelfCollisionChecker.first_collision`).
        """
        Q = as_array(qs, "qs", (6,))
        if Q.ndim != 2:
            raise BadInput(f"qs must have shape (M, 6) [rad], got {Q.shape}")
        if len(Q) == 0:  # a path of no samples: none in collision
            return None
        rest = self.config_vector(Q[0], head)[6:]  # the head's, the same at every row
        return self._checker().first_collision(Q, rest)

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
