"""A path's checks and samples, compiled: conservative advancement and a profile's samples.

Joints in rad, times in s, distances in m (the collision geometry's units). Each kernel is the
mirror of a numpy path beside its caller (``collision``, ``motion``), which tests/test_kernels.py
holds it to.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .jit import PerCall, inline

# a profile at rest from 0 to 1 in 7 phases of 0.1 s, for the kernels' example calls
_ENDS = np.linspace(0.0, 0.7, 8)
_COEF = np.zeros((7, 4))

__all__ = [
    "branch_samples",
    "first_unproved",
    "grid_ratios",
    "joint_line",
    "path_travel",
    "profile_samples",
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
    travel_kernel, example=lambda: (np.zeros((2, 9)), np.empty((2, 9))),
    cache=True, fastmath=False, nogil=True,
)  # fmt: skip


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
    first_unproved_kernel, example=lambda: (np.zeros((2, 6)), np.ones((3, 6)), np.ones(3), 1e-4, 0),
    cache=True, fastmath=False, nogil=True,
)  # fmt: skip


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
    profile_samples_kernel, example=lambda: (_ENDS, _COEF, np.zeros(2), np.empty((3, 2))),
    cache=True, fastmath=False, nogil=True,
)  # fmt: skip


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
    cache=True, fastmath=False, nogil=True,
)  # fmt: skip


# the profile's samples, inlined into the joint move's kernel: a module global that _prepare
# compiles (as the IK family's helpers, so that numba's cache key stays the same)
_PROFILE: Any = None


def _prepare() -> None:
    """Compile the helper the joint move's kernel inlines, once."""
    global _PROFILE
    if _PROFILE is None:
        _PROFILE = inline(profile_samples_kernel)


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
    cache=True, fastmath=False, nogil=True,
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
    cache=True, fastmath=False, nogil=True,
)  # fmt: skip
