"""The closed form's eight branches, element-wise over a batch of poses, and its tolerances.

The same arithmetic as :func:`puma_head.ik.solve`, in numpy (or the compiled kernel once numba
is loaded): a straight path follows one branch (:func:`one_branch`), and
:func:`puma_head.ik.solve_batch` fits every branch to the limits. Lengths in mm, angles in rad.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from . import _kernels
from ._checks import blocks

__all__ = [
    "ABOVE_TIE_MM2",
    "ELBOW_SNAP",
    "LIMIT_TOL",
    "REACH_TOL_MM",
    "SHOULDER_SNAP_MM",
    "WRIST_SINGULAR_SIN",
    "branches",
    "one_branch",
]

#: Below this |sin J5| the wrist is singular: only J4 + J6 (or J4 - J6) is determined.
WRIST_SINGULAR_SIN = 1e-9
#: [rad] A joint this far past a limit is taken to be at it, and the returned angle is clipped
#: into the limits. Away from the singularities below the solver is accurate to ~1e-14 rad, so
#: 1e-9 rad is rounding with a wide margin, and far below anything VAL can command (its
#: encoders resolve ~1e-4 rad).
LIMIT_TOL = 1e-9
#: [mm] A wrist centre this close to the shoulder-offset circle (|p_xy| = d3, the shoulder
#: singularity) is taken to be on it. There the arm's reach u = sqrt(|p_xy|^2 - d3^2) turns
#: rounding of ~1e-12 mm into ~1e-5 mm (and J1 into ~1e-8 rad), so it is set to 0 exactly; the
#: pose then moves by at most this much.
SHOULDER_SNAP_MM = 1e-11
#: [mm] A wrist centre this little beyond the arm's reach (or inside its least reach) is taken
#: to be on the boundary: rounding, not a pose. Absolute, since the folded 560 reaches down to
#: 1.7 mm from the shoulder, where a relative test would turn rounding into "out of reach".
REACH_TOL_MM = 1e-9
#: |cos| of the shoulder-elbow-wrist angle this close to 1 is the stretched (or folded) elbow
#: singularity: acos would turn rounding into ~1e-8 rad, so the angle is set to 0 (or pi).
#: The pose then moves by ~1e-12 mm.
ELBOW_SNAP = 1e-14
#: [mm^2] The elbow this close to the shoulder-wrist line (a cross product of the upper arm and
#: the wrist centre, ~1e-9 rad of elbow) is on it, and called BELOW. A tie that is decided by
#: rounding would make ``solve`` and ``solve_batch`` (libm's and numpy's sin differ in the last
#: bit) name the same solution differently.
ABOVE_TIE_MM2 = 1e-6
_PI = math.pi
#: The tolerances above, in the order the compiled solver takes them.
SNAPS = (SHOULDER_SNAP_MM, REACH_TOL_MM, ELBOW_SNAP, WRIST_SINGULAR_SIN, LIMIT_TOL, ABOVE_TIE_MM2)
_SNAPS_ARRAY = np.array(SNAPS)


def branches(
    T: np.ndarray,
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    flange: float,
    sense: Sequence[float] = (1.0,) * 6,
    only: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The eight geometric solutions of each T6 pose, before any limit or turn is applied.

    The same arithmetic as :func:`~puma_head.ik.solve`, element-wise over the batch: branch
    ``b = 4 * (RIGHTY) + 2 * (elbow down) + (flipped wrist)``, in ``solve``'s order. At the
    wrist singularity J4 = 0 and only the first wrist exists; at the stretched or folded elbow
    only the first elbow.

    Args:
        T: (N, 3 or 4, 4) T6 in the arm's base frame [mm].
        a2: shoulder to elbow [mm].
        a3: the forearm offset [mm].
        d3: the shoulder offset [mm].
        d4: elbow to wrist centre [mm].
        flange: wrist centre to T6 [mm].
        sense: each joint's sign.
        only: solve this branch (and its wrist twin) alone, four times less work; the others
            do not exist and their angles are left unset (a straight path follows one branch).

    Returns:
        ``(q, exists, below)``: (N, 8, 6) [rad] in each joint's own sense, not yet shifted by
        turns (each angle in about [-2 pi, 2 pi]); (N, 8) whether the branch exists; (N, 8)
        VAL's BELOW.
    """
    n = T.shape[0]
    r00, r01, r02, tx = T[:, 0, 0], T[:, 0, 1], T[:, 0, 2], T[:, 0, 3]
    r10, r11, r12, ty = T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3]
    r20, r21, r22, tz = T[:, 2, 0], T[:, 2, 1], T[:, 2, 2], T[:, 2, 3]
    px, py, pz = tx - flange * r02, ty - flange * r12, tz - flange * r22
    r2 = px * px + py * py
    delta, snap = r2 - d3 * d3, 2.0 * abs(d3) * SHOULDER_SNAP_MM
    inside = delta < -snap
    X = np.where(delta > snap, np.sqrt(np.maximum(delta, 0.0)), 0.0)
    L2 = a3 * a3 + d4 * d4
    base = np.arctan2(py, px)
    q = np.empty((n, 8, 6))
    exists = np.zeros((n, 8), dtype=bool)
    below = np.zeros((n, 8), dtype=bool)
    sn = np.asarray(sense, dtype=np.float64)
    for ia, arm in enumerate((1.0, -1.0)):
        if only is not None and only // 4 != ia:
            continue
        u = arm * X
        rho = np.hypot(u, pz)
        K = (u * u + pz * pz + a2 * a2 - L2) / (2.0 * a2)
        ok = ~inside & (rho >= 1e-12) & (np.abs(K) <= rho + REACH_TOL_MM)
        q1 = base - np.arctan2(d3, u)
        gamma = np.arctan2(pz, u)
        c = np.clip(K / np.where(rho > 0.0, rho, 1.0), -1.0, 1.0)
        stretched, folded = c >= 1.0 - ELBOW_SNAP, c <= ELBOW_SNAP - 1.0
        acos_k = np.where(stretched, 0.0, np.where(folded, _PI, np.arccos(c)))
        two_elbows = ~(stretched | folded)
        c1, s1 = np.cos(q1), np.sin(q1)
        m00, m01, m02 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        m10, m12 = -s1 * r00 + c1 * r10, -s1 * r02 + c1 * r12
        for ie, elbow in enumerate((1.0, -1.0)):
            if only is not None and (only // 2) % 2 != ie:
                continue
            q2 = -gamma + elbow * acos_k
            c2, s2 = np.cos(q2), np.sin(q2)
            du, dw = u - a2 * c2, pz + a2 * s2
            beta = np.arctan2(d4 * du + a3 * dw, d4 * dw - a3 * du)
            is_below = ~((np.abs(u) * (-a2 * s2) - pz * (arm * a2 * c2)) > ABOVE_TIE_MM2)
            cb, sb = np.cos(beta), np.sin(beta)
            w02 = cb * m02 - sb * r22
            w12 = m12
            w22 = sb * m02 + cb * r22
            s5 = np.hypot(w02, w12)
            singular = s5 < WRIST_SINGULAR_SIN
            w00, w10 = cb * m00 - sb * r20, m10
            w20, w21 = sb * m00 + cb * r20, sb * m01 + cb * r21
            q4 = np.where(singular, 0.0, np.arctan2(w12, w02))
            q5 = np.where(singular, np.where(w22 > 0, 0.0, _PI), np.arctan2(s5, w22))
            q6 = np.where(
                singular,
                np.where(w22 > 0, np.arctan2(w10, w00), -np.arctan2(-w10, -w00)),
                np.arctan2(w21, -w20),
            )
            branch_ok = ok if ie == 0 else ok & two_elbows
            for iw in range(2):
                b = 4 * ia + 2 * ie + iw
                qb = q[:, b]
                qb[:, 0], qb[:, 1], qb[:, 2] = q1, q2, beta - q2
                if iw == 0:
                    qb[:, 3], qb[:, 4], qb[:, 5] = q4, q5, q6
                    exists[:, b] = branch_ok
                else:  # the flipped wrist: (q4 + pi, -q5, q6 + pi)
                    qb[:, 3], qb[:, 4], qb[:, 5] = q4 + _PI, -q5, q6 + _PI
                    exists[:, b] = branch_ok & ~singular
                qb *= sn
                below[:, b] = is_below
    return q, exists, below


def one_branch(
    T: np.ndarray,
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    flange: float,
    sense: Sequence[float],
    b: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Branch ``b`` (0..7) of :func:`branches` alone: its (N, 6) [rad] angles and (N,) existence.

    ``b = -1`` gives every branch, as :func:`branches` does: (N, 8, 6) and (N, 8).

    The same numbers as ``branches(T, ..., only=b)[0][:, b]`` and ``[1][:, b]`` (to rounding),
    from the compiled kernel once numba is loaded in the process (``_kernels.branch``),
    else from numpy in cache-sized blocks. ``T`` (N, 3 or 4, 4) [mm] T6 in the arm's base frame;
    the lengths [mm] and ``sense`` as :func:`branches` takes them.
    """
    n = T.shape[0]
    kernel = _kernels.branch()
    if b == -1 and kernel is None:  # every branch, (N, 8, 6) and (N, 8): a path's start
        raw, ok, _ = branches(T, a2, a3, d3, d4, flange, sense)
        return raw, ok
    if kernel is not None:
        Tc = np.ascontiguousarray(T, dtype=np.float64)
        geo = np.array([a2, a3, d3, d4, flange], dtype=np.float64)
        sn = np.asarray(sense, dtype=np.float64)
        each = range(8) if b == -1 else (int(b),)
        qk = np.empty((len(each), n, 6))
        ok_k = np.empty((len(each), n), dtype=bool)
        for k, bk in enumerate(each):
            kernel(Tc, geo, _SNAPS_ARRAY, sn, bk, qk[k], ok_k[k])
        if b == -1:
            return qk.transpose(1, 0, 2), ok_k.T
        return qk[0], ok_k[0]
    q = np.empty((n, 6))
    exists = np.empty(n, dtype=bool)
    for blk in blocks(n):  # a long path's 200 000 poses took 0.85 s whole, 0.56 s in blocks
        raw, ok, _ = branches(T[blk], a2, a3, d3, d4, flange, sense, only=b)
        q[blk], exists[blk] = raw[:, b], ok[:, b]
    return q, exists
