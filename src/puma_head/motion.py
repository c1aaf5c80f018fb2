"""VAL's motions as time-parameterised joint paths: MOVE, MOVES, APPRO, DEPART and DRIVE.

Every function returns a :class:`Trajectory`, sampled every ``dt`` seconds, that starts and
ends at rest and never exceeds a joint velocity limit (the URDF's) or acceleration limit
(``accel_deg_s2`` in the arm's YAML). Nothing moves here: :class:`~puma_head.Rig` checks a
path whole (limits, reach, self-collision) and then sends it.

Time scaling is `ruckig <https://ruckig.com>`_'s jerk-limited profile (a seven-phase S-curve:
acceleration ramps, never steps):

- a joint motion (``move``, ``drive``, and ``appro`` / ``depart`` by default) is the straight
  line in joint space, VAL's joint-interpolated MOVE: every joint starts and stops together.
  One ruckig profile runs on the line's parameter under the tightest joint's limits, which is
  the time-optimal jerk-limited motion along that line;
- a straight-line motion (``moves``, ``straight=True``) runs one ruckig profile on the path
  parameter s in [0, 1]: position linear, orientation on the slerp, and IK (the same
  closed-form branch all along) at every sample. The profile's limits on s come from the
  largest |dq/ds| and |d2q/ds2| along the path, so the cruise is at constant tool speed, as
  VAL's MOVES is. The samples and knots are then checked, and the profile time-scaled (limits
  V c, A c^2, J c^3: the same path, c times as fast) until the tightest joint just meets its
  velocity or acceleration limit.

Speed is VAL's ``SPEED`` [percent]: velocity limits times p, acceleration times p^2 and jerk
times p^3, so a path at 50 % is the same path taking exactly twice as long.

Also here: the §3.2 remote TOOL (:func:`remote_tool`) and the orbit about it (:func:`orbit`).
Why ruckig and not TOPP-RA, and what was tried first, is in ``docs/motion.md``.
"""

from __future__ import annotations

import itertools
import math
import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _kernels, ik
from ._checks import as_array, as_float, check_rigid, column_max, skew
from .exceptions import BadInput, OutsideLimits, Unreachable
from .model import Robot
from .records import JntAng, Loc, loc_from_matrix, matrix_from_loc
from .straight import Branch, Line  # a MOVES' line and the branch along it

__all__ = [
    "JUMP_RAD",
    "MAX_SAMPLES",
    "Trajectory",
    "appro",
    "depart",
    "drive",
    "limits",
    "move",
    "moves",
    "orbit",
    "remote_tool",
]

#: [rad] A joint that changes more than this between two of a straight path's grid points
#: (1/1000 of the path apart) is passing through a singularity: the path needs a change of
#: configuration, which MOVES cannot make.
JUMP_RAD = 0.25
#: The most samples a path may have (10 000 s at 1 kHz): beyond it a dt or a speed is wrong.
MAX_SAMPLES = 10_000_000
#: How much slower than the interpolated derivatives allow a straight path is first timed.
_PRESCALE_MARGIN = 2e-5
#: [rad] A joint move this small is no move: ruckig cannot time a profile of 1e-17 rad.
_STILL_RAD = 1e-12


@dataclass(frozen=True)
class Trajectory:
    """A time-parameterised arm path: samples every ``dt`` s, at rest at both ends.

    Attributes:
        t: (M,) [s] sample times, 0 to ``duration`` (the last step may be shorter).
        q: (M, 6) [rad] joints.
        qd: (M, 6) [rad/s] joint velocities.
        qdd: (M, 6) [rad/s^2] joint accelerations.
        kind: ``"joint"`` (joint-interpolated) or ``"straight"`` (TOOL on a line).
        knots: [s] the times where the profile's phases meet (its jerk changes).
        speed: VAL's SPEED [percent] it was made at.
        config: VAL's configuration words at the end.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    kind: str
    knots: np.ndarray
    speed: float
    config: str
    _at: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]] = field(repr=False)

    @property
    def duration(self) -> float:
        """[s] the time from start to stop."""
        return float(self.t[-1])

    def at(self, times: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at any times (K,) [s] in [0, duration]: (K, 6) each, rad and s."""
        t = as_array(times, "times", ())
        flat = np.atleast_1d(t).ravel()
        if flat.size and (flat.min() < 0.0 or flat.max() > self.duration):
            raise BadInput(f"times must be within [0, {self.duration:.6g}] s")
        return self._at(flat)

    def __len__(self) -> int:
        return len(self.t)


