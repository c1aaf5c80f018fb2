"""The friction of the dynamics, compiled: one call a torque evaluation (N m, rad/s)."""

from __future__ import annotations

import numpy as np

from .jit import PerCall

__all__ = ["friction"]


def friction_kernel(
    tau: np.ndarray, qd: np.ndarray, terms: np.ndarray
) -> float:  # pragma: no cover
    total = 0.0
    for i in range(tau.shape[0]):
        w = qd[i]
        t = tau[i] + terms[0, i] * w
        if w > 0.0:
            t += terms[1, i]
        elif w < 0.0:
            t += terms[2, i]
        tau[i] = t
        total += t
    return total


#: the compiled friction, once numba is imported in this process; else None (a call).
#:
#: ``kernel(tau, qd, terms)`` adds ``viscous qd + Coulomb(sign qd)`` to ``tau`` in place,
#: ``terms`` (3, n), and returns the new torques' sum; dynamics' Python loop is its mirror,
#: to the bit. Serial, three arguments: a call costs 0.3 us. It is not what imports numba:
#: that costs 1-2 s (``puma-head dynamics`` took 3.5 s instead of 1.2 s), far more than a
#: one-call user saves; a batch call or the user's own import brings numba in.
friction = PerCall(
    friction_kernel,
    example=lambda: (np.zeros(6), np.zeros(6), np.zeros((3, 6))),
)
