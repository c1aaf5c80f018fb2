"""A path's checks and samples, compiled: conservative advancement and a profile's samples.

Joints in rad, times in s, distances in m (the collision geometry's units). Each kernel is the
mirror of a numpy path beside its caller (``collision``, ``motion``), which tests/test_kernels.py
holds it to.
"""

from __future__ import annotations

import numpy as np

from .jit import PerCall

__all__ = ["first_unproved", "path_travel", "profile_samples"]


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
path_travel = PerCall(travel_kernel, cache=True, fastmath=False, nogil=True)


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
first_unproved = PerCall(first_unproved_kernel, cache=True, fastmath=False, nogil=True)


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
profile_samples = PerCall(profile_samples_kernel, cache=True, fastmath=False, nogil=True)
