"""The gaze tracker's filter bank, compiled: one frame of every constant-acceleration filter.

States in mm and s, covariances in mm^2.
"""

from __future__ import annotations

import numpy as np

from .jit import PerCall

__all__ = ["bank"]


def bank_kernel(
    xs: np.ndarray,
    Ps: np.ndarray,
    F: np.ndarray,
    Q: np.ndarray,
    z: np.ndarray,
    R: np.ndarray,
    ages: np.ndarray,
    past: np.ndarray,
    depth: float,
    score: np.ndarray,
    w: np.ndarray,
    a: float,
    weigh: bool,
    power: float,
) -> None:  # pragma: no cover - jit
    K, M = xs.shape[0], ages.shape[0]
    if M > 0:
        lam, vec = np.linalg.eigh(R)
        u0, u1, u2 = vec[0, 2], vec[1, 2], vec[2, 2]
        for k in range(K):
            total = 0.0
            for m in range(M):
                g = ages[m]
                h = 0.5 * g * g
                d0 = past[m, k, 0] + g * past[m, k, 3] + h * past[m, k, 6] - z[0]
                d1 = past[m, k, 1] + g * past[m, k, 4] + h * past[m, k, 7] - z[1]
                d2 = past[m, k, 2] + g * past[m, k, 5] + h * past[m, k, 8] - z[2]
                along = d0 * u0 + d1 * u1 + d2 * u2
                c0, c1, c2 = d0 - along * u0, d1 - along * u1, d2 - along * u2
                total += (c0 * c0 + c1 * c1 + c2 * c2) / lam[0] + depth * along**2 / lam[2]
            e = total / M
            score[k] = e if np.isnan(score[k]) else (1 - a) * score[k] + a * e
        if weigh:
            best = max(np.min(score), 1e-12)  # noiseless frames score 0
            tot = 0.0
            for k in range(K):
                w[k] = (max(score[k], best) / best) ** -power
                tot += w[k]
            for k in range(K):
                w[k] /= tot
    FP = np.empty((9, 9))
    P = np.empty((9, 9))
    x = np.empty(9)
    for k in range(K):
        for i in range(9):
            acc = 0.0
            for j in range(9):
                acc += F[k, i, j] * xs[k, j]
            x[i] = acc
            for j in range(9):
                acc = 0.0
                for m in range(9):
                    acc += F[k, i, m] * Ps[k, m, j]
                FP[i, j] = acc
        for i in range(9):
            for j in range(9):
                acc = 0.0
                for m in range(9):
                    acc += FP[i, m] * F[k, j, m]
                P[i, j] = acc + Q[k, i, j]
        # S = P[:3, :3] + R, its inverse by cofactors (symmetric, positive definite)
        s00, s01, s02 = P[0, 0] + R[0, 0], P[0, 1] + R[0, 1], P[0, 2] + R[0, 2]
        s10, s11, s12 = P[1, 0] + R[1, 0], P[1, 1] + R[1, 1], P[1, 2] + R[1, 2]
        s20, s21, s22 = P[2, 0] + R[2, 0], P[2, 1] + R[2, 1], P[2, 2] + R[2, 2]
        c00, c01, c02 = s11 * s22 - s12 * s21, s12 * s20 - s10 * s22, s10 * s21 - s11 * s20
        det = s00 * c00 + s01 * c01 + s02 * c02
        i00, i01, i02 = c00 / det, (s02 * s21 - s01 * s22) / det, (s01 * s12 - s02 * s11) / det
        i10, i11, i12 = c01 / det, (s00 * s22 - s02 * s20) / det, (s02 * s10 - s00 * s12) / det
        i20, i21, i22 = c02 / det, (s01 * s20 - s00 * s21) / det, (s00 * s11 - s01 * s10) / det
        n0, n1, n2 = z[0] - x[0], z[1] - x[1], z[2] - x[2]
        G = np.empty((9, 3))  # P H^T S^-1: P's first three columns times S's inverse
        for i in range(9):
            p0, p1, p2 = P[i, 0], P[i, 1], P[i, 2]
            G[i, 0] = p0 * i00 + p1 * i10 + p2 * i20
            G[i, 1] = p0 * i01 + p1 * i11 + p2 * i21
            G[i, 2] = p0 * i02 + p1 * i12 + p2 * i22
            xs[k, i] = x[i] + G[i, 0] * n0 + G[i, 1] * n1 + G[i, 2] * n2
        for i in range(9):
            for j in range(9):
                FP[i, j] = P[i, j] - (G[i, 0] * P[0, j] + G[i, 1] * P[1, j] + G[i, 2] * P[2, j])
        for i in range(9):
            for j in range(9):
                Ps[k, i, j] = 0.5 * (FP[i, j] + FP[j, i])


#: The gaze tracker's compiled frame (``control.Tracker.update``'s numpy, filter by filter).
#:
#: ``kernel(xs, Ps, F, Q, z, R, ages, past, depth, score, w, a, weigh, power)``: first the
#: mean over the M earlier predictions ``past`` (M, K, 9), made ``ages`` (M,) [s] before,
#: of each filter's error at the point ``z`` (3,) [mm] (across the view, R's long axis, over
#: R's least eigenvalue, and ``depth`` times along it over its greatest [mm^2]), averaged
#: into ``score`` (K,) by ``a`` (a NaN score takes the error), and, if ``weigh``, the
#: weights ``w`` (K,) as ``(score / best) ** -power``; nothing of this when M is 0. Then the
#: K filters' states ``xs`` (K, 9) and covariances ``Ps`` (K, 9, 9) [mm, s] take ``z`` of
#: covariance ``R`` (3, 3) [mm^2] after each filter's transition ``F`` and process noise
#: ``Q`` (K, 9, 9). In place; the arithmetic is the numpy path's, the same to rounding
#: (tests/test_kernels.py): a frame in a few microseconds against numpy's 100-200.
#:
#: As :func:`friction`, it never imports numba itself: numba's import, and a kernel's first
#: compile, hold the interpreter for seconds, which a real-time link in the same process
#: (``rccl.Link``) cannot wait out.
#:
bank = PerCall(bank_kernel)
