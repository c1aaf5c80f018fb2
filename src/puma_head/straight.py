"""The straight line of a MOVES and the closed-form IK branch followed along it.

TOOL poses on the line from T0 to T1 (position linear in the path parameter s in [0, 1],
orientation on the slerp), and the one IK branch the arm starts in, unwrapped along it with
its derivatives in s: what :func:`puma_head.motion.moves` time-scales. Lengths in mm, angles
in rad.
"""

from __future__ import annotations

import math

import numpy as np

from . import _kernels, ik
from ._checks import invert, skew
from .exceptions import BadInput, Unreachable
from .model import Robot
from .records import matrix_from_loc

__all__ = [
    "Branch",
    "Line",
]

#: Grid points along a straight path for its speed bounds (and the singularity check).
_GRID = 1001
#: Step in s for the derivatives dq/ds and d2q/ds2 of a straight path (finite differences of
#: the closed-form IK: errors ~1e-10 and ~1e-6 relative).
_H = 1e-5
_TAU = 2.0 * math.pi
_SNAPS = np.array(ik.SNAPS)  # the IK's tolerances, as the compiled line kernel takes them


def _log3(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.log3(R))


class Line:
    """TOOL poses on the line from T0 to T1: position linear in s, orientation on the slerp.

    ``T0`` and ``T1`` are (4, 4) [mm] TOOL poses; calling it at s (K,) in [0, 1] gives the
    (K, 4, 4) [mm] poses between them (:func:`~puma_head.motion.moves`' path).
    """

    def __init__(self, T0: np.ndarray, T1: np.ndarray) -> None:
        self.T0, self.T1 = T0, T1
        self.w = _log3(T0[:3, :3].T @ T1[:3, :3])  # in TOOL's axes at the start
        self.dp = T1[:3, 3] - T0[:3, 3]
        self.angle = float(np.linalg.norm(self.w))
        k = self.w / self.angle if self.angle > 0.0 else np.zeros(3)
        self.K = skew(k)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """(K, 4, 4) [mm] the TOOL poses in LAB at path parameters s (K,)."""
        T = np.zeros((len(s), 4, 4))
        T[:, :3, :] = self.poses(s, self.terms(np.eye(4), np.eye(4)))
        T[:, 3, 3] = 1.0
        return T

    def terms(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """(4, 3, 4): ``left @ T(s) @ right`` is ``A + s B + sin(s a) C + (1 - cos(s a)) D``.

        ``a`` is the line's rotation angle [rad] (Rodrigues' formula about its fixed axis k:
        R(s) = R0 (I + sin(s a) K + (1 - cos(s a)) K^2)), ``left`` and ``right`` (4, 4)
        rigid; so a batch of poses on the line is four scaled sums, no matrix products.
        """
        L, r3 = left[:3, :3], right[:3, :]  # rigid: the bottom rows are (0, 0, 0, 1)
        LR0 = L @ self.T0[:3, :3]
        out = np.zeros((4, 3, 4))
        out[0], out[2], out[3] = LR0 @ r3, (LR0 @ self.K) @ r3, (LR0 @ (self.K @ self.K)) @ r3
        out[0, :, 3] += L @ self.T0[:3, 3] + left[:3, 3]
        out[1, :, 3] = L @ self.dp
        return out

    def poses(self, s: np.ndarray, terms: np.ndarray) -> np.ndarray:
        """(K, 3, 4) ``left @ T(s) @ right`` at s (K,), from :meth:`terms`."""
        a = s * self.angle
        c = np.empty((len(s), 4))  # filled by column: np.stack(axis=1) took 4x as long
        c[:, 0], c[:, 1], c[:, 2], c[:, 3] = 1.0, s, np.sin(a), 1.0 - np.cos(a)
        return (c @ terms.reshape(4, 12)).reshape(len(s), 3, 4)


class Branch:
    """One closed-form IK branch followed along a line from ``q0``, unwrapped.

    The branch is the one ``q0`` is on at s = 0. It is followed on a grid of ``_GRID``
    points (unwrapped step by step from ``q0``), and at any other s it is the branch's value
    by whole turns nearest the grid's, so that ``at_s`` is continuous for any s in any order.

    ``robot`` is the robot (its TOOL, BASE and IK), ``line`` a :class:`Line`, ``q0`` (6,)
    [rad] the joints at its start; the angles it gives are (K, 6) [rad].
    """

    def __init__(self, robot: Robot, line: Line, q0: np.ndarray) -> None:
        self.robot, self.line = robot, line
        p = robot.ik_params
        self.args = (*p.lengths, p.sense)
        self.geo = np.array(p.lengths, dtype=np.float64)  # the compiled kernel's arguments
        self.sense = np.asarray(p.sense, dtype=np.float64)
        # T6 in the arm's base frame along the line: base_inv @ TOOL pose @ TOOL^-1
        self.terms = line.terms(robot.base_inv, invert(matrix_from_loc(robot.tool)))
        if abs(math.sin(q0[4])) < 1e3 * ik.WRIST_SINGULAR_SIN:
            raise Unreachable(
                "the straight line",
                "configuration change",
                "it starts at the wrist singularity (J5 = 0), where only J4 + J6 is set; "
                "move J5 off zero with a joint move (DRIVE 5) first",
                fraction=0.0,
            )
        self.s = np.linspace(0.0, 1.0, _GRID)
        raw, exists, _ = self._raw(self.s[:1])  # every branch at the start, to pick one
        err = np.where(exists[0], np.abs(_wrap(raw[0] - q0)).max(axis=1), np.inf)
        self.b = int(np.argmin(err))
        # q0's own pose, solved in closed form: its branch is the nearest. Near the elbow's
        # singularity the solver snaps rounding (ik.ELBOW_SNAP), and the branch it gives is
        # ~1e-6 rad off q0 (1.34e-6 seen at J3 = 90 deg + 3e-7 rad); the branches there are
        # one, so that is the branch. Far off, something else is wrong.
        if err[self.b] > 1e-4:  # pragma: no cover - a pose no branch reaches
            raise BadInput(f"no IK branch reaches q_from's pose (nearest {err[self.b]:.3g} rad)")
        qb, self.exists = self._solve(self.s)  # then that branch alone along the grid
        kernel = _kernels.unwrap()
        if kernel is not None:  # compiled, the same bits
            self.q = np.empty((len(qb), 6))
            kernel(qb, np.ascontiguousarray(q0, dtype=np.float64), self.q)
        else:
            steps = _wrap(np.diff(qb, axis=0))
            self.q = q0 + np.concatenate([np.zeros((1, 6)), np.cumsum(steps, axis=0)])

    @property
    def step(self) -> float:
        """The grid's spacing in s (1 / (grid points - 1)), for differences along it."""
        return 1.0 / (len(self.s) - 1)

    def any_branch(self, i: int) -> bool:
        """Whether any branch reaches the grid's point i (out of reach, or only elsewhere)."""
        return bool(self._raw(self.s[i : i + 1])[2][0])

    def _raw(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every branch at s: (K, 8, 6) [rad], (K, 8) existence, (K,) whether any exists."""
        fast = self._line_ik(s, -1)
        if fast is not None:
            raw, exists = fast[0].transpose(1, 0, 2), fast[1].T
        else:
            raw, exists = ik.one_branch(self.line.poses(s, self.terms), *self.args, -1)
        return raw, exists, np.asarray(exists.any(axis=1))

    def _solve(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The branch alone at s: (K, 6) [rad] raw angles and (K,) whether it exists."""
        fast = self._line_ik(s, self.b)
        if fast is not None:
            return fast[0][0], fast[1][0]
        return ik.one_branch(self.line.poses(s, self.terms), *self.args, self.b)

    def _line_ik(self, s: np.ndarray, b: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Branch b (-1: all 8) at s, compiled: (n, K, 6) [rad] and (n, K); None without numba."""
        kernel = _kernels.branch_line()
        if kernel is None:
            return None
        n = 8 if b < 0 else 1
        q, ok = np.empty((n, len(s), 6)), np.empty((n, len(s)), dtype=bool)
        sc = np.ascontiguousarray(s, dtype=np.float64)
        kernel(sc, self.terms, self.line.angle, self.geo, _SNAPS, self.sense, b, q, ok)
        return q, ok

    def at_s(self, s: np.ndarray) -> np.ndarray:
        """(K, 6) [rad] the branch at path parameters s (K,) in [0, 1]."""
        return self._unwrapped(s, self._solve(s)[0])

    def on_grid(self, s: np.ndarray, table: np.ndarray) -> np.ndarray:
        """(K, 6) ``table`` (one row per grid point) interpolated linearly at s (K,) in [0, 1]."""
        n = len(table)
        x = s * (n - 1)
        i = np.clip(x.astype(np.intp), 0, n - 2)
        f = (x - i)[:, None]
        lo = table.take(i, axis=0)  # take: 8x faster than indexing with i, the same rows
        return lo + f * (table.take(i + 1, axis=0) - lo)

    def _unwrapped(self, s: np.ndarray, raw: np.ndarray) -> np.ndarray:
        ref = self.on_grid(s, self.q)
        return ref + _wrap(raw - ref)

    def _solves(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The branch's solves for :meth:`with_derivatives`: ``(mid, off, raw)``.

        ``raw`` (3K + len(off), 6) [rad] is the branch ``_H`` before ``mid`` (K,), at it and
        after it (mid is s, where that fits in [0, 1]), then at s where rounding put mid off
        it (the indices ``off``).
        """
        lo = np.clip(s - _H, 0.0, 1.0 - 2 * _H)
        mid = lo + _H
        off = np.flatnonzero(mid != s)
        return mid, off, self._solve(np.concatenate([lo, mid, mid + _H, s[off]]))[0]

    def with_derivatives(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The branch, dq/ds and d2q/ds2 (K, 6) at s, from one solve of three poses each.

        The derivatives are differences of the branch over three points ``_H`` apart, centred
        on s where they fit in [0, 1] (one-sided at 0 and 1); where rounding puts the centre
        off s (and at the ends) s is solved too.
        """
        h = _H
        mid, off, raw = self._solves(s)
        k = len(s)
        qa, qb, qc = raw[:k], raw[k : 2 * k], raw[2 * k : 3 * k]
        qs = qb.copy()
        qs[off] = raw[3 * k :]
        ba, bc = _wrap(qa - qb), _wrap(qc - qb)
        d2 = (ba + bc) / (h * h)
        d1 = (bc - ba) / (2 * h) + (s - mid)[:, None] * d2
        return self._unwrapped(s, qs), d1, d2

    def timed(
        self, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(q, qd, qdd)`` (K, 6) [rad, rad/s, rad/s^2] at s (K,), timed by sd, sdd (K,).

        :meth:`with_derivatives` clipped into the joint limits (``motion._within_limits``)
        and times the time-scaling, its bits, with the samples' arithmetic in one compiled
        pass once numba is loaded. None without numba, or where a sample leaves a limit by
        more than ``ik.LIMIT_TOL`` (the numpy path then raises, saying where).
        """
        kernel = _kernels.branch_samples()
        if kernel is None:
            return None
        h, k = _H, len(s)
        mid, off, raw = self._solves(s)
        at_s = np.arange(k, 2 * k)
        at_s[off] = np.arange(3 * k, 3 * k + len(off))
        limits = np.zeros((3, 6))
        robot = self.robot
        limits[0], limits[1], limits[2, 0] = robot.lower[:6], robot.upper[:6], ik.LIMIT_TOL
        q, qd, qdd = np.empty((k, 6)), np.empty((k, 6)), np.empty((k, 6))
        bad = kernel(raw, s, mid, at_s, sd, sdd, self.q, limits, h, q, qd, qdd)
        return None if bad >= 0 else (q, qd, qdd)


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles [rad] less their nearest whole turns, in [-pi, pi] (9x faster than a modulo)."""
    return a - _TAU * np.rint(a * (1.0 / _TAU))
