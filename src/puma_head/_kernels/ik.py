"""The closed-form IK, compiled: a batch of poses, one pose, one branch along a path.

One pose's IK in three steps (:func:`_args`, the atan2 of them all, :func:`_angles`), so that
a batch takes its 20 atan2 four wide; the same arithmetic as ``ik.solve`` (lengths in mm,
angles in rad).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import records
from .jit import PerCall, batch, compiled, inline

__all__ = ["branch", "branch_line", "ik", "ik_one"]

prange = range  # numba's prange once compiled (jit.twins_of); range in plain Python

#: Poses per block of the batch IK: their 20 x 256 atan2 arguments and angles (120 kB) stay
#: in the core's L2 cache between the three steps.
IK_BLOCK = 256
# Cephes' atan (S. L. Moshier, atan.c): P and Q (leading 1) of z = t^2 for |t| <= 0.66, and
# the low bits of pi / 2 that double precision drops
_AT_P = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_AT_Q = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
_MOREBITS = 6.123233995736765886130e-17
_PI2, _PI4 = np.pi / 2.0, np.pi / 4.0

# the helpers the kernels inline, compiled by _prepare: module globals, not closure cells (a
# cell holding a dispatcher, whose uuid is new in every process, changed numba's cache key,
# so each process compiled ik again)
_FIT: Any = None
_ATAN2: Any = None
_ARGS: Any = None
_ANGLES: Any = None
_OAT: Any = None
_POSE: Any = None


def _prepare() -> None:
    """Compile the helpers the kernels inline, once."""
    global _FIT, _ATAN2, _ARGS, _ANGLES, _OAT, _POSE
    if _FIT is None:
        _FIT = inline(_fit)
        _ATAN2 = inline(_atan2, error_model="numpy")
        _ARGS = inline(_args, error_model="numpy")
        _ANGLES = inline(_angles, error_model="numpy")
        _OAT = records.compiled_oat()
        _POSE = inline(_branch_pose, error_model="numpy")


def _fit(v: float, low: float, high: float, eps: float, tau: float) -> tuple[float, bool]:
    # ik.solve's fit: the turn of v in [low - eps, low + 2 pi), clipped within eps
    v -= tau * np.floor((v - low + eps) * (1.0 / tau))
    if v > high:
        return high, v <= high + eps
    if v < low:
        return low, True
    return v, True


def _atan2(y: float, x: float) -> float:  # pragma: no cover - jit
    # atan2 without a branch or a libm call, so that a loop of them runs 4 wide (AVX2):
    # 2.9 ns against libm's 25 ns here, where IK's 20 a pose were 70 % of its time.
    # Cephes' atan (Moshier) on the octant: t = |y/x| or |x/y| in [0, 1], reduced by
    # pi / 4 above 0.66, its rational P(z) / Q(z) in z = t^2; then the quadrant. Within
    # 2 ulp of libm, and libm's exactly on the axes, at signed zeros and at one infinity
    # (tests/test_kernels); NaN in, NaN out. Both infinite gives NaN: IK never passes it
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    num = ax if swap else ay
    den = ay if swap else ax
    t = num / (den if den != 0.0 else 1.0)  # 0/0 (y = x = 0) is 0, not NaN
    big = t > 0.66
    tr = (t - 1.0) / (t + 1.0)
    t = tr if big else t
    z = t * t
    p = (((_AT_P[0] * z + _AT_P[1]) * z + _AT_P[2]) * z + _AT_P[3]) * z + _AT_P[4]
    qz = ((((z + _AT_Q[0]) * z + _AT_Q[1]) * z + _AT_Q[2]) * z + _AT_Q[3]) * z + _AT_Q[4]
    r = t + t * (z * p / qz)
    r = (r + 0.5 * _MOREBITS) + _PI4 if big else r
    # the quadrant, as fdlibm's atan2: pi / 2 -+ r if swapped, else pi - r for x < 0
    neg = np.copysign(1.0, x) < 0.0
    base = _PI2 if swap else (np.pi if neg else 0.0)
    low = _MOREBITS if swap else (2.0 * _MOREBITS if neg else 0.0)
    sign = (1.0 if neg else -1.0) if swap else (-1.0 if neg else 1.0)
    return np.copysign(base + (sign * r + low), y)


def _args(
    r00: float,
    r01: float,
    r02: float,
    tx: float,
    r10: float,
    r11: float,
    r12: float,
    ty: float,
    r20: float,
    r21: float,
    r22: float,
    tz: float,
    geo: np.ndarray,
    snaps: np.ndarray,
    Y: np.ndarray,
    X: np.ndarray,
    F: np.ndarray,
    a: int,
    f: int,
) -> bool:  # pragma: no cover - jit
    # ik.solve for one T6 pose [R | p], its first step: the atan2 arguments of its
    # branches into Y[a:a + 20] and X[a:a + 20] (y = 0, x = 1 where none), its flags into
    # F[f:f + 10]; True if some branch is within reach (ik.solve's ``reachable``). Out of
    # reach, nothing is written: the caller solves no further
    a2, a3, d3, d4, fl = geo[0], geo[1], geo[2], geo[3], geo[4]
    # SHOULDER_SNAP_MM, REACH_TOL_MM, ELBOW_SNAP, WRIST_SINGULAR_SIN, (LIMIT_TOL), ABOVE_TIE
    shoulder_snap, reach_tol, elbow_snap, wrist_sin, tie = (
        snaps[0],
        snaps[1],
        snaps[2],
        snaps[3],
        snaps[5],
    )
    L2 = a3 * a3 + d4 * d4
    px, py, pz = tx - fl * r02, ty - fl * r12, tz - fl * r22
    r2 = px * px + py * py
    delta, snap = r2 - d3 * d3, 2.0 * abs(d3) * shoulder_snap
    if delta < -snap:
        return False
    Xs = np.sqrt(delta) if delta > snap else 0.0
    r = np.sqrt(r2)
    # both arms (u = +-Xs) have the same rho and K, so the same reach and elbow angle
    rho = np.sqrt(Xs * Xs + pz * pz)
    K = (Xs * Xs + pz * pz + a2 * a2 - L2) / (2.0 * a2)
    if rho < 1e-12 or abs(K) > rho + reach_tol:
        return False
    for k in range(20):  # the slots that no branch writes: y = 0, x = 1
        Y[a + k], X[a + k] = 0.0, 1.0
    c = max(-1.0, min(1.0, K / rho))
    n_elbows = 2
    if c >= 1.0 - elbow_snap:
        acos_k, n_elbows, cos_k, sin_k = 0.0, 1, 1.0, 0.0
    elif c <= elbow_snap - 1.0:
        acos_k, n_elbows, cos_k, sin_k = np.pi, 1, -1.0, 0.0
    else:
        acos_k, cos_k, sin_k = np.arccos(c), c, np.sqrt((1.0 - c) * (1.0 + c))
    F[f], F[f + 1] = float(n_elbows), acos_k
    for ia in range(2):
        arm = 1.0 if ia == 0 else -1.0
        u = arm * Xs
        # cos and sin of q1 = atan2(py, px) - atan2(d3, u), of q2 = -gamma +- acos_k and
        # of beta by the angle-sum identities, from the sides they are angles of (ik.solve
        # takes the functions; the two agree to rounding, tested)
        hyp = r * np.sqrt(d3 * d3 + u * u)
        if hyp > 0.0:
            c1, s1 = (px * u + py * d3) / hyp, (py * u - px * d3) / hyp
        else:
            q1 = np.arctan2(py, px) - np.arctan2(d3, u)
            c1, s1 = np.cos(q1), np.sin(q1)
        b = a + 10 * ia
        Y[b], X[b] = s1, c1
        Y[b + 1], X[b + 1] = pz, u
        cg, sg = u / rho, pz / rho
        m00, m01, m02 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        m10, m12 = -s1 * r00 + c1 * r10, -s1 * r02 + c1 * r12
        for ie in range(n_elbows):
            elbow = 1.0 if ie == 0 else -1.0
            c2, s2 = cg * cos_k + elbow * sg * sin_k, elbow * cg * sin_k - sg * cos_k
            du, dw = u - a2 * c2, pz + a2 * s2
            by, bx = d4 * du + a3 * dw, d4 * dw - a3 * du
            e = b + 2 + 4 * ie
            Y[e], X[e] = by, bx
            below = not ((abs(u) * (-a2 * s2) - pz * (arm * a2 * c2)) > tie)
            F[f + 2 + 2 * ia + ie] = 1.0 if below else 0.0
            hb = np.sqrt(bx * bx + by * by)
            cb, sb = (bx / hb, by / hb) if hb > 0.0 else (1.0, 0.0)
            w02 = cb * m02 - sb * r22
            w12 = m12
            w22 = sb * m02 + cb * r22
            s5 = np.sqrt(w02 * w02 + w12 * w12)
            if s5 < wrist_sin:
                w00, w10 = cb * m00 - sb * r20, m10
                if w22 > 0:
                    F[f + 6 + 2 * ia + ie] = 1.0
                    Y[e + 3], X[e + 3] = w10, w00
                else:
                    F[f + 6 + 2 * ia + ie] = 2.0
                    Y[e + 3], X[e + 3] = -w10, -w00
            else:
                w20, w21 = sb * m00 + cb * r20, sb * m01 + cb * r21
                F[f + 6 + 2 * ia + ie] = 0.0
                Y[e + 1], X[e + 1] = w12, w02
                Y[e + 2], X[e + 2] = s5, w22
                Y[e + 3], X[e + 3] = w21, -w20
    return True


def _angles(
    A: np.ndarray,
    a: int,
    F: np.ndarray,
    f: int,
    sense: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    span6: bool,
    q4_ref: float,
    eps: float,
    q: np.ndarray,
    valid: np.ndarray,
    config: np.ndarray,
    i: int,
) -> None:  # pragma: no cover - jit
    # the last step: the atan2 A[a:a + 20] of _args, fitted to the limits, into row i's
    # fixed slots of q (N, K, 6), valid (N, K) and config (N, K), which the caller has
    # cleared (ik.solve_batch's layout), for a pose that _args found within reach; q4_ref
    # is J4 at a singular wrist
    tau = 2.0 * np.pi
    rep = 2 if span6 else 1
    n_elbows, acos_k = int(F[f]), F[f + 1]
    for ia in range(2):
        b = a + 10 * ia
        j1, ok1 = _FIT(A[b] * sense[0], low[0], high[0], eps, tau)
        if not ok1:
            continue
        gamma = A[b + 1]
        for ie in range(n_elbows):
            elbow = 1.0 if ie == 0 else -1.0
            q2 = -gamma + elbow * acos_k
            e = b + 2 + 4 * ie
            j2, ok2 = _FIT(q2 * sense[1], low[1], high[1], eps, tau)
            j3, ok3 = _FIT((A[e] - q2) * sense[2], low[2], high[2], eps, tau)
            if not (ok2 and ok3):
                continue
            below = F[f + 2 + 2 * ia + ie] != 0.0
            case = F[f + 6 + 2 * ia + ie]
            n_wrists = 2
            if case == 0.0:
                q4, q5, q6 = A[e + 1], A[e + 2], A[e + 3]
            elif case == 1.0:
                n_wrists = 1
                q4, q5, q6 = q4_ref, 0.0, A[e + 3] - q4_ref
            else:
                n_wrists = 1
                q4, q5, q6 = q4_ref, np.pi, q4_ref - A[e + 3]
            for iw in range(n_wrists):
                if iw == 1:  # the flipped wrist: (q4 + pi, -q5, q6 + pi)
                    q4, q5, q6 = q4 + np.pi, -q5, q6 + np.pi
                j5, ok5 = _FIT(q5 * sense[4], low[4], high[4], eps, tau)
                j4, ok4 = _FIT(q4 * sense[3], low[3], high[3], eps, tau)
                j6, ok6 = _FIT(q6 * sense[5], low[5], high[5], eps, tau)
                if not (ok4 and ok5 and ok6):
                    continue
                slot = (4 * ia + 2 * ie + iw) * rep
                code = (1 if ia == 1 else 0) + (2 if below else 0) + (4 if j5 < 0 else 0)
                q[i, slot, 0], q[i, slot, 1], q[i, slot, 2] = j1, j2, j3
                q[i, slot, 3], q[i, slot, 4], q[i, slot, 5] = j4, j5, j6
                valid[i, slot] = True
                config[i, slot] = code
                if span6 and j6 + tau <= high[5] + eps:
                    q[i, slot + 1, 0], q[i, slot + 1, 1], q[i, slot + 1, 2] = j1, j2, j3
                    q[i, slot + 1, 3], q[i, slot + 1, 4] = j4, j5
                    q[i, slot + 1, 5] = min(j6 + tau, high[5])
                    valid[i, slot + 1] = True
                    config[i, slot + 1] = code


@batch("ik", "numpy", prepare=_prepare)
def ik_kernel(
    T: np.ndarray,
    geo: np.ndarray,
    snaps: np.ndarray,
    sense: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    span6: bool,
    q: np.ndarray,
    valid: np.ndarray,
    config: np.ndarray,
    rigid: np.ndarray,
) -> None:  # pragma: no cover - jit
    # ik.solve pose by pose, into fixed slots (ik.solve_batch's layout); and each pose's
    # rigidity errors (bottom row, max |R^T R - I|, |det R - 1|) for the caller to check.
    # In blocks of IK_BLOCK poses: the atan2 of a block's poses within reach are one
    # loop, 4 wide; a pose out of reach costs its checks and its NaN
    n = T.shape[0]
    for blk in prange((n + IK_BLOCK - 1) // IK_BLOCK):
        i0 = blk * IK_BLOCK
        m = min(IK_BLOCK, n - i0)
        Y, X = np.empty(20 * m), np.empty(20 * m)
        F = np.empty(10 * m)
        rows = np.empty(m, dtype=np.int64)  # the block's poses within reach, packed
        k_in = 0
        for i in range(i0, i0 + m):
            for k in range(q.shape[1]):
                valid[i, k] = False
                config[i, k] = 0
            r00, r01, r02, tx = T[i, 0, 0], T[i, 0, 1], T[i, 0, 2], T[i, 0, 3]
            r10, r11, r12, ty = T[i, 1, 0], T[i, 1, 1], T[i, 1, 2], T[i, 1, 3]
            r20, r21, r22, tz = T[i, 2, 0], T[i, 2, 1], T[i, 2, 2], T[i, 2, 3]
            row = max(abs(T[i, 3, 0]), abs(T[i, 3, 1]), abs(T[i, 3, 2]), abs(T[i, 3, 3] - 1.0))
            orth = 0.0
            for c in range(3):
                for d in range(c, 3):
                    dot = T[i, 0, c] * T[i, 0, d] + T[i, 1, c] * T[i, 1, d]
                    dot += T[i, 2, c] * T[i, 2, d]
                    orth = max(orth, abs(dot - (1.0 if c == d else 0.0)))
            det = (
                r00 * (r11 * r22 - r12 * r21)
                - r01 * (r10 * r22 - r12 * r20)
                + r02 * (r10 * r21 - r11 * r20)
            )
            rigid[i, 0], rigid[i, 1], rigid[i, 2] = row, orth, abs(det - 1.0)
            if _ARGS(
                r00, r01, r02, tx, r10, r11, r12, ty, r20, r21, r22, tz,
                geo, snaps, Y, X, F, 20 * k_in, 10 * k_in,
            ):  # fmt: skip
                rows[k_in] = i
                k_in += 1
        A = np.empty(20 * k_in)
        for j in range(20 * k_in):  # the atan2 of the poses within reach, 4 wide
            A[j] = _ATAN2(Y[j], X[j])
        for r in range(k_in):
            _ANGLES(
                A, 20 * r, F, 10 * r, sense, low, high, span6, 0.0,
                snaps[4], q, valid, config, rows[r],
            )  # fmt: skip
        for i in range(i0, i0 + m):
            for k in range(q.shape[1]):  # NaN where no solution: each slot written once
                if not valid[i, k]:
                    for j in range(6):
                        q[i, k, j] = np.nan


def ik_one_kernel(
    pose: np.ndarray, params: np.ndarray, q4_ref: float, q: np.ndarray, config: np.ndarray
) -> int:  # pragma: no cover - jit
    for v in pose:
        if not np.isfinite(v):
            return -2
    if pose.shape[0] == 6:  # a Loc: the records' rotation (records.oat_rows)
        d2r = np.pi / 180.0
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _OAT(
            np.sin(pose[3] * d2r), np.cos(pose[3] * d2r), np.sin(pose[4] * d2r),
            np.cos(pose[4] * d2r), np.sin(pose[5] * d2r), np.cos(pose[5] * d2r),
        )  # fmt: skip
        tx, ty, tz = pose[0], pose[1], pose[2]
    else:
        r00, r01, r02, tx = pose[0], pose[1], pose[2], pose[3]
        r10, r11, r12, ty = pose[4], pose[5], pose[6], pose[7]
        r20, r21, r22, tz = pose[8], pose[9], pose[10], pose[11]
    k = q.shape[0]
    qs = np.empty((1, k, 6))
    valid = np.zeros((1, k), dtype=np.bool_)
    codes = np.zeros((1, k), dtype=np.uint8)
    Y, X, A, F = np.empty(20), np.empty(20), np.empty(20), np.empty(10)
    reach = _ARGS(
        r00, r01, r02, tx, r10, r11, r12, ty, r20, r21, r22, tz,
        params[0:5], params[5:11], Y, X, F, 0, 0,
    )  # fmt: skip
    if not reach:
        return -1
    for j in range(20):
        A[j] = _ATAN2(Y[j], X[j])
    _ANGLES(
        A, 0, F, 0, params[11:17], params[17:23], params[23:29], params[29] != 0.0,
        q4_ref, params[9], qs, valid, codes, 0,
    )  # fmt: skip
    n = 0
    for s in range(k):
        if valid[0, s]:
            for j in range(6):
                q[n, j] = qs[0, s, j]
            config[n] = codes[0, s]
            n += 1
    return n


#: The compiled one-pose IK, once numba is imported in this process; else None.
#:
#: ``kernel(pose, params, q4_ref, q, config) -> n``: ``pose`` is a (6,) Loc [mm, deg] or
#: the (12,) rows of T6's [R | p] [mm]; ``params`` (30,) are the geometry (5), ``ik``'s
#: tolerances (6), the senses, lower and upper limits (6 each) and whether J6 spans a turn;
#: ``q4_ref`` [rad] is J4 at the wrist singularity. The ``n`` in-limit solutions go to the
#: first rows of ``q`` (16, 6) [rad] and ``config`` (16,) uint8, in ``ik.solve``'s order.
#: ``n`` is -1 if no branch is within reach and -2 if ``pose`` is not finite: then the
#: caller's Python path says why.
#:
#: As :func:`friction`, it never imports numba itself (1-2 s, for a saving of 15 us a call).
#:
ik_one = PerCall(
    ik_one_kernel, _prepare,
    example=lambda: (np.zeros(6), np.zeros(30), 0.0, np.empty((16, 6)), np.empty(16, np.uint8)),
    error_model="numpy",
)  # fmt: skip


def _branch_pose(
    r00: float, r01: float, r02: float, tx: float,
    r10: float, r11: float, r12: float, ty: float,
    r20: float, r21: float, r22: float, tz: float,
    geo: np.ndarray, snaps: np.ndarray, sense: np.ndarray, b: int, q: np.ndarray,
) -> bool:  # fmt: skip  # pragma: no cover - jit
    """Branch ``b`` of one T6 pose (its rows' 12 numbers) into ``q`` (6,); whether it exists."""
    a2, a3, d3, d4, fl = geo[0], geo[1], geo[2], geo[3], geo[4]
    shoulder_snap, reach_tol, elbow_snap, wrist_sin = snaps[0], snaps[1], snaps[2], snaps[3]
    ia, ie, iw = b // 4, (b // 2) % 2, b % 2
    arm = 1.0 if ia == 0 else -1.0
    elbow = 1.0 if ie == 0 else -1.0
    L2 = a3 * a3 + d4 * d4
    snap = 2.0 * abs(d3) * shoulder_snap
    px, py, pz = tx - fl * r02, ty - fl * r12, tz - fl * r22
    delta = px * px + py * py - d3 * d3
    inside = delta < -snap
    X = np.sqrt(max(delta, 0.0)) if delta > snap else 0.0
    base = _ATAN2(py, px)
    u = arm * X
    rho = np.sqrt(u * u + pz * pz)  # not libm's hypot: 20 ns a call, the same to an ulp
    K = (u * u + pz * pz + a2 * a2 - L2) / (2.0 * a2)
    ok = (not inside) and rho >= 1e-12 and abs(K) <= rho + reach_tol
    q1 = base - _ATAN2(d3, u)
    gamma = _ATAN2(pz, u)
    c = min(max(K / (rho if rho > 0.0 else 1.0), -1.0), 1.0)
    stretched, folded = c >= 1.0 - elbow_snap, c <= elbow_snap - 1.0
    acos_k = 0.0 if stretched else (np.pi if folded else np.arccos(c))
    # the cosines and sines of q1, q2 and beta from the sides their atan2 took, not from
    # libm's cos and sin of the angles (the same to rounding; 40 % of a pose's time)
    r, rho1 = np.sqrt(px * px + py * py), np.sqrt(d3 * d3 + u * u)
    if r * rho1 > 0.0:  # q1 = atan2(py, px) - atan2(d3, u)
        c1, s1 = (px * u + py * d3) / (r * rho1), (py * u - px * d3) / (r * rho1)
    else:
        c1, s1 = np.cos(q1), np.sin(q1)
    m00, m01, m02 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
    m10, m12 = -s1 * r00 + c1 * r10, -s1 * r02 + c1 * r12
    q2 = -gamma + elbow * acos_k
    if rho > 0.0:  # q2 = -atan2(pz, u) + elbow acos(c)
        ca = 1.0 if stretched else (-1.0 if folded else c)
        sa = 0.0 if stretched or folded else elbow * np.sqrt((1.0 - c) * (1.0 + c))
        c2, s2 = (u * ca + pz * sa) / rho, (u * sa - pz * ca) / rho
    else:
        c2, s2 = np.cos(q2), np.sin(q2)
    du, dw = u - a2 * c2, pz + a2 * s2
    yb, xb = d4 * du + a3 * dw, d4 * dw - a3 * du
    beta = _ATAN2(yb, xb)
    hb = np.sqrt(xb * xb + yb * yb)
    if hb > 0.0:
        cb, sb = xb / hb, yb / hb
    else:
        cb, sb = np.cos(beta), np.sin(beta)
    w02, w12, w22 = cb * m02 - sb * r22, m12, sb * m02 + cb * r22
    s5 = np.sqrt(w02 * w02 + w12 * w12)
    singular = s5 < wrist_sin
    w00, w10 = cb * m00 - sb * r20, m10
    w20, w21 = sb * m00 + cb * r20, sb * m01 + cb * r21
    if singular:
        q4 = 0.0
        q5 = 0.0 if w22 > 0 else np.pi
        q6 = _ATAN2(w10, w00) if w22 > 0 else -_ATAN2(-w10, -w00)
    else:
        q4, q5, q6 = _ATAN2(w12, w02), _ATAN2(s5, w22), _ATAN2(w21, -w20)
    good = ok if ie == 0 else ok and not (stretched or folded)
    if iw == 1:  # the flipped wrist: (q4 + pi, -q5, q6 + pi)
        q4, q5, q6 = q4 + np.pi, -q5, q6 + np.pi
        good = good and not singular
    q[0], q[1], q[2] = q1 * sense[0], q2 * sense[1], (beta - q2) * sense[2]
    q[3], q[4], q[5] = q4 * sense[3], q5 * sense[4], q6 * sense[5]
    return good


def branch_kernel(
    T: np.ndarray,
    geo: np.ndarray,
    snaps: np.ndarray,
    sense: np.ndarray,
    b: int,
    q: np.ndarray,
    exists: np.ndarray,
) -> None:  # pragma: no cover - jit
    for i in range(T.shape[0]):
        exists[i] = _POSE(
            T[i, 0, 0], T[i, 0, 1], T[i, 0, 2], T[i, 0, 3],
            T[i, 1, 0], T[i, 1, 1], T[i, 1, 2], T[i, 1, 3],
            T[i, 2, 0], T[i, 2, 1], T[i, 2, 2], T[i, 2, 3],
            geo, snaps, sense, b, q[i],
        )  # fmt: skip
    return None


#: The compiled ``ik.branches(..., only=b)`` for one branch, once numba is imported; else None.
#:
#: ``kernel(T, geo, snaps, sense, b, q, exists)``: ``T`` (N, 3 or 4, 4) T6 in the arm's base
#: frame [mm], ``geo`` (5,) the lengths [mm] of ``ik.branches``, ``snaps`` (6,) ``ik``'s
#: tolerances, ``sense`` (6,); branch ``b`` (0..7) of every pose into ``q`` (N, 6) [rad] and
#: ``exists`` (N,). The arithmetic is ``ik.branches``' (the same to rounding:
#: tests/test_kernels.py), for a straight path's IK at every sample (a few thousand poses,
#: serial: 0.13 us a pose against numpy's 0.93; the sides' cosines and sines, and square
#: roots for libm's hypot, took it from 0.22). As :func:`ik_one`, it never imports numba.
#:
branch = PerCall(
    branch_kernel, _prepare,
    example=lambda: (
        np.zeros((1, 3, 4)), np.ones(5), np.zeros(6), np.ones(6), 0, np.empty((1, 6)),
        np.empty(1, dtype=np.bool_),
    ),
    error_model="numpy",
)  # fmt: skip


def branch_line_kernel(
    s: np.ndarray,
    terms: np.ndarray,
    angle: float,
    geo: np.ndarray,
    snaps: np.ndarray,
    sense: np.ndarray,
    b: int,
    q: np.ndarray,
    exists: np.ndarray,
) -> None:  # pragma: no cover - jit
    first, count = (0, 8) if b < 0 else (b, 1)
    T = np.empty(12)
    for i in range(s.shape[0]):
        si = s[i]
        c2, c3 = np.sin(si * angle), 1.0 - np.cos(si * angle)
        for e in range(12):  # A + s B + sin(s a) C + (1 - cos(s a)) D, as Line.poses sums it
            r, k = e // 4, e % 4
            T[e] = terms[0, r, k] + si * terms[1, r, k] + c2 * terms[2, r, k] + c3 * terms[3, r, k]
        for m in range(count):
            exists[m, i] = _POSE(
                T[0], T[1], T[2], T[3], T[4], T[5], T[6], T[7], T[8], T[9], T[10], T[11],
                geo, snaps, sense, first + m, q[m, i],
            )  # fmt: skip
    return None


#: The compiled IK of a straight line's poses, once numba is imported; else None.
#:
#: ``kernel(s, terms, angle, geo, snaps, sense, b, q, exists)``: the poses
#: ``straight.Line.poses(s, terms)`` gives at the path parameters ``s`` (K,) from ``terms``
#: (4, 3, 4) [mm] and the line's ``angle`` [rad], each made and solved in one pass (no (K, 3, 4)
#: array), branch ``b`` (0..7) into ``q`` (1, K, 6) [rad] and ``exists`` (1, K), or every
#: branch (``b = -1``) into (8, K, 6) and (8, K); the arithmetic of :data:`branch`.
#:
branch_line = PerCall(
    branch_line_kernel, _prepare,
    example=lambda: (
        np.zeros(1), np.zeros((4, 3, 4)), 0.0, np.ones(5), np.zeros(6), np.ones(6), 0,
        np.empty((1, 1, 6)), np.empty((1, 1), dtype=np.bool_),
    ),
    error_model="numpy",
)  # fmt: skip


def ik(
    T: np.ndarray,
    geo: tuple[float, ...],
    snaps: tuple[float, ...],
    sense: Any,
    low: Any,
    high: Any,
    span6: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(N, 4, 4) T6 poses -> (q (N, K, 6), valid, config, rigidity errors (N, 3)), compiled.

    The compiled ``ik.solve_batch``, which also measures each pose's rigidity (bottom row,
    max |R^T R - I|, |det R - 1|) in the same pass, for ``check_rigid``'s verdict.
    """
    n, k = T.shape[0], 16 if span6 else 8
    q = np.empty((n, k, 6))
    valid = np.empty((n, k), dtype=np.bool_)
    config = np.empty((n, k), dtype=np.uint8)
    rigid = np.empty((n, 3))
    compiled("ik", n)(
        np.ascontiguousarray(T),
        np.asarray(geo, dtype=np.float64),
        np.asarray(snaps, dtype=np.float64),
        np.asarray(sense, dtype=np.float64),
        np.asarray(low, dtype=np.float64),
        np.asarray(high, dtype=np.float64),
        span6,
        q,
        valid,
        config,
        rigid,
    )
    return q, valid, config, rigid
