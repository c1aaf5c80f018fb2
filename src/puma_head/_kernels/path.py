"""A path's checks and samples, compiled: conservative advancement and a profile's samples.

The advancement's distances can come from coal's queries (the caller's) or from capsules that
hold the collision shapes (:data:`capsule_bounds`): a lower bound of each checked pair's
distance from the chain's placements, with no query.

Joints in rad, times in s, distances in m (the collision geometry's units). Each kernel but the
capsules' is the mirror of a numpy path beside its caller (``collision``, ``motion``), which
tests/test_kernels.py holds it to; the capsules' bounds are held to coal's own capsules and to
the shapes' distances (tests/test_collision.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .jit import PerCall, inline

# a profile at rest from 0 to 1 in 7 phases of 0.1 s, for the kernels' example calls
_ENDS = np.linspace(0.0, 0.7, 8)
_COEF = np.zeros((7, 4))

__all__ = [
    "CAPSULE_SLACK_M",
    "branch_samples",
    "capsule_advance",
    "capsule_bounds",
    "first_unproved",
    "grid_checks",
    "grid_ratios",
    "joint_line",
    "path_travel",
    "profile_samples",
    "unwrap",
]


def travel_kernel(X: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - jit
    M, n = X.shape
    for j in range(n):
        out[0, j] = 0.0
    for i in range(1, M):
        for j in range(n):
            out[i, j] = out[i - 1, j] + abs(X[i, j] - X[i - 1, j])


#: The compiled travel of a path, once numba is imported in this process; else None.
#:
#: ``kernel(X, out)``: ``X`` (M, n) [rad] a path's samples; ``out`` (M, n) gets each joint's
#: travel from sample 0, summed sample to sample (``collision.path_travel`` is its mirror).
path_travel = PerCall(
    travel_kernel,
    example=lambda: (np.zeros((2, 9)), np.empty((2, 9))),
)


def first_unproved_kernel(
    travel: np.ndarray, W: np.ndarray, dist: np.ndarray, margin: float, k: int
) -> int:  # pragma: no cover - jit
    M, n = travel.shape
    pairs = W.shape[0]
    room = np.empty(pairs)
    for p in range(pairs):
        acc = 0.0
        for j in range(n):
            acc += W[p, j] * travel[k, j]
        room[p] = acc + (dist[p] - margin)
    lo, hi = k + 1, M
    while lo < hi:
        mid = (lo + hi) // 2
        free = True
        for p in range(pairs):
            acc = 0.0
            for j in range(n):
                acc += W[p, j] * travel[mid, j]
            if not acc < room[p]:
                free = False
                break
        if free:
            lo = mid + 1
        else:
            hi = mid
    return lo


#: The compiled bisection of conservative advancement, once numba is imported; else None.
#:
#: ``kernel(travel, W, dist, margin, k) -> j``: ``travel`` (M, n) [rad] from
#: :data:`path_travel`, ``W`` (pairs, n) [m/rad] the pair weights, ``dist`` (pairs,) [m] the pairs'
#: distances at sample ``k``, ``margin`` [m]. ``j`` is the first sample after ``k`` that the
#: query at ``k`` does not prove free (``M`` if it proves them all), where some pair's
#: ``W @ (travel[j] - travel[k])`` reaches its ``dist - margin`` (``collision.first_unproved``
#: is its mirror). A call costs about a microsecond, against ~30 for numpy's bisection.
first_unproved = PerCall(
    first_unproved_kernel,
    example=lambda: (np.zeros((2, 6)), np.ones((3, 6)), np.ones(3), 1e-4, 0),
)


def profile_samples_kernel(
    ends: np.ndarray, coef: np.ndarray, t: np.ndarray, out: np.ndarray
) -> None:  # pragma: no cover - jit
    duration = ends[ends.shape[0] - 1]
    last = ends.shape[0] - 2
    k = 0
    for i in range(t.shape[0]):
        ti = t[i]
        if ti >= duration:
            out[0, i], out[1, i], out[2, i] = 1.0, 0.0, 0.0
            continue
        # the phase: the last whose start is at or before ti (searchsorted "right", less one)
        if ti < ends[k]:
            k = 0
        while k < last and ends[k + 1] <= ti:
            k += 1
        h = max(ti - ends[k], 0.0)
        p0, v0, a0, jk = coef[k, 0], coef[k, 1], coef[k, 2], coef[k, 3]
        s = p0 + h * (v0 + h * (a0 / 2.0 + h * jk / 6.0))
        out[0, i] = min(max(s, 0.0), 1.0)
        out[1, i] = v0 + h * (a0 + h * jk / 2.0)
        out[2, i] = a0 + h * jk
    return None


#: The compiled samples of a one-DoF time-scaling, once numba is imported; else None.
#:
#: ``kernel(ends, coef, t, out)``: ruckig's profile from 0 to 1 as ``motion`` holds it,
#: ``ends`` (8,) [s] its phases' ends from 0 and ``coef`` (7, 4) each phase's start
#: ``[s, ds/dt, d2s/dt2, jerk]``; ``out`` (3, K) gets ``s, ds/dt, d2s/dt2`` at the times
#: ``t`` (K,) [s]: exactly 1 and at rest from the profile's end, ``s`` clipped into [0, 1]
#: (``motion._timing`` is its mirror). Times in increasing order walk the phases once.
profile_samples = PerCall(
    profile_samples_kernel,
    example=lambda: (_ENDS, _COEF, np.zeros(2), np.empty((3, 2))),
)


def grid_ratios_kernel(
    s: np.ndarray,
    sd: np.ndarray,
    sdd: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
) -> tuple[float, float]:  # pragma: no cover - jit
    n, dof = d1.shape
    rv, ra = 0.0, 0.0
    for i in range(s.shape[0]):
        x = s[i] * (n - 1)
        g = min(max(int(x), 0), n - 2)
        f = x - g
        v, a, a2 = sd[i], sdd[i], sd[i] * sd[i]
        for j in range(dof):
            e1 = d1[g, j] + f * (d1[g + 1, j] - d1[g, j])
            e2 = d2[g, j] + f * (d2[g + 1, j] - d2[g, j])
            rv = max(rv, abs(e1 * v) / vmax[j])
            ra = max(ra, abs(e1 * a + e2 * a2) / amax[j])
    return rv, ra


#: The compiled speed bound of a straight path from its grid, once numba is imported; else
#: None.
#:
#: ``kernel(s, sd, sdd, d1, d2, vmax, amax) -> (ratio_v, ratio_a)``: the path parameter and
#: its first two time derivatives at K samples (K,) [1, 1/s, 1/s^2], ``dq/ds`` and
#: ``d2q/ds2`` on the branch's grid (n, 6) [rad], linearly interpolated at each ``s``, and the
#: joints' limits (6,) [rad/s, rad/s^2]; the largest ``|qd| / vmax`` and ``|qdd| / amax``
#: over the samples, with no (K, 6) array made (``motion._grid_ratios`` is its mirror, to the
#: bit).
grid_ratios = PerCall(
    grid_ratios_kernel,
    example=lambda: (*(np.zeros(2),) * 3, *(np.zeros((3, 6)),) * 2, *(np.ones(6),) * 2),
)  # fmt: skip


# the kernels the joint move's and the advancement's kernels inline: module globals that
# _prepare compiles (as the IK family's helpers, so that numba's cache key stays the same)
_PROFILE: Any = None
_TRAVEL: Any = None
_UNPROVED: Any = None
_BOUNDS: Any = None


def _prepare() -> None:
    """Compile the helpers the kernels inline, once (numba compiles each on its first use)."""
    global _PROFILE, _TRAVEL, _UNPROVED, _BOUNDS
    if _PROFILE is None:
        _PROFILE = inline(profile_samples_kernel)
        _TRAVEL, _UNPROVED = inline(travel_kernel), inline(first_unproved_kernel)
        _BOUNDS = inline(capsule_bounds_kernel)


def joint_line_kernel(
    ends: np.ndarray,
    coef: np.ndarray,
    t: np.ndarray,
    q0: np.ndarray,
    delta: np.ndarray,
    q1: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
) -> None:  # pragma: no cover - jit
    K, dof = t.shape[0], q0.shape[0]
    sv = np.empty((3, K))
    _PROFILE(ends, coef, t, sv)
    for i in range(K):
        s, sd, sdd = sv[0, i], sv[1, i], sv[2, i]
        for j in range(dof):
            q[i, j] = q1[j] if s >= 1.0 else q0[j] + s * delta[j]
            qd[i, j] = sd * delta[j]
            qdd[i, j] = sdd * delta[j]
    return None


#: The compiled samples of a joint move, once numba is imported; else None.
#:
#: ``kernel(ends, coef, t, q0, delta, q1, q, qd, qdd)``: the joint line ``q0 + s delta`` (6,)
#: [rad] timed by the profile of :data:`profile_samples` at the times ``t`` (K,) [s], into
#: ``q``, ``qd`` and ``qdd`` (K, 6) [rad, rad/s, rad/s^2], exactly ``q1`` from s = 1 on
#: (``motion._joint_path``'s numpy is its mirror, to the bit).
joint_line = PerCall(
    joint_line_kernel, _prepare,
    example=lambda: (_ENDS, _COEF, np.zeros(2), *(np.zeros(6),) * 3, *(np.empty((2, 6)),) * 3),
)  # fmt: skip


_TAU = 2.0 * np.pi


def branch_samples_kernel(
    raw: np.ndarray,
    s: np.ndarray,
    mid: np.ndarray,
    at_s: np.ndarray,
    sd: np.ndarray,
    sdd: np.ndarray,
    grid: np.ndarray,
    limits: np.ndarray,
    h: float,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
) -> int:  # pragma: no cover - jit
    K, n = s.shape[0], grid.shape[0]
    for i in range(K):
        x = s[i] * (n - 1)
        g = min(max(int(x), 0), n - 2)
        f = x - g
        v, a, v2 = sd[i], sdd[i], sd[i] * sd[i]
        for j in range(6):
            ba = raw[i, j] - raw[K + i, j]
            ba = ba - _TAU * np.rint(ba * (1.0 / _TAU))
            bc = raw[2 * K + i, j] - raw[K + i, j]
            bc = bc - _TAU * np.rint(bc * (1.0 / _TAU))
            d2 = (ba + bc) / (h * h)
            d1 = (bc - ba) / (2 * h) + (s[i] - mid[i]) * d2
            ref = grid[g, j] + f * (grid[g + 1, j] - grid[g, j])
            w = raw[at_s[i], j] - ref
            qj = ref + (w - _TAU * np.rint(w * (1.0 / _TAU)))
            if qj < limits[0, j] - limits[2, 0] or qj > limits[1, j] + limits[2, 0]:
                return i
            q[i, j] = min(max(qj, limits[0, j]), limits[1, j])
            qd[i, j] = d1 * v
            qdd[i, j] = d1 * a + d2 * v2
    return -1


#: A straight path's timed samples from its branch's solves, once numba is imported; else None.
#:
#: ``kernel(raw, s, mid, at_s, sd, sdd, grid, limits, h, q, qd, qdd) -> i``: ``raw``
#: (3K + m, 6) [rad] the branch solved at ``mid - h``, ``mid`` and ``mid + h`` for the K
#: samples (then at s where rounding put ``mid`` (K,) off s (K,)), ``at_s`` (K,) the row of
#: each sample's own solve, the time-scaling ``sd``, ``sdd`` (K,) [1/s, 1/s^2], the branch on
#: its grid (n, 6) [rad], ``limits`` (3, 6) lower and upper [rad] with the tolerance past them
#: at ``[2, 0]``, the step ``h``. Into ``q``, ``qd``, ``qdd`` (K, 6) [rad, rad/s, rad/s^2]:
#: the samples unwrapped onto the grid and clipped into the limits, their time derivatives
#: from the differences. -1, or the first sample more than the tolerance outside a limit
#: (``straight.Branch.with_derivatives`` and ``motion._within_limits`` are its mirror, to
#: the bit; the caller's numpy path then says where).
branch_samples = PerCall(
    branch_samples_kernel,
    example=lambda: (
        np.zeros((3, 6)), np.zeros(1), np.zeros(1), np.ones(1, dtype=np.int64), np.zeros(1),
        np.zeros(1), np.zeros((3, 6)), np.zeros((3, 6)), 1e-5, *(np.empty((1, 6)),) * 3,
    ),
)  # fmt: skip


#: [m] What a capsule bound is lowered by, for the rounding of its segments' closest points
#: (near-parallel segments: ~1e-9 m at most), so that it stays at or below the shapes' distance.
CAPSULE_SLACK_M = 1e-6


def capsule_bounds_kernel(
    x: np.ndarray,
    joints: np.ndarray,
    place: np.ndarray,
    shape_joint: np.ndarray,
    caps: np.ndarray,
    pairs: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover - jit
    nj, G = joints.shape[0], caps.shape[0]
    R = np.zeros((nj, 3, 3))
    p = np.zeros((nj, 3))
    R[0, 0, 0] = R[0, 1, 1] = R[0, 2, 2] = 1.0
    M = np.empty((3, 3))
    for i in range(1, nj):  # oMi = oM(parent) * jointPlacement * the joint's turn
        par, axis = joints[i, 0], joints[i, 1]
        c, s = np.cos(x[joints[i, 2]]), np.sin(x[joints[i, 2]])
        for a in range(3):  # M = the placement's rotation times the turn about the axis
            u0, u1, u2 = place[i, a, 0], place[i, a, 1], place[i, a, 2]
            if axis == 0:
                M[a, 0], M[a, 1], M[a, 2] = u0, c * u1 + s * u2, c * u2 - s * u1
            elif axis == 1:
                M[a, 0], M[a, 1], M[a, 2] = c * u0 - s * u2, u1, s * u0 + c * u2
            else:
                M[a, 0], M[a, 1], M[a, 2] = c * u0 + s * u1, c * u1 - s * u0, u2
        for a in range(3):
            r0, r1, r2 = R[par, a, 0], R[par, a, 1], R[par, a, 2]
            p[i, a] = p[par, a] + r0 * place[i, 0, 3] + r1 * place[i, 1, 3] + r2 * place[i, 2, 3]
            for b in range(3):
                R[i, a, b] = r0 * M[0, b] + r1 * M[1, b] + r2 * M[2, b]
    ends = np.empty((G, 6))  # each capsule's segment in LAB: its two ends
    for g in range(G):
        j = shape_joint[g]
        for e in range(2):
            c0, c1, c2 = caps[g, 3 * e], caps[g, 3 * e + 1], caps[g, 3 * e + 2]
            for a in range(3):
                ends[g, 3 * e + a] = p[j, a] + R[j, a, 0] * c0 + R[j, a, 1] * c1 + R[j, a, 2] * c2
    for k in range(pairs.shape[0]):
        g1, g2 = pairs[k, 0], pairs[k, 1]
        # the closest points of two segments (Ericson, Real-Time Collision Detection 5.1.9)
        ax, ay, az = ends[g1, 3] - ends[g1, 0], ends[g1, 4] - ends[g1, 1], ends[g1, 5] - ends[g1, 2]
        bx, by, bz = ends[g2, 3] - ends[g2, 0], ends[g2, 4] - ends[g2, 1], ends[g2, 5] - ends[g2, 2]
        rx, ry, rz = ends[g1, 0] - ends[g2, 0], ends[g1, 1] - ends[g2, 1], ends[g1, 2] - ends[g2, 2]
        aa, ee = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz
        ff = bx * rx + by * ry + bz * rz
        if aa <= 1e-30 and ee <= 1e-30:
            sc, tc = 0.0, 0.0
        elif aa <= 1e-30:
            sc, tc = 0.0, min(max(ff / ee, 0.0), 1.0)
        else:
            cc = ax * rx + ay * ry + az * rz
            if ee <= 1e-30:
                sc, tc = min(max(-cc / aa, 0.0), 1.0), 0.0
            else:
                bb = ax * bx + ay * by + az * bz
                den = aa * ee - bb * bb
                sc = min(max((bb * ff - cc * ee) / den, 0.0), 1.0) if den > 0.0 else 0.0
                tc = (bb * sc + ff) / ee
                if tc < 0.0:
                    sc, tc = min(max(-cc / aa, 0.0), 1.0), 0.0
                elif tc > 1.0:
                    sc, tc = min(max((bb - cc) / aa, 0.0), 1.0), 1.0
        wx, wy, wz = rx + sc * ax - tc * bx, ry + sc * ay - tc * by, rz + sc * az - tc * bz
        out[k] = np.sqrt(wx * wx + wy * wy + wz * wz) - caps[g1, 6] - caps[g2, 6] - CAPSULE_SLACK_M
    return None


#: The capsule bounds of a configuration's checked pairs, once numba is imported; else None.
#:
#: ``kernel(x, joints, place, shape_joint, caps, pairs, out)``: ``x`` (nq,) [rad], the chain
#: ``joints`` (nj, 3) (parent, axis 0/1/2 for X/Y/Z, index in x; row 0 the universe) and its
#: ``place`` (nj, 3, 4) [m] joint placements; each collision shape's joint ``shape_joint``
#: (G,) and capsule ``caps`` (G, 7) [m] (its segment's two ends in that joint's frame, then
#: its radius: a capsule that holds the shape); ``pairs`` (P, 2) the checked pairs. Into
#: ``out`` (P,) [m]: each pair's capsules' distance less :data:`CAPSULE_SLACK_M`, a lower bound
#: of the shapes' own distance (``collision.SelfCollisionChecker.capsules`` makes the arrays;
#: tests/test_kernels.py holds it to coal's capsules and to the shapes' distances).
capsule_bounds = PerCall(
    capsule_bounds_kernel,
    example=lambda: (
        np.zeros(1), np.zeros((2, 3), dtype=np.int64), np.zeros((2, 3, 4)),
        np.zeros(2, dtype=np.int64), np.zeros((2, 7)), np.array([[0, 1]]), np.empty(1),
    ),
)  # fmt: skip


def capsule_advance_kernel(
    X: np.ndarray,
    rest: np.ndarray,
    joints: np.ndarray,
    place: np.ndarray,
    shape_joint: np.ndarray,
    caps: np.ndarray,
    pairs: np.ndarray,
    W: np.ndarray,
    travel: np.ndarray,
    margin: float,
    ahead: float,
    u: int,
    known: np.ndarray,
    known_x: np.ndarray,
    last: np.ndarray,
    state: np.ndarray,
) -> int:  # pragma: no cover - jit
    M, n = X.shape
    P, nr = pairs.shape[0], rest.shape[0]
    if M == 0:
        return 0
    if u == 0:  # the path's first call: its travel, path_travel's
        _TRAVEL(X, travel)
    x = np.empty(n + nr)
    x[n:] = rest
    first = state[1] == 1 and known_x.shape[0] == n + nr  # known bounds, if at X[u] and rest
    if first:
        for j in range(n):
            first = first and X[u, j] == known_x[j]
        for j in range(nr):
            first = first and rest[j] == known_x[n + j]
    state[0], state[1] = -1, 0
    dist = np.empty(P)
    k = u
    while u < M:
        if first:
            dist[:] = known
            first = False
        else:
            x[:n] = X[k]
            _BOUNDS(x, joints, place, shape_joint, caps, pairs, dist)
        if k > u:  # ahead of the proof: it must prove u .. k - 1 free, looking back
            free = True
            for p in range(P):
                acc = 0.0
                for j in range(n):
                    acc += W[p, j] * (travel[k, j] - travel[u, j])
                if not acc < dist[p] - margin:
                    free = False
                    break
            if not free:
                k = u
                continue
        elif dist.min() <= margin:
            return u  # the capsules are too close to tell: the shapes' own query decides
        j = _UNPROVED(travel, W, dist, margin, k)
        last[:] = dist
        state[0] = k
        u, k = j, min(j + int(ahead * (j - k)), M - 1)
    if state[0] >= 0:  # the bounds at the last sample: the last query's, less the travel since
        kq = state[0]
        for p in range(P):
            acc = 0.0
            for j in range(n):
                acc += W[p, j] * (travel[M - 1, j] - travel[kq, j])
            last[p] -= acc
    return M


#: Conservative advancement on the capsule bounds, once numba is imported; else None.
#:
#: ``kernel(X, rest, joints, place, shape_joint, caps, pairs, W, travel, margin, ahead, u,
#: known, known_x, last, state) -> j``: the path ``X`` (M, n) [rad] with the joints after it
#: ``rest`` [rad], the chain and capsules of :data:`capsule_bounds`, the pair weights ``W``
#: (P, n) [m/rad], ``margin`` [m] and ``ahead`` as ``collision.first_collision`` takes them;
#: from sample ``u`` on. At ``u = 0`` it writes the path's ``travel`` (M, n) [rad] first
#: (:data:`path_travel`'s), which later calls read. If ``state[1]`` is 1 and ``known_x``
#: (nq,) [rad] is exactly sample u with ``rest``, ``known`` (P,) [m] are the bounds there, with
#: no query. ``j`` is ``M`` if the bounds prove every sample from u free (then ``last`` (P,)
#: [m] gets each pair's bound at the last sample, and ``state[0]`` the sample of the last
#: query, -1 if none); else the first sample not proved, where the capsules come within the
#: margin.
capsule_advance = PerCall(
    capsule_advance_kernel, _prepare,
    example=lambda: (
        np.zeros((2, 1)), np.zeros(0), np.zeros((2, 3), dtype=np.int64), np.zeros((2, 3, 4)),
        np.zeros(2, dtype=np.int64), np.zeros((2, 7)), np.array([[0, 1]]), np.zeros((1, 1)),
        np.zeros((2, 1)), 1e-4, 0.3, 0, np.zeros(1), np.zeros(1), np.empty(1),
        np.zeros(2, dtype=np.int64),
    ),
)  # fmt: skip


def unwrap_kernel(raw: np.ndarray, q0: np.ndarray, q: np.ndarray) -> None:  # pragma: no cover
    n, dof = raw.shape
    acc = np.zeros(dof)
    for j in range(dof):
        q[0, j] = q0[j] + 0.0
    for i in range(1, n):
        for j in range(dof):
            d = raw[i, j] - raw[i - 1, j]
            acc[j] += d - _TAU * np.rint(d * (1.0 / _TAU))
            q[i, j] = q0[j] + acc[j]
    return None


#: A branch followed along a grid, unwrapped from its start, once numba is imported; else None.
#:
#: ``kernel(raw, q0, q)``: the branch's angles at the grid's points ``raw`` (n, 6) [rad], each
#: in (-pi, pi]; into ``q`` (n, 6) [rad], ``q0`` (6,) plus the summed steps between points,
#: each less its whole turns (``straight.Branch``'s numpy is its mirror, to the bit).
unwrap = PerCall(
    unwrap_kernel,
    example=lambda: (np.zeros((2, 6)), np.zeros(6), np.empty((2, 6))),
)


def grid_checks_kernel(
    q: np.ndarray,
    exists: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    jump: float,
    h: float,
    d1: np.ndarray,
    d2: np.ndarray,
    m: np.ndarray,
) -> int:  # pragma: no cover - jit
    n, dof = q.shape
    for i in range(n):  # the first point the line cannot pass, if any
        bad = not exists[i]
        for j in range(dof):
            bad = bad or q[i, j] < lower[j] - tol or q[i, j] > upper[j] + tol
            bad = bad or (i > 0 and abs(q[i, j] - q[i - 1, j]) > jump)
        if bad:
            return i
    for f, out in ((q, d1), (d1, d2)):  # np.gradient(f, h, axis=0, edge_order=2)
        for j in range(dof):
            for i in range(1, n - 1):
                out[i, j] = (f[i + 1, j] - f[i - 1, j]) / (2.0 * h)
            out[0, j] = (-1.5 / h) * f[0, j] + (2.0 / h) * f[1, j] + (-0.5 / h) * f[2, j]
            out[n - 1, j] = (
                (0.5 / h) * f[n - 3, j] + (-2.0 / h) * f[n - 2, j] + (1.5 / h) * f[n - 1, j]
            )
    for j in range(dof):
        m[0, j], m[1, j] = 1e-12, 1e-12
        for i in range(n):
            m[0, j] = max(m[0, j], abs(d1[i, j]))
            m[1, j] = max(m[1, j], abs(d2[i, j]))
    return -1


#: A straight path's grid checked and differentiated, once numba is imported; else None.
#:
#: ``kernel(q, exists, lower, upper, tol, jump, h, d1, d2, m) -> i``: the branch on its grid
#: ``q`` (n >= 3, 6) [rad] ``h`` apart in s, whether it exists at each point (n,), the limits
#: (6,) [rad] with ``tol`` [rad] past them, and ``jump`` [rad] the most a joint may turn
#: between points. ``i`` is the first point that fails one of these, or -1; then ``d1`` and
#: ``d2`` (n, 6) get dq/ds and d2q/ds2 (``np.gradient``'s, edge order 2) and ``m`` (2, 6)
#: their columns' largest magnitudes, at least 1e-12 (``motion._refuse`` and
#: ``motion._gradient`` are its mirror, to the bit).
grid_checks = PerCall(
    grid_checks_kernel,
    example=lambda: (
        np.zeros((3, 6)), np.ones(3, dtype=np.bool_), -np.ones(6), np.ones(6), 1e-6, 0.25,
        0.5, np.empty((3, 6)), np.empty((3, 6)), np.empty((2, 6)),
    ),
)  # fmt: skip
