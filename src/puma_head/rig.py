"""The lab's robot as users drive it: TR 259 §15's Rob_Config, Head_Config and Camera.

:class:`Rig` holds the state (joints, TOOL, head angles) and derives every transform from it,
so nothing is ever stale. Motion goes through a controller
(:class:`~puma_head.controllers.Controller`), one for each of the report's three modes:
:class:`~puma_head.controllers.SimulatedController` ("simulated"),
:class:`~puma_head.val.ValConsole` (VAL's terminal line to a real or emulated controller,
"console") and :class:`~puma_head.rccl.Link` (RCCL's real-time stream, "purdue"). What a
controller can do beyond the two moves every one has is said by the small protocols of
:mod:`puma_head.controllers` it may also follow (``SetsTool``, ``SetsHand``, ``MovesPath``,
``MovesTrajectory``, ``ReportsWhere``, ``Attaches``, ``Aborts``, ``Calibrates``,
``ConnectedWhere``), each checked with ``isinstance``; they are ``rig``'s names too.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from . import motion
from ._checks import as_array, as_float, choice, invert
from ._window import Window
from .camera import Camera

# the controller's protocols and the simulated one: their home is controllers; rig's names too
from .controllers import (  # noqa: F401
    HAND_STATES,
    KEEP_LOG,
    Aborts,
    Attaches,
    Calibrates,
    ConnectedWhere,
    Controller,
    Hand,
    MovesPath,
    MovesTrajectory,
    ReportsWhere,
    SetsHand,
    SetsTool,
    SimulatedController,
    supports,
)
from .description import ARMS
from .exceptions import (
    BadInput,
    ControllerLost,
    ControllerMismatch,
    ControllerOutOfSync,
    SelfCollision,
)
from .head import EYES
from .kinematics import base_from_val
from .model import REPORT_FRAMES, Robot, frame_table
from .records import NULLTOOL, JntAng, Loc, matrix_from_loc
from .stereo import triangulate

__all__ = [
    "KEEP_MOTIONS",
    "Rig",
]

#: [mm] and [deg]: how far the rig's FK of a controller's printed joints may be from the Loc it
#: prints (joints to 0.001 deg over arms of 1-2 m, X Y Z to 0.01 mm, O A T to 0.001 deg)
WHERE_FIT_MM = 0.1
WHERE_FIT_DEG = 0.01
#: The newest paths :attr:`Rig.history` keeps (each 10-60 kB at 1 kHz): memory stays flat
#: over any number of motions; ``history.total`` counts them all.
KEEP_MOTIONS = 100


class Rig:
    """The robot's state: arm joints, TOOL, head angles, and every derived transform.

    Args:
        arm: ``"puma560"`` or ``"puma761"`` (the Rochester arm).
        tool: the TOOL transform, a relative :class:`Loc` (mm, deg).
        controller: where moves go; default :class:`~puma_head.controllers.SimulatedController`.
        head_config: a calibrated head YAML (path), as ``Robot(arm, head_config=...)`` takes.
        robot: drive this :class:`Robot` (with the head) instead of making one; the rig then
            owns its TOOL. Give ``arm`` and ``head_config`` only with a robot that has them.

    Each part carries a "time last modified" in :attr:`modified` (``time.time()`` seconds):
    ``"joints"``, ``"head"``, ``"tool"``, ``"camera"``, ``"hand"``.

    Attributes:
        robot: the :class:`Robot` the rig computes with.
        nose: (3,) [mm] §15's ``Hd_Nose``, the end of the head's nose in FLANGE; zero by
            default (the report gives no value).
        modified: {part: [s] ``time.time()``} when each part last changed.
        history: the paths the arm has followed (:class:`~puma_head.motion.Trajectory`),
            oldest first: the newest :data:`KEEP_MOTIONS`, in a
            ``Window`` (a deque that slices); ``history.total``
            counts every one.

    Raises:
        BadInput: ``robot`` is not a Robot with the head, or disagrees with ``arm`` or
            ``head_config``.
    """

    def __init__(
        self,
        arm: str | None = None,
        tool: Any = NULLTOOL,
        controller: Controller | None = None,
        *,
        head_config: Any = None,
        robot: Robot | None = None,
    ) -> None:
        if robot is None:
            robot = Robot(arm or "puma560", tool=tool, head_config=head_config)
        else:
            if not isinstance(robot, Robot) or not robot.has_head:
                raise BadInput(f"robot must be a Robot with the head, got {robot!r}")
            if arm is not None and arm != robot.arm:
                raise BadInput(f"arm={arm!r} but the robot given is a {robot.arm}")
            if head_config is not None and str(head_config) != robot.head_config_path:
                raise BadInput(
                    f"head_config={str(head_config)!r} but the robot given has "
                    f"{robot.head_config_path!r}: build the Robot with it"
                )
            if tuple(tool) != tuple(NULLTOOL):
                robot.set_tool(tool)
        self.robot = robot
        self.controller: Controller = controller or SimulatedController()
        self._q = np.zeros(6)
        self._head = np.zeros(3)
        now = time.time()
        self.modified = {"joints": now, "head": now, "tool": now, "camera": now, "hand": now}
        self._cache: dict[str, np.ndarray] | None = None
        self.nose = np.zeros(3)
        self._speed = 100.0
        self._hand = Hand("open")
        self._trusted = True
        self.history: Window[motion.Trajectory] = Window(KEEP_MOTIONS)
        if supports(self.controller, ConnectedWhere):  # before anything is sent
            self._check_controller(*self.controller.connected_where)
        if supports(self.controller, Attaches):  # it computes with the arm: then where it is
            self.controller.attach(self.robot)
            self.sync()

    @property
    def camera(self) -> Camera:
        """The left eye's :class:`Camera` (§15's Camera, with ``Ca_Focus_Dist``, ``Ca_Fstop``).

        Both eyes share it unless the head is calibrated: :meth:`camera_for` gives each eye's.
        """
        return self.robot.camera_for("left")

    def camera_for(self, eye: str) -> Camera:
        """That eye's :class:`Camera`, the robot's own (:meth:`Kinematics.camera_for`)."""
        return self.robot.camera_for(eye)

    @property
    def speed(self) -> float:
        """VAL's ``SPEED`` [percent of the monitor speed], §15's ``Rob_Speed[0]``; default 100.

        Kept to VAL's resolution, 0.01 % (VAL holds a speed as a 16-bit count of hundredths),
        so that what the rig plans at is what a controller is sent (``SPEED 33.33``).
        """
        return self._speed

    @speed.setter
    def speed(self, percent: float) -> None:
        v = as_float(percent, "speed")
        if not 0.0 < v <= 100.0:
            raise BadInput(f"speed is a percentage in (0, 100], got {percent!r}")
        if round(v, 2) < 0.01:
            raise BadInput(f"speed {percent!r} is below VAL's resolution, 0.01 percent")
        self._speed = round(float(v), 2)

    @property
    def hand(self) -> Hand:
        """The hand: its state (:class:`~puma_head.controllers.Hand`), opening [mm]; open at first.

        The lab's Puma carried the head, not a hand: with the simulated controller the hand
        is a recorded signal (its log), and nothing is gripped.
        """
        return self._hand

    def set_hand(self, state: str, opening_mm: float | None = None) -> Hand:
        """Open, close or relax the hand (VAL's OPENI, CLOSEI, RELAX): sent, then recorded.

        Args:
            state: ``"open"``, ``"closed"`` or ``"relaxed"``.
            opening_mm: [mm] a servo hand's opening (>= 0), or None.

        Raises:
            BadInput: an unknown state or a bad opening; the rig is unchanged.
            Exception: whatever the controller raises to refuse it; the rig is unchanged.
        """
        st = choice(state, "hand state", HAND_STATES)
        mm = None
        if opening_mm is not None:
            mm = float(as_array([opening_mm], "opening_mm", (1,))[0])
            if mm < 0.0:
                raise BadInput(f"a hand opening is >= 0 mm, got {opening_mm!r}")
        hand = Hand(st, mm)
        if supports(self.controller, SetsHand):
            self.controller.set_hand(hand)
        self._hand = hand
        self.modified["hand"] = time.time()
        return hand

    def set_base(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, rz: float = 0.0) -> None:
        """VAL's ``BASE dx, dy, dz, rz``: the Puma's base in LAB, [mm] and [deg]; joints stay.

        Every location the rig reports is in LAB, so the arm's Loc moves with the base.
        See :func:`~puma_head.kinematics.base_from_val`.
        """
        self.robot.set_base(base_from_val(dx, dy, dz, rz))
        self._cache = None
        self.modified["joints"] = time.time()

    # ------------------------------------------------------------------ state
    @property
    def mode(self) -> str:
        """TR 259 §15's Rob_Config mode: ``"simulated"``, ``"console"`` or ``"purdue"``."""
        return str(self.controller.mode)

    @property
    def arm(self) -> str:
        """The arm preset's name."""
        return self.robot.arm

    @property
    def q(self) -> np.ndarray:
        """(6,) [rad] the arm's joints (a copy)."""
        return self._q.copy()

    @property
    def jntang(self) -> JntAng:
        """The joints as VAL's precision point [deg]."""
        return JntAng.from_radians(self._q)

    @property
    def head(self) -> np.ndarray:
        """(3,) [rad] (phi, theta_L, theta_R) (a copy)."""
        return self._head.copy()

    @property
    def tool(self) -> Loc:
        """The TOOL transform as a relative Loc [mm, deg] (Rob_Tool)."""
        return self.robot.tool

    @property
    def loc(self) -> Loc:
        """The TOOL location VAL would report [mm, deg] (Rob_Location)."""
        return self.robot.loc(self._q, self.robot.tool)

    def _placements(self) -> dict[str, np.ndarray]:
        if self._cache is None:
            self._cache = self.robot.placements(self._q, self._head)
        return self._cache

    def placement(self, frame: str) -> np.ndarray:
        """(4, 4) [mm] any frame in LAB at the current state."""
        self.robot.frame_id(frame)
        return self._placements()[frame].copy()

    @property
    def flange(self) -> np.ndarray:
        """(4, 4) [mm] FLANGE in LAB (Rob_FLANGE)."""
        return self.placement("flange")

    @property
    def flange_inv(self) -> np.ndarray:
        """(4, 4) [mm] LAB in FLANGE (Rob_Fl_Inv)."""
        return invert(self.placement("flange"))

    def campos(self, eye: str) -> np.ndarray:
        """(4, 4) [mm] CamPos: the camera in FLANGE (Hd_CamL_Pos, Hd_CamR_Pos)."""
        P = self._placements()
        return invert(P["flange"]) @ P["cam_" + choice(eye, "eye", EYES)]

    def campos_inv(self, eye: str) -> np.ndarray:
        """(4, 4) [mm] the inverse of CamPos (Hd_CamL_Inv, Hd_CamR_Inv)."""
        return invert(self.campos(eye))

    def camera_pose(self, eye: str) -> np.ndarray:
        """(4, 4) [mm] the camera in LAB: FLANGE . CamPos."""
        return self.placement("cam_" + choice(eye, "eye", EYES))

    # ------------------------------------------------------------------ motion
    def _refuse_collision(self, q: np.ndarray, head: np.ndarray, where: str) -> None:
        pairs = self.robot.collisions(q, head)
        if pairs:
            raise SelfCollision(pairs, where)

    def _send_tool(self, tool: Loc) -> None:
        if supports(self.controller, SetsTool):
            self.controller.set_tool(tool)

    def _check_controller(self, loc: Loc, joints: JntAng) -> None:
        """Refuse a controller whose WHERE this rig's arm and TOOL do not explain.

        The rig's FK of WHERE's joints must give WHERE's Loc to its printed precision (joints
        to 0.001 deg, X Y Z to 0.01 mm, O A T to 0.001 deg): within :data:`WHERE_FIT_MM` and
        :data:`WHERE_FIT_DEG`, compared as transforms (O and T are not apart at A = +-90).

        Raises:
            ControllerMismatch: it does not; names the arm presets that would fit.
        """
        q = joints.radians

        def off(robot: Robot) -> tuple[float, float, Loc]:
            T = robot.placement("tool", q)
            W = matrix_from_loc(loc)
            c = (np.trace(T[:3, :3].T @ W[:3, :3]) - 1.0) / 2.0
            angle = math.degrees(math.acos(min(1.0, max(-1.0, c))))
            return float(np.linalg.norm(T[:3, 3] - W[:3, 3])), angle, robot.loc(q)

        mm, deg, predicted = off(self.robot)
        if mm <= WHERE_FIT_MM and deg <= WHERE_FIT_DEG:
            return
        fits = []
        for arm in ARMS:
            other = Robot(arm, head=False, tool=self.robot.tool, base=self.robot.base)
            o_mm, o_deg, _ = off(other)
            if o_mm <= WHERE_FIT_MM and o_deg <= WHERE_FIT_DEG:
                fits.append(arm)
        raise ControllerMismatch(loc, predicted, fits, f"{mm:.2f} mm and {deg:.3f} deg apart")

    @contextlib.contextmanager
    def _arm_command(self) -> Iterator[None]:
        """An arm motion on the controller, and what its failure means.

        A lost line, or a controller that lost track of the arm, leaves the rig not knowing
        where the arm is, until :meth:`sync`.
        """
        try:
            yield
        except (ControllerLost, ControllerOutOfSync):
            self._trusted = False
            raise

    def _send_path(self, qs: np.ndarray) -> None:
        """Send a path to the controller, all of it or (in effect) none of it.

        With ``move_path`` the controller takes it whole. Otherwise step by step; on a refusal
        the arm is sent back through the steps it took, to where it started, and the refusal
        is raised. If the way back is refused too, :class:`ControllerOutOfSync` says where
        the arm was last sent.
        """
        with self._arm_command():
            self._send_steps(qs)

    def _send_steps(self, qs: np.ndarray) -> None:
        if supports(self.controller, MovesPath):
            self.controller.move_path(qs.copy())
            return
        done = 0
        try:
            for qk in qs:
                self.controller.move_joints(qk.copy())
                done += 1
        except Exception:
            back = [*qs[: max(done - 1, 0)][::-1], self._q] if done else []
            for k, qk in enumerate(back):
                try:
                    self.controller.move_joints(np.array(qk, dtype=float))
                except Exception as undo:
                    raise ControllerOutOfSync(
                        f"the controller refused step {done + 1} of {len(qs)}, and then the "
                        f"way back at step {k + 1} of {len(back)}: the arm was last sent to "
                        f"{np.degrees(back[k - 1] if k else qs[done - 1]).round(3).tolist()} "
                        f"deg; the rig still holds the start"
                    ) from undo
            raise

    def move(self, target: Any, *, config: str | None = None, path: str = "joint") -> np.ndarray:
        """Move the arm (Rob_Move) along a VAL motion to a :class:`Loc` or a :class:`JntAng`.

        ``path="joint"`` is VAL's MOVE (:func:`puma_head.motion.move`), ``"straight"`` its
        MOVES (:func:`puma_head.motion.moves`, Loc targets only), both at :attr:`speed`. For a
        Loc, MOVE takes the IK solution nearest the current joints (or the nearest with VAL
        configuration ``config``, e.g. ``"RIGHTY ABOVE"``); MOVES keeps the configuration.
        The whole path is checked (limits, reach, self-collision with the head as it is) before
        the controller is sent anything; then it is sent whole (all-or-nothing, see
        :class:`~puma_head.controllers.Controller`) and recorded in :attr:`history`.

        Returns:
            (6,) [rad] the new joints.

        Raises:
            Unreachable: the Loc (or, for MOVES, some of the line) cannot be reached; for a
                line ``.fraction`` says where.
            OutsideLimits: the JntAng is outside the joint limits.
            SelfCollision: the arm would strike itself somewhere on the path.
            BadInput: neither a Loc nor a JntAng, a JntAng for MOVES, or an unknown ``path``.
        On any error the rig is left exactly as it was.
        """
        kind = choice(path, "path", ("joint", "straight"))
        if not isinstance(target, (JntAng, Loc)):
            raise BadInput(
                f"move takes a Loc or a JntAng, got {type(target).__name__}; wrap "
                "six numbers as Loc(...) [mm, deg] or JntAng(...) [deg]"
            )
        if kind == "straight":
            if config is not None:
                raise BadInput("a straight-line move keeps its configuration: config is for MOVE")
            if isinstance(target, JntAng):
                raise BadInput("a straight-line move (MOVES) takes a Loc, not a JntAng")
            traj = motion.moves(self.robot, self._q, target, speed=self._speed)
        else:
            traj = motion.move(self.robot, self._q, target, config=config, speed=self._speed)
        return self.follow(traj)

    def appro(self, loc: Any, dist_mm: float, *, path: str = "joint") -> np.ndarray:
        """VAL's APPRO (``path="straight"``: APPROS): to ``dist_mm`` back along loc's z.

        See :func:`puma_head.motion.appro`; checked and sent as :meth:`move` is.
        """
        straight = choice(path, "path", ("joint", "straight")) == "straight"
        traj = motion.appro(self.robot, self._q, loc, dist_mm, straight=straight, speed=self._speed)
        return self.follow(traj)

    def depart(self, dist_mm: float, *, path: str = "joint") -> np.ndarray:
        """VAL's DEPART (``path="straight"``: DEPARTS): back ``dist_mm`` along TOOL z.

        See :func:`puma_head.motion.depart`; checked and sent as :meth:`move` is.
        """
        straight = choice(path, "path", ("joint", "straight")) == "straight"
        traj = motion.depart(self.robot, self._q, dist_mm, straight=straight, speed=self._speed)
        return self.follow(traj)

    def drive(self, joint: int, change_deg: float) -> np.ndarray:
        """VAL's DRIVE: turn joint ``joint`` (1..6) by ``change_deg`` [deg], at :attr:`speed`.

        See :func:`puma_head.motion.drive`; checked and sent as :meth:`move` is.
        """
        return self.follow(motion.drive(self.robot, self._q, joint, change_deg, speed=self._speed))

    def follow(self, traj: motion.Trajectory) -> np.ndarray:
        """Check a :class:`~puma_head.motion.Trajectory` whole, then send it and record it.

        Args:
            traj: a path that starts at the rig's joints.

        Returns:
            (6,) [rad] the joints at its end.

        Raises:
            BadInput: the path does not start at the current joints (within 1e-9 rad).
            OutsideLimits: a sample outside the joint limits.
            SelfCollision: a sample where the arm (with the head as it is) strikes itself.
        The rig is unchanged on any error, and on a controller's refusal.
        """
        if not isinstance(traj, motion.Trajectory):
            raise BadInput(f"follow takes a motion.Trajectory, got {type(traj).__name__}")
        if np.abs(traj.q[0] - self._q).max() > 1e-9:
            raise BadInput(
                "the path does not start at the rig's joints: make it from rig.q "
                f"({np.degrees(self._q).round(3).tolist()} deg)"
            )
        lo, hi = self.robot.lower[:6], self.robot.upper[:6]
        qt = traj.q.T.copy()  # each joint's samples in a row: 2x faster to reduce than columns
        if (qt.min(axis=1) < lo).any() or (qt.max(axis=1) > hi).any():
            k = int(np.argmax(((traj.q < lo) | (traj.q > hi)).any(axis=1)))
            self.robot.check_limits(traj.q[k], self._head)  # raises OutsideLimits, naming it
        hit = self.robot.first_collision(traj.q, self._head)  # every sample, before sending
        if hit is not None:
            where = f"at sample {hit} of {len(traj)} ({traj.t[hit]:.3f} s) of the path"
            self._refuse_collision(traj.q[hit], self._head, where)
        self._check_trusted()
        controller = self.controller
        with self._arm_command():  # lost or out of sync: untrusted until sync()
            if supports(controller, MovesTrajectory):
                controller.move_trajectory(traj)
            else:
                self._send_path(traj.q[1:] if len(traj) > 1 else traj.q)
        self._q = traj.q[-1].copy()
        self._cache = None
        self.modified["joints"] = time.time()
        self.history.append(traj)
        return self.q

    @property
    def trusted(self) -> bool:
        """Whether the rig knows where the arm is (no units).

        False after the line was lost, or the controller lost track of the arm, during a
        motion, until :meth:`sync`.
        """
        return self._trusted

    def _check_trusted(self) -> None:
        if not self._trusted:
            raise ControllerOutOfSync(
                "the rig does not know where the arm is since the line to the controller was "
                "lost or the controller lost track of it: Rig.sync() reads the joints back"
            )

    def sync(self) -> JntAng:
        """Read the controller's joints back (its ``where()``) and take them as the rig's [deg].

        A controller without ``where`` (the simulated one) is where the rig says. Afterwards the
        rig trusts its state again.

        Raises:
            OutsideLimits: the controller reports joints outside the limits; nothing changes.
            Exception: whatever the controller raises (e.g. ``ControllerLost``).
        """
        got = self.controller.where() if supports(self.controller, ReportsWhere) else self.jntang
        q = got.radians
        self.robot.check_limits(q, self._head)
        self._q = q
        self._cache = None
        self._trusted = True
        self.modified["joints"] = time.time()
        return JntAng.from_radians(q)

    def move_head(self, alt: float, az_left: float, az_right: float) -> np.ndarray:
        """Move the head (Head_Move): altitude phi and the two azimuths [rad].

        Raises:
            OutsideLimits: an angle outside the head's limits; the rig is unchanged.
            SelfCollision: the head would strike the arm or itself; the rig is unchanged.
        """
        h = as_array([alt, az_left, az_right], "head", (3,))
        self.robot.check_limits(self._q, h)
        self._refuse_collision(self._q, h, "with these head angles")
        self.controller.move_head(h)
        self._head = h
        self._cache = None
        self.modified["head"] = self.modified["camera"] = time.time()
        return self.head

    def set_tool(self, loc: Any) -> None:
        """Set the TOOL transform (Rob_Set_Tool), a relative Loc [mm, deg]. Joints stay.

        Raises:
            BadInput: not one finite Loc; the rig is unchanged.
            Exception: whatever the controller raises to refuse it; the rig is unchanged.
        """
        previous = self.robot.tool
        self.robot.set_tool(loc)  # validates before it changes anything
        try:
            self._send_tool(self.robot.tool)
        except Exception:
            self.robot.set_tool(previous)
            raise
        self._cache = None
        self.modified["tool"] = time.time()

    def look_at(self, point: Any) -> np.ndarray:
        """Aim both cameras at a LAB point [mm]; returns the head angles (3,) [rad].

        Raises:
            CannotAim: the point cannot be centred from here; the rig is unchanged.
        """
        h = self.robot.aim(point, self._q)
        return self.move_head(*h)

    def locate(self, px_left: Any, px_right: Any, *, method: str = "pinv") -> np.ndarray:
        """Triangulate pixel pairs into LAB with the current camera poses and each eye's camera.

        Each eye's pixels go through its own intrinsics and lens (a calibrated head's).

        Args:
            px_left: (2,) or (N, 2) [px] in the left camera.
            px_right: (2,) or (N, 2) [px] in the right camera.
            method: ``"pinv"``, ``"midpoint"`` or ``"optimal"``.

        Returns:
            (3,) or (N, 3) [mm] in LAB.
        """
        return triangulate(
            px_left,
            px_right,
            self.camera_pose("left"),
            self.camera_pose("right"),
            method=method,
            camera=self.robot.camera_for("left"),
            camera_right=self.robot.camera_for("right"),
        )

    def project(self, point: Any) -> tuple[np.ndarray, np.ndarray]:
        """Pixels of LAB point(s) [mm] in the left and right cameras at the current state."""
        return (
            self.robot.project(point, self._q, self._head, "left"),
            self.robot.project(point, self._q, self._head, "right"),
        )

    def orbit(
        self, point: Any, angles: Any, axis: Any = (0.0, 1.0, 0.0)
    ) -> tuple[list[Loc], np.ndarray]:
        """Turn the head about a LAB point with the wrist, the head motors still (§3.2).

        Sets TOOL to the remote point (a TOOL whose origin is ``point``, FLANGE's axes), then
        moves the arm through the orbit's steps. All-or-nothing: the whole path is solved
        first, and if any step is unreachable nothing moves. If the controller refuses the TOOL
        or any step, the arm is sent back to the start, the TOOL restored, and the refusal
        raised: the rig is unchanged.

        Args:
            point: (3,) [mm] in LAB, e.g. the fixated point.
            angles: (K,) [rad] rotation angles from the current pose.
            axis: (3,) the axis in TOOL (FLANGE) axes; (0, 1, 0) circles sideways.

        Returns:
            The K TOOL locations and the joints (K, 6) [rad] visited.
        """
        self._check_trusted()
        tool = motion.remote_tool(self.robot, point, self._q)
        locs, qs = motion.orbit(self.robot, self._q, tool, angles, axis)
        for k, qk in enumerate(qs):
            self._refuse_collision(qk, self._head, f"at step {k + 1} of {len(qs)} of the orbit")
        previous = self.robot.tool
        self._send_tool(tool)
        try:
            self._send_path(qs)
        except Exception:
            self._send_tool(previous)
            raise
        self.robot.set_tool(tool)
        self._q = qs[-1].copy()
        self._cache = None
        self.modified["joints"] = self.modified["tool"] = time.time()
        return locs, qs

    # ------------------------------------------------------------------ dumps
    def __str__(self) -> str:
        deg = np.degrees
        P = self._placements()
        head = deg(self._head)
        g = self.robot.head_geometry
        lines = [
            f"Rig: {self.arm}, controller {self.controller.mode!r}"
            + (f", head {self.robot.head_config_path}" if self.robot.head_config_path else ""),
            f"  JntAng [deg]  {self.jntang}",
            f"  Loc           {self.loc}",
            f"  TOOL          {self.tool}",
            f"  Head [deg]    altitude {head[0]:.3f}, azimuth L {head[1]:.3f}, "
            f"azimuth R {head[2]:.3f}",
            *self._camera_lines(),
            f"  Head consts   NECK {g.neck}, LEFT {g.left}, RIGHT {g.right}, ALT {g.alt}, "
            f"AZ {g.az} mm",
            "  Modified      "
            + ", ".join(
                f"{k} {time.strftime('%H:%M:%S', time.localtime(v))}.{int(v % 1 * 1000):03d}"
                for k, v in self.modified.items()
            ),
            "",
            frame_table(P, REPORT_FRAMES),
        ]
        return "\n".join(lines)

    def _camera_lines(self) -> list[str]:
        left, right = self.robot.cameras()
        out = []
        for label, cam in (
            (("Camera", left),) if left is right else (("Camera L", left), ("Camera R", right))
        ):
            lens = f", lens {cam.distortion}" if cam.has_distortion else ""
            out.append(
                f"  {label:<14}f = {cam.f} px, s = {cam.s}, centre {cam.center}, "
                f"{cam.size[0]}x{cam.size[1]}{lens}"
            )
        return out

    def __repr__(self) -> str:
        return (
            f"Rig(arm={self.arm!r}, q_deg={np.round(np.degrees(self._q), 3).tolist()}, "
            f"head_deg={np.round(np.degrees(self._head), 3).tolist()}, tool={self.tool})"
        )