# ----------------------------------------------------------------------------- limits
#: Each robot's limits at full speed, (vel, acc, jerk), read on first use.
_FULL_SPEED: weakref.WeakKeyDictionary[Robot, tuple[np.ndarray, ...]] = weakref.WeakKeyDictionary()


def limits(robot: Robot, speed: float = 100.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The arm's joint velocity, acceleration and jerk limits at VAL's SPEED ``speed``.

    Args:
        robot: the robot; velocity from its URDF, acceleration and jerk from its YAML.
        speed: [percent] in (0, 100].

    Returns:
        (6,) [rad/s], (6,) [rad/s^2], (6,) [rad/s^3]; times p, p^2 and p^3 with p = speed/100.
    """
    v = as_float(speed, "speed")
    if not 0.0 < v <= 100.0:
        raise BadInput(f"speed is a percentage in (0, 100], got {speed!r}")
    p = v / 100.0
    full = _FULL_SPEED.get(robot)
    if full is None:  # read once a robot: its URDF's and YAML's limits do not change
        joints = robot.config["joints"]
        names = [f"j{i}" for i in range(1, 7)]
        vel = np.asarray(robot.model.velocityLimit[:6], dtype=float)
        acc = np.radians([float(joints[j]["accel_deg_s2"]) for j in names])
        jerk = np.radians([float(joints[j]["jerk_deg_s3"]) for j in names])
        full = _FULL_SPEED[robot] = (vel, acc, jerk)
    vel, acc, jerk = full
    return vel * p, acc * p**2, jerk * p**3


# ----------------------------------------------------------------------------- ruckig
def _ruckig() -> Any:
    try:
        import ruckig
    except ImportError as exc:  # pragma: no cover - ruckig is a core dependency
        raise BadInput("puma_head.motion needs ruckig: pip install ruckig") from exc
    return ruckig


class _Ruckigs(threading.local):
    """One thread's ruckig planner, trajectory and input, made on its first use.

    For the path parameter's profile from 0 to 1 at rest: the input is set once, but for the
    limits.
    """

    def __init__(self) -> None:
        self.made: tuple[Any, Any, Any] | None = None


_RUCKIG = _Ruckigs()


def _unit_profile(V: float, A: float, J: float) -> tuple[np.ndarray, np.ndarray]:
    """Ruckig's time-optimal profile of the path parameter s from 0 to 1, at rest at both ends.

    Under ``V``, ``A``, ``J`` [1/s, 1/s^2, 1/s^3]: ``(phase ends (8,) [s], each phase's
    start [s, ds/dt, d2s/dt2, jerk] (7, 4))``.
    """
    rk = _ruckig()
    if _RUCKIG.made is None:  # a few us each to make; setting the input was a third of a call
        inp = rk.InputParameter(1)
        inp.current_position, inp.target_position = [0.0], [1.0]
        inp.current_velocity = inp.current_acceleration = [0.0]
        inp.target_velocity = inp.target_acceleration = [0.0]
        inp.synchronization = rk.Synchronization.Phase
        _RUCKIG.made = (rk.Ruckig(1), rk.Trajectory(1), inp)
    otg, traj, inp = _RUCKIG.made
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
    result = otg.calculate(inp, traj)
    if result not in (rk.Result.Working, rk.Result.Finished):  # pragma: no cover - ruckig
        raise BadInput(f"ruckig could not time the path: {result}")
    prof = traj.profiles[0][0]  # lists of floats: summed and stacked in Python, 4x faster
    ends = np.array([0.0, *itertools.accumulate(prof.t)])
    coef = np.array([*prof.p[:7], *prof.v[:7], *prof.a[:7], *prof.j]).reshape(4, 7).T.copy()
    return ends, coef


def _evaluate(
    prof: tuple[np.ndarray, np.ndarray], t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (K,) of a piecewise-cubic profile at times (K,)."""
    ends, c = prof
    k = np.clip(np.searchsorted(ends, t, side="right") - 1, 0, 6)
    h = np.clip(t - ends[k], 0.0, None)
    p0, v0, a0, j = c[k, 0], c[k, 1], c[k, 2], c[k, 3]
    return p0 + h * (v0 + h * (a0 / 2.0 + h * j / 6.0)), v0 + h * (a0 + h * j / 2.0), a0 + h * j


def _times(duration: float, dt: float) -> np.ndarray:
    if duration / dt > MAX_SAMPLES:
        raise BadInput(
            f"the path takes {duration:.4g} s: more than {MAX_SAMPLES:,} samples at dt = {dt:g} "
            "s; take a larger dt or a higher speed"
        )
    n = math.floor(duration / dt + 1e-9)
    t = np.arange(n + 2, dtype=np.float64)  # room for the end, if it falls between samples
    t *= dt
    if duration - t[n] <= 1e-12:
        return t[: n + 1]
    t[n + 1] = duration
    return t


def _check_dt(dt: float) -> float:
    v = as_float(dt, "dt")
    if not 0.0 < v <= 1.0:
        raise BadInput(f"dt is a sample period in (0, 1] s, got {dt!r}")
    return float(v)


# ----------------------------------------------------------------------------- joint moves
def _joint_path(
    robot: Robot, q0: np.ndarray, q1: np.ndarray, speed: float, dt: float, config: str
) -> Trajectory:
    vmax, amax, jmax = limits(robot, speed)
    dt = _check_dt(dt)
    if np.abs(q1 - q0).max() <= _STILL_RAD:  # a move of nothing (rounding): no profile
        z = np.zeros((1, 6))

        def still(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            return np.tile(q0, (len(t), 1)), np.zeros((len(t), 6)), np.zeros((len(t), 6))

        return Trajectory(
            np.zeros(1), q0[None].copy(), z, z, "joint", np.zeros(1), speed, config, still
        )
    # the joint line q0 + s (q1 - q0), one ruckig profile on s under the tightest joint's
    # limits: every joint starts and stops together (ruckig's own phase synchronisation
    # falls back to time synchronisation, off the line, for some moves)
    delta = q1 - q0
    size = np.maximum(np.abs(delta), 1e-300)
    V, A, J = np.min(np.stack((vmax, amax, jmax)) / size, axis=1).tolist()
    prof = _unit_profile(V, A, J)
    knots = prof[0]

    def at(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        kernel = _kernels.joint_line()
        if kernel is not None:  # one pass, no (K, 6) temporaries: the same bits
            q, qd, qdd = np.empty((len(t), 6)), np.empty((len(t), 6)), np.empty((len(t), 6))
            tc = np.ascontiguousarray(t, dtype=np.float64)
            kernel(*prof, tc, q0, delta, q1, q, qd, qdd)
            return q, qd, qdd
        s, sd, sdd = _timing(prof, t)
        q = q0 + s[:, None] * delta
        q[s >= 1.0] = q1  # exactly at the goal
        return q, sd[:, None] * delta, sdd[:, None] * delta

    t = _times(float(knots[-1]), dt)
    q, qd, qdd = at(t)
    return Trajectory(t, q, qd, qdd, "joint", knots, float(speed), config, at)


def _config_of(robot: Robot, q: np.ndarray) -> str:
    return str(ik.config_of(q, robot))


def _joint_target(robot: Robot, q_from: np.ndarray, target: Any, config: str | None) -> np.ndarray:
    if isinstance(target, JntAng):
        q = target.radians
    elif isinstance(target, Loc) or (isinstance(target, np.ndarray) and target.shape == (4, 4)):
        q = robot.ik_or_raise(target, robot.tool, near=q_from, config=config).q
    else:
        q = as_array(target, "target", (6,))
        if q.ndim != 1:
            raise BadInput(f"target must be one set of joints (6,) [rad], got {q.shape}")
    q = np.array(q, dtype=float)
    robot.check_limits(q, np.zeros(3)) if robot.has_head else robot.check_limits(q)
    return q


def _start(robot: Robot, q_from: Any) -> np.ndarray:
    q = as_array(q_from, "q_from", (6,))
    if q.ndim != 1:
        raise BadInput(f"q_from must be one set of joints (6,) [rad], got {q.shape}")
    robot.check_limits(q, np.zeros(3)) if robot.has_head else robot.check_limits(q)
    return np.array(q, dtype=float)


def move(
    robot: Robot,
    q_from: Any,
    target: Any,
    *,
    config: str | None = None,
    speed: float = 100.0,
    dt: float = 1e-3,
) -> Trajectory:
    """VAL's MOVE: joint-interpolated, every joint starting and stopping together.

    Args:
        robot: the robot (its TOOL is in force for a Loc target).
        q_from: (6,) [rad] the joints now.
        target: a :class:`Loc` or (4, 4) [mm] TOOL in LAB (IK nearest ``q_from``), a
            :class:`JntAng` [deg], or joints (6,) [rad].
        config: for a Loc, the VAL configuration words to keep, e.g. ``"RIGHTY ABOVE"``.
        speed: VAL's SPEED [percent], (0, 100].
        dt: [s] the sample period (1 ms by default).

    Returns:
        The :class:`Trajectory`.

    Raises:
        Unreachable: a Loc with no in-limit solution (in that configuration).
        OutsideLimits: ``q_from`` or the target joints outside the limits.
        BadInput: wrong shape, NaN or inf; a speed outside (0, 100]; dt outside (0, 1] s.
    """
    q0 = _start(robot, q_from)
    q1 = _joint_target(robot, q0, target, config)
    return _joint_path(robot, q0, q1, speed, dt, _config_of(robot, q1))


def drive(
    robot: Robot,
    q_from: Any,
    joint: int,
    change_deg: float,
    *,
    speed: float = 100.0,
    dt: float = 1e-3,
) -> Trajectory:
    """VAL's DRIVE: turn one joint by ``change_deg``, the others still.

    Args:
        robot: the robot.
        q_from: (6,) [rad] the joints now.
        joint: VAL's joint number, 1 to 6.
        change_deg: [deg] the change (VAL's units).
        speed: VAL's SPEED [percent].
        dt: [s] the sample period.

    Raises:
        OutsideLimits: the joint would leave its limits.
        BadInput: a joint number outside 1..6, a change that is not finite.
    """
    if isinstance(joint, bool) or not isinstance(joint, (int, np.integer)) or not 1 <= joint <= 6:
        raise BadInput(f"joint is VAL's joint number 1 to 6, got {joint!r}")
    change = as_float(change_deg, "change_deg")
    q0 = _start(robot, q_from)
    q1 = q0.copy()
    q1[joint - 1] += math.radians(change)
    try:
        robot.check_limits(q1, np.zeros(3)) if robot.has_head else robot.check_limits(q1)
    except OutsideLimits as exc:
        lo, hi = np.degrees(robot.lower[joint - 1]), np.degrees(robot.upper[joint - 1])
        raise OutsideLimits(
            f"DRIVE {joint}, {change:g} deg: J{joint} would go to "
            f"{math.degrees(q1[joint - 1]):.3f} deg, outside [{lo:.1f}, {hi:.1f}] deg",
            exc.joints,
            joint=joint,
        ) from None
    return _joint_path(robot, q0, q1, speed, dt, _config_of(robot, q1))


# ----------------------------------------------------------------------------- straight moves
def _pose(target: Any) -> np.ndarray:
    """One TOOL pose in LAB, (4, 4) [mm], from a Loc or a rigid matrix."""
    if isinstance(target, JntAng):
        raise BadInput("a straight-line motion takes a Loc or a (4, 4) TOOL pose, not a JntAng")
    try:
        shape = np.shape(target)
    except ValueError:  # ragged
        shape = None
    if shape == (4, 4):
        T = as_array(target, "target", (4, 4))
        check_rigid(T, "target")
        return T
    if shape != (6,):
        raise BadInput(
            f"target must be one Loc (6,) [mm, deg] or a (4, 4) TOOL pose [mm], got shape {shape}"
        )
    return matrix_from_loc(as_array(target, "target", (6,)))


def moves(
    robot: Robot, q_from: Any, loc_to: Any, *, speed: float = 100.0, dt: float = 1e-3
) -> Trajectory:
    """VAL's MOVES: the TOOL on a straight line, its orientation on the slerp.

    The configuration never changes on the way (no LEFTY/RIGHTY, ABOVE/BELOW or FLIP change):
    IK follows the closed-form branch the arm starts in.

    Args:
        robot: the robot (its TOOL is the one moved in a line).
        q_from: (6,) [rad] the joints now.
        loc_to: a :class:`Loc` [mm, deg] or (4, 4) [mm], TOOL in LAB at the end.
        speed: VAL's SPEED [percent].
        dt: [s] the sample period.

    Raises:
        Unreachable: some of the line is out of reach, outside the joint limits, or needs a
            change of configuration (through a singularity). ``.fraction`` is the first part
            of the path, in [0, 1], where it fails.
        BadInput: wrong shape, NaN or inf, a speed or dt out of range.
    """
    q0 = _start(robot, q_from)
    T0 = robot.placement("tool", q0)
    T1 = _pose(loc_to)  # an error names it as VAL prints it, X Y Z O A T (loc_from_matrix)
    dt = _check_dt(dt)
    vmax, amax, jmax = limits(robot, speed)
    if float(np.abs(T0 - T1).max()) <= 1e-12:
        return _joint_path(robot, q0, q0, speed, dt, _config_of(robot, q0))
    line = Line(T0, T1)
    branch = Branch(robot, line, q0)
    # refused where the grid fails; then its own differences (0.001 apart) for the speed
    # bounds: they only start the scaling below, which then checks every sample with the
    # branch's exact derivatives
    d1, d2, m1, m2 = _grid(robot, T1, branch)
    # |q' sdd + q'' sd^2| <= |q'| A + |q''| V^2: half of each joint's acceleration to each
    V = float(min(np.min(vmax / m1), np.min(np.sqrt(0.5 * amax / m2))))
    A = float(np.min(0.5 * amax / m1))
    J = float(np.min(jmax / m1))
    config = _config_of(robot, branch.q[-1])
    # time-scale the profile (V c, A c^2, J c^3: the same path c times as fast) until the
    # tightest joint just meets its limit: first on the grid's derivatives, interpolated
    # (cheap: one pass, as the scaling is exact but for where the samples fall), then checked
    # with IK at every sample and knot. The interpolated derivatives are within a few 1e-6 of
    # the exact ones (3.4e-6 the most over the benchmark's 1000-line program): timed a little
    # slower than they allow, the exact check passes at its first try, one IK of the samples
    prof = _unit_profile(V, A, J)
    t = np.concatenate([_times(float(prof[0][-1]), dt), prof[0]])
    s, sd, sdd = _timing(prof, t)
    c = _scale_of(*_grid_ratios(branch, s, sd, sdd, d1, d2, vmax, amax))
    c *= 1.0 - _PRESCALE_MARGIN
    V, A, J = V * c, A * c * c, J * c**3
    for k in range(8):
        prof = _unit_profile(V, A, J)

        def at(t: np.ndarray, prof: Any = prof) -> Any:
            s, sd, sdd = _timing(prof, t)
            fast = branch.timed(s, sd, sdd)  # compiled, the same bits; else numpy's below
            if fast is not None:
                return fast
            q_s, d1, d2 = branch.with_derivatives(s)
            q = _within_limits(robot, T1, s, q_s)
            return q, d1 * sd[:, None], d1 * sdd[:, None] + d2 * (sd * sd)[:, None]

        knots = prof[0]
        t = _times(float(knots[-1]), dt)
        q, qd, qdd = at(np.concatenate([t, knots]))
        c = _scale(vmax, amax, qd, qdd)
        if np.all(np.abs(qd) <= vmax) and np.all(np.abs(qdd) <= amax):
            n = len(t)
            q[0] = q0
            return Trajectory(
                t, q[:n], qd[:n], qdd[:n], "straight", knots, float(speed), config, at
            )
        # a margin that grows each pass: the samples move with the duration, and a path whose
        # tightest sample was 1 - 1e-9 of its limit met a new one a hair above it, for ever
        c *= 1.0 - 1e-6 * (2**k - 1)
        V, A, J = V * c, A * c * c, J * c**3
    raise Unreachable(  # pragma: no cover - the scaling converges in one or two passes
        loc_from_matrix(T1), "cannot time the path", "its speed bounds did not converge"
    )


def _grid(
    robot: Robot, T1: np.ndarray, branch: Branch
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A straight path's grid, refused (:func:`_refuse`) or differentiated.

    ``(d1, d2, m1, m2)``: dq/ds and d2q/ds2 (n, 6) [rad] on the branch's grid and their
    columns' largest magnitudes (6,), at least 1e-12; in one compiled pass once numba is
    loaded (``_kernels.grid_checks``, the same bits).
    """
    kernel = _kernels.grid_checks()
    if kernel is not None:
        n, lo, hi = len(branch.q), robot.lower[:6], robot.upper[:6]
        d1, d2, m = np.empty((n, 6)), np.empty((n, 6)), np.empty((2, 6))
        args = (ik.LIMIT_TOL, JUMP_RAD, branch.step, d1, d2, m)
        if kernel(branch.q, branch.exists, lo, hi, *args) < 0:
            return d1, d2, m[0], m[1]
    _refuse(robot, T1, branch)  # it raises where the kernel found a point it cannot pass
    d1 = _gradient(branch.q, branch.step)
    d2 = _gradient(d1, branch.step)
    m1 = np.maximum(column_max(np.abs(d1)), 1e-12)
    return d1, d2, m1, np.maximum(column_max(np.abs(d2)), 1e-12)


def _gradient(f: np.ndarray, h: float) -> np.ndarray:
    """``np.gradient(f, h, axis=0, edge_order=2)`` of rows ``h`` apart, its bits in half the time.

    Central differences inside, second-order one-sided ones at the two ends: f (n >= 3, ...)
    in any units, the result in those units per unit of ``h``.
    """
    out = np.empty_like(f)
    out[1:-1] = (f[2:] - f[:-2]) / (2.0 * h)
    out[0] = (-1.5 / h) * f[0] + (2.0 / h) * f[1] + (-0.5 / h) * f[2]
    out[-1] = (0.5 / h) * f[-3] + (-2.0 / h) * f[-2] + (1.5 / h) * f[-1]
    return out


def _timing(
    prof: tuple[np.ndarray, np.ndarray], t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s, ds/dt, d2s/dt2 of a one-DoF profile from 0 to 1, exactly 1 and at rest at its end.

    Compiled once numba is loaded (``_kernels.profile_samples``, the same numbers to the bit).
    """
    kernel = _kernels.profile_samples()
    if kernel is not None:
        out = np.empty((3, len(t)))
        kernel(*prof, np.ascontiguousarray(t, dtype=np.float64), out)
        return out[0], out[1], out[2]
    s, sd, sdd = _evaluate(prof, t)
    end = t >= prof[0][-1]
    return np.where(end, 1.0, np.clip(s, 0.0, 1.0)), np.where(end, 0.0, sd), np.where(end, 0.0, sdd)


def _scale(vmax: np.ndarray, amax: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> float:
    """The time-scaling factor that brings the tightest velocity or acceleration to its limit."""
    return _scale_of(*_ratios(vmax, amax, qd, qdd))


def _ratios(
    vmax: np.ndarray, amax: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[float, float]:
    """The largest ``|qd| / vmax`` and ``|qdd| / amax`` [1] over samples (K, 6)."""
    return float(np.max(np.abs(qd) / vmax)), float(np.max(np.abs(qdd) / amax))


def _scale_of(ratio_v: float, ratio_a: float) -> float:
    """:func:`_scale` from the largest ``|qd| / vmax`` and ``|qdd| / amax``."""
    return min(1.0 / max(ratio_v, 1e-300), 1.0 / math.sqrt(max(ratio_a, 1e-300))) * (1.0 - 1e-9)


def _grid_ratios(
    branch: Branch,
    s: np.ndarray,
    sd: np.ndarray,
    sdd: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
) -> tuple[float, float]:
    """The largest ``|qd| / vmax`` and ``|qdd| / amax`` [1] of a straight path from its grid.

    ``s``, ``sd``, ``sdd`` (K,) [1, 1/s, 1/s^2] the path parameter at the samples, ``d1``,
    ``d2`` (grid, 6) [rad] the branch's dq/ds and d2q/ds2 on its grid, interpolated at each
    s; the limits (6,) [rad/s, rad/s^2]. Compiled once numba is loaded (the same bits).
    """
    kernel = _kernels.grid_ratios()
    if kernel is not None:
        rv, ra = kernel(s, sd, sdd, d1, d2, vmax, amax)
        return float(rv), float(ra)
    e = branch.on_grid(s, np.concatenate([d1, d2], axis=1))  # one lookup for both
    e1, e2 = e[:, :6], e[:, 6:]
    return _ratios(vmax, amax, e1 * sd[:, None], e1 * sdd[:, None] + e2 * (sd * sd)[:, None])


def _outside(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(K, 6) joints more than ``ik.LIMIT_TOL`` outside their limits."""
    lo, hi, eps = robot.lower[:6], robot.upper[:6], ik.LIMIT_TOL
    return np.asarray((q < lo - eps) | (q > hi + eps))


def _leaves_limits(T1: np.ndarray, s: float, q: np.ndarray, outside: np.ndarray) -> Unreachable:
    j = int(np.argmax(outside))
    detail = f"J{j + 1} leaves its limits {s:.4f} of the way along, at {math.degrees(q[j]):.2f} deg"
    return Unreachable(
        loc_from_matrix(T1), "outside joint limits", detail, fraction=float(s), joint=j + 1
    )


def _within_limits(robot: Robot, T1: np.ndarray, s: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Samples q (K, 6) at path parameters s, clipped onto limits they touch by rounding.

    Raises:
        Unreachable: a sample between the grid's points leaves a limit by more than that.
    """
    outside = _outside(robot, q)
    if outside.any():
        i = int(np.argmax(outside.any(axis=1)))
        raise _leaves_limits(T1, s[i], q[i], outside[i])
    return np.clip(q, robot.lower[:6], robot.upper[:6])


def _refuse(robot: Robot, T1: np.ndarray, branch: Branch) -> None:
    """Raise Unreachable at the first grid point the straight path cannot pass."""
    s, q, ok = branch.s, branch.q, branch.exists
    steps = np.abs(np.diff(q, axis=0)) > JUMP_RAD
    outside = _outside(robot, q)
    if ok.all() and not steps.any() and not outside.any():  # whole arrays first: 3x faster
        return
    jump = np.zeros(len(s), dtype=bool)
    jump[1:] = steps.any(axis=1)
    bad = ~ok | jump | outside.any(axis=1)
    i = int(np.argmax(bad))
    where = f"{s[i]:.4f} of the way along"
    if not branch.any_branch(i):
        reason, detail = "out of reach", f"the line leaves the arm's reach {where}"
    elif not ok[i] or jump[i]:
        j = int(np.argmax(np.abs(q[i] - q[i - 1]))) if i else 0
        reason = "configuration change"
        detail = (
            f"the line passes a singularity {where} (J{j + 1} would jump); MOVES keeps its "
            "configuration, so use a joint move"
        )
    else:
        raise _leaves_limits(T1, s[i], q[i], outside[i])
    raise Unreachable(loc_from_matrix(T1), reason, detail, fraction=float(s[i]))


def _along_tool_z(T: np.ndarray, dist_mm: float) -> np.ndarray:
    """T moved by -dist_mm along its own z (VAL: a positive distance backs away)."""
    d = as_float(dist_mm, "dist_mm")
    out = T.copy()
    out[:3, 3] = T[:3, 3] - d * T[:3, 2]
    return out


def appro(
    robot: Robot,
    q_from: Any,
    loc: Any,
    dist_mm: float,
    *,
    straight: bool = False,
    config: str | None = None,
    speed: float = 100.0,
    dt: float = 1e-3,
) -> Trajectory:
    """VAL's APPRO (and APPROS with ``straight=True``): to ``dist_mm`` short of ``loc``.

    The goal is ``loc`` moved ``dist_mm`` back along its own approach axis (TOOL z): a
    positive distance stops above a location whose z points down, as in VAL.

    Args:
        robot: the robot.
        q_from: (6,) [rad] the joints now.
        loc: a :class:`Loc` [mm, deg] or (4, 4) [mm] TOOL in LAB.
        dist_mm: [mm] how far short of ``loc``, along -z of ``loc``.
        straight: APPROS, the TOOL on a straight line; else joint-interpolated.
        config: for a joint move, the VAL configuration words to keep.
        speed: VAL's SPEED [percent].
        dt: [s] the sample period.
    """
    goal = _along_tool_z(_pose(loc), dist_mm)
    if straight:
        return moves(robot, q_from, goal, speed=speed, dt=dt)
    return move(robot, q_from, goal, config=config, speed=speed, dt=dt)


def depart(
    robot: Robot,
    q_from: Any,
    dist_mm: float,
    *,
    straight: bool = False,
    speed: float = 100.0,
    dt: float = 1e-3,
) -> Trajectory:
    """VAL's DEPART (and DEPARTS with ``straight=True``): back ``dist_mm`` along TOOL z.

    Args:
        robot: the robot.
        q_from: (6,) [rad] the joints now.
        dist_mm: [mm] how far; positive backs away along -z of the TOOL, as in VAL.
        straight: DEPARTS, on a straight line; else joint-interpolated (same configuration).
        speed: VAL's SPEED [percent].
        dt: [s] the sample period.
    """
    q0 = _start(robot, q_from)
    goal = _along_tool_z(robot.placement("tool", q0), dist_mm)
    if straight:
        return moves(robot, q0, goal, speed=speed, dt=dt)
    return move(robot, q0, goal, config=_config_of(robot, q0), speed=speed, dt=dt)


# ---------------------------------------------------------------------------- the remote TOOL
def remote_tool(robot: Robot, point: Any, q: Any) -> Loc:
    """A TOOL transform (relative Loc) whose origin is a LAB point and whose axes are FLANGE's.

    With it, VAL's motions about the TOOL origin turn the head about the point while the
    wrist, not the camera motors, keeps the cameras on it (TR 259 §3.2).

    Args:
        robot: the model.
        point: (3,) [mm] in LAB, e.g. a fixated point.
        q: (6,) [rad] the current arm joints.
    """
    p = as_array(point, "point", (3,))
    T_lab_t6 = robot.placement("t6", q)
    T_t6_flange = robot.relative("flange", "t6", q)
    T = T_t6_flange.copy()
    T[:3, 3] = T_lab_t6[:3, :3].T @ (p - T_lab_t6[:3, 3])
    out = loc_from_matrix(T)
    assert isinstance(out, Loc)
    return out


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    K = skew(a)
    R = np.eye(4)
    R[:3, :3] = np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)
    return R


def orbit(
    robot: Robot,
    q: Any,
    tool: Any,
    angles: Any,
    axis: Any = (0.0, 1.0, 0.0),
    *,
    config: str | None = None,
) -> tuple[list[Loc], np.ndarray]:
    """Locations and joints that turn the head about the remote TOOL origin (§3.2).

    Each step rotates TOOL about its own origin, about ``axis`` given in TOOL axes, by the
    cumulative angle; the head motors stay still. Each step's joints are the IK solution
    nearest the previous step's.

    Args:
        robot: the model.
        q: (6,) [rad] the start.
        tool: the remote TOOL (relative Loc), e.g. from :func:`remote_tool`.
        angles: (K,) [rad] rotation angles from the start.
        axis: (3,) the rotation axis in TOOL axes; with :func:`remote_tool`, (0, 1, 0) is
            FLANGE's Y (down at JntAng = 0): the head circles the point sideways.
        config: hold this VAL configuration (default: whatever is nearest).

    Returns:
        The K TOOL locations and their joints (K, 6) [rad].

    Raises:
        Unreachable: a step the arm cannot reach within its limits.
    """
    ang = as_array(angles, "angles", ())
    ax = as_array(axis, "axis", (3,))
    if ang.ndim != 1 or ax.ndim != 1 or np.linalg.norm(ax) == 0:
        raise BadInput("angles must be (K,) and axis a nonzero (3,)")
    T_start = robot.placement("t6", q) @ matrix_from_loc(tool)
    q_prev = as_array(q, "q", (6,))
    locs: list[Loc] = []
    qs = []
    for a in ang:  # a path: each step's IK starts from the previous one
        loc = loc_from_matrix(T_start @ _axis_rotation(ax, float(a)))
        assert isinstance(loc, Loc)
        sol = robot.ik_or_raise(loc, tool, near=q_prev, config=config)
        locs.append(loc)
        qs.append(sol.q)
        q_prev = sol.q
    return locs, np.array(qs).reshape(len(qs), 6)
