"""Argument checks shared by every module: shapes, finiteness, rigidity."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .exceptions import BadInput, MissingExtra, NotRigid

_F64 = np.dtype(np.float64)
#: Tolerance on the orthonormality of a rotation, max |R^T R - I| and |det R - 1|.
RIGID_TOL = 1e-6
#: Rows per block in the numpy batch paths. Their element-wise formulas are bound by memory
#: traffic, not arithmetic: in blocks whose temporaries stay in the CPU's cache they run 2-3x
#: faster than over a million-row array at once (benchmarks/RESULTS.md).
BLOCK = 16384


def blocks(n: int, size: int = BLOCK) -> list[slice]:
    """Slices that cover ``range(n)`` in cache-sized blocks (a loop over ~n/16384 blocks)."""
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def column_max(a: np.ndarray) -> np.ndarray:
    """(n,) the largest of each column of ``a`` (K, n), in its units.

    numpy's ``max(axis=0)`` over a few columns reduces across rows: 36 us for (1001, 6),
    against 6.5 us for a row-wise reduction of the transposed copy. The same numbers.
    """
    return a.T.copy().max(axis=1)


def _first_bad(a: np.ndarray) -> str:
    idx = np.argwhere(~np.isfinite(a))[0]
    return f"{a[tuple(idx)]} at index {tuple(int(i) for i in idx)}"


def as_array(
    x: Any, name: str, tail: tuple[int, ...], *, min_batch_dims: int = 0, finite: bool = True
) -> np.ndarray:
    """Return ``x`` as a finite float64 array whose trailing shape is ``tail``.

    Args:
        x: Array-like.
        name: The argument's name, for messages.
        tail: The required trailing shape, e.g. ``(4, 4)``.
        min_batch_dims: How many leading (batch) dimensions are required.
        finite: False leaves NaN and inf for the caller to find (a compiled kernel that
            counts them in its own pass, then calls :func:`check_finite`).

    Raises:
        BadInput: wrong shape, not numeric, or NaN/inf.
    """
    if type(x) is np.ndarray and x.dtype == _F64:
        a = x  # already what np.asarray would give back: 1 us a call saved
    else:
        try:
            a = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError, OverflowError) as exc:  # an int past float's range too
            raise BadInput(f"{name} must be numeric, got {type(x).__name__}: {exc}") from None
    n = len(tail)
    if a.ndim < n + min_batch_dims or a.shape[a.ndim - n :] != tail:
        dims = ", ".join(map(str, tail))
        want = f"({dims},) or (..., {dims})" if n == 1 else f"({dims}) or (..., {dims})"
        if min_batch_dims:
            want = f"(N, {dims})"
        raise BadInput(f"{name} must have shape {want}, got {a.shape}")
    if finite:
        check_finite(a, name)
    return a


def as_float(x: Any, name: str) -> float:
    """One finite number as a float, in its units: ``as_array([x], name, (1,))[0]``'s answer.

    A Python float or int takes a path without numpy (0.2 us against 4).

    Raises:
        BadInput: not a number, NaN or inf.
    """
    if type(x) is float and math.isfinite(x):
        return x
    if type(x) is int and abs(x) < 2**53:  # exactly a float; a bigger one numpy's way
        return float(x)
    return float(as_array([x], name, (1,))[0])


def check_finite(a: np.ndarray, name: str) -> None:
    """Raise :class:`BadInput` naming the first NaN or inf in ``a``, if there is one.

    The sum first: it is finite when every element is (no temporary array); only a sum that
    is not (NaN, inf, or finite values that overflow) looks at each element.
    """
    if math.isfinite(a.sum()):
        return
    if not np.isfinite(a).all():
        raise BadInput(f"{name} must be finite, got {_first_bad(a)}")


def rigid_errors(T: np.ndarray) -> tuple[float, float, float]:
    """(bottom row, max |R^T R - I|, max |det R - 1|) over every (4, 4) in ``T``."""
    if T.shape == (4, 4):  # one pose: scalar floats, 2 us against numpy's 11 us
        (a, b, c, _), (d, e, f, _), (g, h, i, _), (r0, r1, r2, r3) = T.tolist()
        orth = max(
            abs(a * a + d * d + g * g - 1.0),
            abs(b * b + e * e + h * h - 1.0),
            abs(c * c + f * f + i * i - 1.0),
            abs(a * b + d * e + g * h),
            abs(a * c + d * f + g * i),
            abs(b * c + e * f + h * i),
        )
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        row = max(abs(r0), abs(r1), abs(r2), abs(r3 - 1.0))
        if math.isfinite(orth + det + row):  # max() would drop a NaN: numpy's path keeps it
            return row, orth, abs(det - 1.0)
    R = T[..., :3, :3]
    err_orth = float(np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(initial=0.0))
    det = np.linalg.det(R) if R.size else np.ones(0)
    err_det = float(np.abs(det - 1.0).max(initial=0.0))
    err_row = float(np.abs(T[..., 3, :] - (0.0, 0.0, 0.0, 1.0)).max(initial=0.0))
    return err_row, err_orth, err_det


def raise_if_not_rigid(
    name: str, errors: tuple[float, float, float], tol: float = RIGID_TOL
) -> None:
    """Raise :class:`NotRigid` with the measured error if any of ``errors`` exceeds ``tol``."""
    err_row, err_orth, err_det = errors
    if err_row > tol:
        raise NotRigid(f"{name} is not homogeneous: bottom row off by {err_row:.3g}", err_row)
    if err_orth > tol:
        raise NotRigid(
            f"{name} is not rigid: rotation block not orthonormal, max|R^T R - I| = "
            f"{err_orth:.3g} (tolerance {tol:g})",
            err_orth,
        )
    if err_det > tol:
        raise NotRigid(
            f"{name} is not rigid: rotation block is a reflection or scaled, |det R - 1| = "
            f"{err_det:.3g} (tolerance {tol:g})",
            err_det,
        )


def check_rigid(T: np.ndarray, name: str = "matrix", tol: float = RIGID_TOL) -> None:
    """Raise NotRigid unless every (4,4) in ``T`` is a proper rigid transform.

    The rotation block must be orthonormal with determinant +1 (to ``tol``), and the bottom row
    must be (0, 0, 0, 1).
    """
    raise_if_not_rigid(name, rigid_errors(T), tol)


def choice(value: Any, name: str, options: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``options``, else raise BadInput naming them."""
    if value not in options:
        raise BadInput(f"{name} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return str(value)


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid (..., 4, 4) transforms, R^T and -R^T p, with no general inverse."""
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def indices_text(mask: np.ndarray, limit: int = 10) -> str:
    """The indices where ``mask`` is true, for an error message: "1, 2, ... (37 in all)"."""
    idx = np.flatnonzero(mask)
    s = ", ".join(str(i) for i in idx[:limit])
    return s + (f", ... ({idx.size} in all)" if idx.size > limit else "")


def skew(p: np.ndarray) -> np.ndarray:
    """(3, 3) [p]x, the cross-product matrix of a 3-vector p: [p]x v = p x v."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def optional(module: str, extra: str, what: str) -> Any:
    """Import an optional dependency, or raise :class:`MissingExtra` naming the extra.

    Args:
        module: e.g. ``"mujoco"`` or ``"scipy.optimize"``.
        extra: the extra of pyproject.toml that installs it, e.g. ``"sim"``.
        what: what needs it, for the message ("MuJoCo rendering").
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtra(what, module.split(".")[0], extra) from None
