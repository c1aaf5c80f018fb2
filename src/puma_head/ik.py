"""Closed-form inverse kinematics for the Puma family, in plain Python floats.

One location has at most eight solutions (shoulder x elbow x wrist), each then unwrapped by
2 pi within the joint limits. Scalar Python beats numpy's per-call overhead at this size:
there is no batch here, only 4x4 numbers.

Geometry, for right-handed joint senses (the YAML's ``sense`` flips them): the wrist centre is
p = T6 origin - flange z6. In link 1's frame p = (X1, d3, Z1) with

    X1 = a2 c2 - a3 c23 + d4 s23,    Z1 = -a2 s2 + a3 s23 + d4 c23,

and R6 = Rz(q1) Ry(q2 + q3) Rz(q4) Ry(q5) Rz(q6) (a ZYZ wrist).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _kernels
from ._checks import as_array, blocks, check_rigid, invert, raise_if_not_rigid
from ._kernels import oat_rows
from .exceptions import BadInput, Unreachable

# the closed form's branches over a batch, and its tolerances: their home is ik_branches,
# and they are ik's names too (ik.branches, ik.one_branch, ik.LIMIT_TOL, ...)
from .ik_branches import (  # noqa: F401
    ABOVE_TIE_MM2,
    ELBOW_SNAP,
    LIMIT_TOL,
    REACH_TOL_MM,
    SHOULDER_SNAP_MM,
    SNAPS,
    WRIST_SINGULAR_SIN,
    branches,
    one_branch,
)
from .kinematics import Kinematics
from .records import NULLTOOL, loc_from_matrix, matrix_from_loc

__all__ = [
    "CONFIG_NAMES",
    "Solutions",
    "config_of",
    "config_words",
    "fit_turns",
    "solve",
    "solve_batch",
]

#: VAL's configuration words.
CONFIG_WORDS = frozenset({"LEFTY", "RIGHTY", "ABOVE", "BELOW", "FLIP", "NOFLIP"})
_TWO_PI = 2.0 * math.pi
_F64 = np.dtype(np.float64)
_PI = math.pi


def _span6(lo: Sequence[float], hi: Sequence[float]) -> bool:
    """True if J6's finite limits span a turn or more: each solution also comes a turn away."""
    return math.isfinite(lo[5] + hi[5]) and hi[5] - lo[5] >= _TWO_PI - LIMIT_TOL


def _lows(lo: Sequence[float]) -> list[float]:
    """The lower limits a turn is fitted from: -pi where a joint has none."""
    return [v if math.isfinite(v) else -_PI for v in lo]


Matrix = list[list[float]]


def _loc_matrix(x: float, y: float, z: float, o: float, a: float, t: float) -> Matrix:
    """The 3x4 [R | p] of a VAL Loc (mm, deg), as nested lists; see ``val.matrix_from_loc``."""
    o, a, t = math.radians(o), math.radians(a), math.radians(t)
    r = oat_rows(math.sin(o), math.cos(o), math.sin(a), math.cos(a), math.sin(t), math.cos(t))
    return [[r[0], r[1], r[2], x], [r[3], r[4], r[5], y], [r[6], r[7], r[8], z]]


def solve(
    T: Sequence[Sequence[float]],
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    flange: float,
    q4_ref: float = 0.0,
    sense: Sequence[float] = (1.0,) * 6,
    lo: Sequence[float] = (-math.inf,) * 6,
    hi: Sequence[float] = (math.inf,) * 6,
) -> tuple[list[tuple[tuple[float, ...], str]], bool, str]:
    """Every solution within [lo, hi] for T6 in the base frame (rows of a 3x4 or 4x4, mm).

    Each joint angle is shifted by whole turns into its limits (with infinite limits, into
    [-pi, pi)); a joint whose range spans more than a turn (J6) yields both turns. Branches
    whose shoulder or elbow angles fit no turn are dropped before their wrists are solved.
    A joint within ``LIMIT_TOL`` of a limit is clipped onto it. At the shoulder and
    elbow singularities rounding is snapped away (``SHOULDER_SNAP_MM``,
    ``ELBOW_SNAP``), so an in-limit pose at a singularity is always found.

    Args:
        T: T6 in the base frame, rows of floats [mm].
        a2: shoulder to elbow [mm].
        a3: the forearm offset [mm].
        d3: the shoulder offset [mm].
        d4: elbow to wrist centre [mm].
        flange: wrist centre to T6 [mm].
        q4_ref: [rad] J4 at the wrist singularity (only J4 + J6 is determined there).
        sense: each joint's sign (+1 right-handed about its axis).
        lo: the lower joint limits [rad].
        hi: the upper joint limits [rad].

    Returns:
        ``(solutions, reachable, why)``: the in-limit solutions as (six floats [rad], VAL's
        configuration words); whether any geometric solution exists regardless of limits;
        and, if none does, why.
    """
    atan2, cos, sin, floor = math.atan2, math.cos, math.sin, math.floor
    tau, inv_tau, eps = _TWO_PI, 1.0 / _TWO_PI, LIMIT_TOL
    lows = _lows(lo)
    span6 = _span6(lo, hi)
    # J1-J3 fitted inline, as _fit_wrists fits the wrist (a call would cost more than a fit)
    l0, l1, l2 = lows[:3]
    h0, h1, h2 = hi[:3]
    s0, s1_, s2_ = sense[:3]
    wrist = (*lows[3:], *hi[3:6], *sense[3:6])  # the wrist's limits and senses, for its fit

    r00, r01, r02, tx = T[0][0], T[0][1], T[0][2], T[0][3]
    r10, r11, r12, ty = T[1][0], T[1][1], T[1][2], T[1][3]
    r20, r21, r22, tz = T[2][0], T[2][1], T[2][2], T[2][3]
    px, py, pz = tx - flange * r02, ty - flange * r12, tz - flange * r22
    r2 = px * px + py * py
    # |p_xy|^2 - d3^2 = 2 d3 (|p_xy| - d3) near the circle: snap a radial distance of rounding
    delta, snap = r2 - d3 * d3, 2.0 * abs(d3) * SHOULDER_SNAP_MM
    if delta < -snap:
        return [], False, _why_inside_offset(r2, d3)
    L2 = a3 * a3 + d4 * d4
    X = math.sqrt(delta) if delta > snap else 0.0
    out: list[tuple[tuple[float, ...], str]] = []
    reachable, why = False, ""
    base = atan2(py, px)
    for arm in (1.0, -1.0):
        u = arm * X
        rho = math.hypot(u, pz)
        K = (u * u + pz * pz + a2 * a2 - L2) / (2.0 * a2)
        if rho < 1e-12 or abs(K) > rho + REACH_TOL_MM:  # beyond reach by more than rounding
            why = _why_beyond_reach(r2 - d3 * d3 + pz * pz, a2, L2)
            continue
        q1 = base - atan2(d3, u)
        gamma = atan2(pz, u)
        c = max(-1.0, min(1.0, K / rho))
        elbows: tuple[float, ...]
        if c >= 1.0 - ELBOW_SNAP:  # stretched: one elbow
            acos_k, elbows = 0.0, (1.0,)
        elif c <= ELBOW_SNAP - 1.0:  # folded back: one elbow
            acos_k, elbows = _PI, (1.0,)
        else:
            acos_k, elbows = math.acos(c), (1.0, -1.0)
        reachable = True
        j1 = q1 * s0
        j1 -= tau * floor((j1 - l0 + eps) * inv_tau)
        if j1 > h0:
            if j1 > h0 + eps:
                continue
            j1 = h0
        elif j1 < l0:
            j1 = l0
        c1, s1 = cos(q1), sin(q1)
        # R1^T R: the target turned back by q1 about Z
        m00, m01, m02 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        m10, m12 = -s1 * r00 + c1 * r10, -s1 * r02 + c1 * r12
        righty = 0 if arm > 0 else RIGHTY_BIT
        for elbow in elbows:
            q2 = -gamma + elbow * acos_k
            c2, s2 = cos(q2), sin(q2)
            du, dw = u - a2 * c2, pz + a2 * s2
            beta = atan2(d4 * du + a3 * dw, d4 * dw - a3 * du)
            j2 = q2 * s1_
            j2 -= tau * floor((j2 - l1 + eps) * inv_tau)
            if j2 > h1:
                if j2 > h1 + eps:
                    continue
                j2 = h1
            elif j2 < l1:
                j2 = l1
            j3 = (beta - q2) * s2_
            j3 -= tau * floor((j3 - l2 + eps) * inv_tau)
            if j3 > h2:
                if j3 > h2 + eps:
                    continue
                j3 = h2
            elif j3 < l2:
                j3 = l2
            # VAL's ABOVE: the elbow above the shoulder-wrist line, seen with the wrist in front
            side = abs(u) * (-a2 * s2) - pz * (arm * a2 * c2)
            code = righty if side > ABOVE_TIE_MM2 else righty + BELOW_BIT
            wrists = _wrists(cos(beta), sin(beta), m00, m01, m02, m10, m12, r20, r21, r22, q4_ref)
            _fit_wrists(wrists, (j1, j2, j3), code, wrist, span6, out)
    return out, reachable, why


def _why_inside_offset(r2: float, d3: float) -> str:
    """Why no arm reaches: the wrist centre, ``r2`` [mm^2] from the J1 axis, inside d3 [mm]."""
    return (
        f"the wrist centre is {math.sqrt(r2):.1f} mm from the J1 axis, inside the "
        f"shoulder offset d3 = {d3} mm"
    )


def _why_beyond_reach(d2: float, a2: float, L2: float) -> str:
    """Why an arm branch does not reach: the wrist centre ``d2`` [mm^2] from the shoulder."""
    return (
        f"the wrist centre is {math.sqrt(d2):.1f} mm from the shoulder; the arm reaches "
        f"{abs(a2 - math.sqrt(L2)):.1f} to {a2 + math.sqrt(L2):.1f} mm"
    )


def _wrists(
    cb: float,
    sb: float,
    m00: float,
    m01: float,
    m02: float,
    m10: float,
    m12: float,
    r20: float,
    r21: float,
    r22: float,
    q4_ref: float,
) -> list[tuple[float, float, float]]:
    """The wrist's (q4, q5, q6) [rad] for one arm branch: W = Ry(beta)^T (R1^T R).

    ``cb``, ``sb`` are cos and sin of beta (J2 + J3), the ``m`` the target turned back by J1,
    the ``r`` its third row. At the singularity (|sin q5| below ``WRIST_SINGULAR_SIN``) only
    q4 + q6 (or q4 - q6) is set, and q4 is ``q4_ref``; elsewhere the wrist and its flip.
    """
    atan2 = math.atan2
    w02 = cb * m02 - sb * r22
    w12 = m12
    w22 = sb * m02 + cb * r22
    s5 = math.hypot(w02, w12)
    if s5 < WRIST_SINGULAR_SIN:
        w00, w10 = cb * m00 - sb * r20, m10
        if w22 > 0:  # J5 = 0: R36 = Rz(q4 + q6)
            return [(q4_ref, 0.0, atan2(w10, w00) - q4_ref)]
        return [(q4_ref, _PI, q4_ref - atan2(-w10, -w00))]  # J5 = 180 deg: Rz(q4 - q6) Ry(180)
    w20, w21 = sb * m00 + cb * r20, sb * m01 + cb * r21
    q4 = atan2(w12, w02)
    q5 = atan2(s5, w22)
    q6 = atan2(w21, -w20)
    return [(q4, q5, q6), (q4 + _PI, -q5, q6 + _PI)]  # and the flipped wrist


def _fit_wrists(
    wrists: list[tuple[float, float, float]],
    arm: tuple[float, float, float],
    code: int,
    wrist: tuple[float, ...],
    span6: bool,
    out: list[tuple[tuple[float, ...], str]],
) -> None:
    """Append each wrist that fits its limits to ``out``, with the arm's fitted J1-J3 [rad].

    Each joint is fitted inline (the turn of sense * v in [low - eps, low + 2 pi), clipped
    onto a limit within ``LIMIT_TOL``, or none); a J6 whose range spans more than a turn
    yields both turns. ``code`` is the arm branch's configuration bits, ``wrist`` J4-J6's lower
    and upper limits [rad] and senses, nine numbers.
    """
    tau, inv_tau, eps, floor = _TWO_PI, 1.0 / _TWO_PI, LIMIT_TOL, math.floor
    l3, l4, l5, h3, h4, h5, s3, s4, s5_ = wrist
    for q4, q5, q6 in wrists:
        j5 = q5 * s4
        j5 -= tau * floor((j5 - l4 + eps) * inv_tau)
        if j5 > h4:
            if j5 > h4 + eps:
                continue
            j5 = h4
        elif j5 < l4:
            j5 = l4
        j4 = q4 * s3
        j4 -= tau * floor((j4 - l3 + eps) * inv_tau)
        if j4 > h3:
            if j4 > h3 + eps:
                continue
            j4 = h3
        elif j4 < l3:
            j4 = l3
        j6 = q6 * s5_
        j6 -= tau * floor((j6 - l5 + eps) * inv_tau)
        if j6 > h5:
            if j6 > h5 + eps:
                continue
            j6 = h5
        elif j6 < l5:
            j6 = l5
        # VAL's FLIP: J5 negative, in the joints' own senses
        words = CONFIG_NAMES[code + FLIP_BIT if j5 < 0 else code]
        out.append(((*arm, j4, j5, j6), words))
        if span6 and j6 + tau <= h5 + eps:  # J6 spans more than a turn
            out.append(((*arm, j4, j5, min(j6 + tau, h5)), words))


class Solutions(list[Any]):
    """IK's solutions of one location, a list, that also says why it is empty.

    Each item is ``(q (six floats) [rad], VAL's configuration words)``.

    Attributes:
        loc: the location asked for, as given.
        reason: with no solution, the :class:`Unreachable` reason ("out of reach", "outside
            joint limits", "configuration not available", "self-collision"); else "".
        detail: with no solution, what failed; else "".
    """

    loc: Any = None
    reason: str = ""
    detail: str = ""

    def none_because(self, reason: str, detail: str) -> Solutions:
        """An empty :class:`Solutions` of the same location, for ``reason`` and ``detail``."""
        out = Solutions()
        out.loc, out.reason, out.detail = self.loc, reason, detail
        return out

    def error(self) -> Unreachable:
        """The :class:`Unreachable` that says why there is no solution (only when empty)."""
        return Unreachable(_describe(self.loc), self.reason, self.detail)

    def first(self) -> tuple[tuple[float, ...], str]:
        """The first (nearest) solution, or raise :meth:`error`."""
        if not self:
            raise self.error()
        return self[0]


def robot_solutions(
    kin: Kinematics, loc: Any, tool: Any, config: str | None, near: Any
) -> Solutions:
    """``Robot.ik``'s work: a TOOL location to its in-limit solutions, filtered and sorted.

    Args:
        kin: the kinematic core (its :class:`~puma_head.kinematics.IKParams` and BASE).
        loc: (6,) [mm, deg] the TOOL location, or a (4, 4) [mm] TOOL in LAB.
        tool: the TOOL transform in force (relative Loc).
        config: VAL's words to keep, or None.
        near: (6,) [rad] to sort by distance from, or None.

    Returns:
        The solutions; when empty, their ``reason`` and ``detail`` say why.
    """
    one = _one_pose(kin, loc, tool)
    q_near = None
    if near is not None:
        q_near = as_array(near, "near", (6,))
        if q_near.ndim != 1:
            raise BadInput(f"near must have shape (6,), got {q_near.shape}")
    if config is not None and not isinstance(config, str):
        raise BadInput(f"config must be a string of VAL words, got {type(config).__name__}")
    want = set(config.upper().split()) if config else None
    if want and want - CONFIG_WORDS:
        raise BadInput(
            f"unknown VAL configuration word(s) {sorted(want - CONFIG_WORDS)}; use "
            "LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP"
        )
    a2, a3, d3, d4, flange, sense, lower, upper = kin.ik_params
    q4_ref = 0.0 if q_near is None else float(q_near[3]) * sense[3]
    found, T = None, None
    if one is not None:  # a bare Loc: the kernel makes its matrix itself
        found = _compiled_one(one[0], one[1], kin.ik_params, q4_ref)
    elif (kernel := _kernels.ik_one()) is not None:  # a matrix, a TOOL or a BASE: T6's rows
        T = _t6_target(kin, loc, tool)
        found = _compiled_one(kernel, np.array(T[:3]).ravel(), kin.ik_params, q4_ref)
    if found is not None:  # the compiled solver's, as solve's (its reasons are solve's)
        sols = [(tuple(q), CONFIG_NAMES[c]) for q, c in zip(*(a.tolist() for a in found))]
        reachable = True
    else:
        T = _t6_target(kin, loc, tool) if T is None else T
        sols, reachable, why = solve(T, a2, a3, d3, d4, flange, q4_ref, sense, lower, upper)
    out = Solutions()
    out.loc = loc
    if not reachable:
        return out.none_because("out of reach", why)
    if not sols:
        return out.none_because(
            "outside joint limits", "a solution exists, but none within the limits"
        )
    if want:
        sols = [s for s in sols if want <= set(s[1].split())]
        if not sols:
            return out.none_because(
                "configuration not available", f"no in-limit solution is {config}"
            )
    if q_near is not None:
        qn = q_near.tolist()
        sols.sort(key=lambda s: sum((a - b) ** 2 for a, b in zip(s[0], qn)))
    out.extend(sols)
    return out


def config_of(q: Any, robot: Kinematics | None = None) -> Any:
    """VAL's configuration words of arm joints ``q``, from sign tests (no IK is solved).

    The same words :func:`solve` gives the solution ``q``: LEFTY when the wrist centre is on
    the +X side of link 1 (X1 > 0, the module docstring's X1), ABOVE when the elbow is above
    the shoulder-wrist line as :func:`solve` decides it, FLIP when J5 < 0.

    Args:
        q: (6,) or (N, 6) [rad] arm joints, in the joints' own senses.
        robot: the arm (its lengths and senses, e.g. a ``Robot``); default the Puma 560's.
            Give it for the puma761: ABOVE and LEFTY depend on the lengths.

    Returns:
        ``"LEFTY ABOVE NOFLIP"`` and the like for (6,); an (N,) array of them for (N, 6).

    Raises:
        BadInput: not (6,) or (N, 6), or not finite.
    """
    a = as_array(q, "q", (6,))
    p = (robot or _default_kinematics()).ik_params
    g = a * np.asarray(p.sense)  # the solver's right-handed angles
    q2, q3 = g[..., 1], g[..., 2]
    s2, c2 = np.sin(q2), np.cos(q2)
    s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
    u = p.a2 * c2 - p.a3 * c23 + p.d4 * s23  # X1: the wrist centre along link 1's x
    pz = -p.a2 * s2 + p.a3 * s23 + p.d4 * c23  # Z1
    if a.ndim == 1:  # one set of joints: the same tests in scalars (8 us, against 25)
        arm1 = 1.0 if u >= 0.0 else -1.0
        side1 = abs(u) * (-p.a2 * s2) - pz * (arm1 * p.a2 * c2)
        flip = FLIP_BIT if a[4] < 0 else 0
        return CONFIG_NAMES[
            (RIGHTY_BIT if arm1 < 0 else 0) + (0 if side1 > ABOVE_TIE_MM2 else BELOW_BIT) + flip
        ]
    arm = np.where(u >= 0.0, 1.0, -1.0)
    side = np.abs(u) * (-p.a2 * s2) - pz * (arm * p.a2 * c2)  # as solve() decides ABOVE
    code = (
        np.where(arm < 0, RIGHTY_BIT, 0)
        + np.where(side > ABOVE_TIE_MM2, 0, BELOW_BIT)
        + np.where(a[..., 4] < 0, FLIP_BIT, 0)
    )
    words = config_words(code)
    return str(words) if a.ndim == 1 else words


@functools.cache
def _default_kinematics() -> Kinematics:
    """The bare Puma 560, made once, for :func:`config_of` without a robot."""
    return Kinematics("puma560", head=False)


def _describe(loc: Any) -> Any:
    """A location for a message: a Loc as it is, a (4, 4) as the Loc it is."""
    if isinstance(loc, np.ndarray) and loc.shape == (4, 4):
        try:
            return loc_from_matrix(loc)
        except BadInput:
            return "matrix"
    return loc


_NULLTOOL = tuple(NULLTOOL)


def _is_nulltool(tool: Any) -> bool:
    """True if ``tool`` is VAL's NULLTOOL, (0, 0, 0, 90, -90, 0), exactly: the identity."""
    if isinstance(tool, tuple):
        return tool == _NULLTOOL
    return isinstance(tool, np.ndarray) and tool.shape == (6,) and tuple(tool.tolist()) == _NULLTOOL


def _t6_target(kin: Kinematics, loc: Any, tool: Any) -> Any:
    """T6 in the Puma's base frame (rows of floats, mm) for a TOOL location and tool."""
    T_lab_tool: Any
    plain = type(loc) is np.ndarray and loc.shape == (6,) and loc.dtype is _F64
    if plain or (isinstance(loc, tuple) and len(loc) == 6):  # a Loc: the scalar fast path
        try:
            x, y, z, o, a_, t = loc.tolist() if plain else (float(v) for v in loc)
        except (TypeError, ValueError):
            raise BadInput(f"loc must be six numbers, got {loc!r}") from None
        if not math.isfinite(x + y + z + o + a_ + t):
            raise BadInput(f"loc must be finite, got {loc}")
        T_lab_tool = _loc_matrix(x, y, z, o, a_, t)
    else:
        a = np.asarray(loc, dtype=np.float64)
        if a.shape == (4, 4):
            T_lab_tool = as_array(a, "loc", (4, 4))
            check_rigid(T_lab_tool, "loc")
            T_lab_tool = T_lab_tool.tolist()
        elif a.shape == (6,):
            T_lab_tool = _loc_matrix(*as_array(a, "loc", (6,)).tolist())
        else:
            raise BadInput(f"loc must be a Loc (6,) or a matrix (4, 4), got shape {a.shape}")
    if kin.base_is_identity and _is_nulltool(tool):
        return T_lab_tool
    T_t6_tool = matrix_from_loc(tool)
    if T_t6_tool.ndim != 2:
        raise BadInput(f"tool must be one Loc of shape (6,), got {np.shape(tool)}")
    M = np.eye(4)
    M[:3] = np.asarray(T_lab_tool)[:3]
    return _to_t6(kin, M, T_t6_tool).tolist()


#: Each IKParams' (30,) packing for the compiled one-pose kernel, by id (the entry holds the
#: IKParams, so the id stays its own)
_PACKED: dict[int, tuple[Any, np.ndarray]] = {}


def _packed(p: Any) -> np.ndarray:
    """:func:`_kernels.ik_one`'s ``params`` of an :class:`IKParams`, made once."""
    hit = _PACKED.get(id(p))
    if hit is not None and hit[0] is p:
        return hit[1]
    lo, hi = p.lower, p.upper
    packed = np.array([*p.lengths, *SNAPS, *p.sense, *_lows(lo), *hi, float(_span6(lo, hi))])
    _PACKED[id(p)] = (p, packed)
    return packed


def _one_pose(kin: Kinematics, loc: Any, tool: Any) -> tuple[Any, np.ndarray] | None:
    """(the compiled one-pose kernel, the Loc as a float64 (6,)), or None.

    The kernel answers a (6,) Loc (an array or a tuple) with NULLTOOL and no BASE, once
    numba is loaded.
    """
    kernel = _kernels.ik_one()
    if kernel is None or not (kin.base_is_identity and _is_nulltool(tool)):
        return None
    if type(loc) is np.ndarray and loc.shape == (6,) and loc.dtype is _F64:
        return kernel, loc
    if isinstance(loc, tuple) and len(loc) == 6:
        try:
            return kernel, np.array(loc, dtype=np.float64)
        except (TypeError, ValueError):
            return None
    return None


def _compiled_one(
    kernel: Any, pose: np.ndarray, p: Any, q4_ref: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """The kernel's in-limit solutions (k, 6) [rad] and codes (k,), or None for none."""
    q = np.empty((16, 6))
    codes = np.empty(16, dtype=np.uint8)
    n = kernel(pose, _packed(p), q4_ref, q, codes)
    return (q[:n], codes[:n]) if n > 0 else None


def compiled_q(kin: Kinematics, loc: Any, tool: Any) -> np.ndarray | None:
    """``Robot.ik``'s compiled path: (k, 6) [rad], or None where the Python path answers.

    Taken for a (6,) Loc (a float64 array or a tuple) with NULLTOOL and no BASE, once numba
    is loaded in the process (:func:`_kernels.ik_one`): 2.5 us against 18 us. Everything
    else (a matrix, a TOOL or BASE, no solution, NaN or inf) returns None, and the caller's
    :func:`robot_solutions` answers, with its checks and reasons. The solutions are
    :func:`solve`'s, in its order (tested to 1e-12 rad on every edge family).
    """
    one = _one_pose(kin, loc, tool)
    if one is None:
        return None
    found = _compiled_one(one[0], one[1], kin.ik_params, 0.0)
    return None if found is None else found[0]


# ---------------------------------------------------------------------------- many poses
#: Bits of a configuration code (:func:`solve_batch`): set = RIGHTY, BELOW, FLIP.
RIGHTY_BIT, BELOW_BIT, FLIP_BIT = 1, 2, 4
#: The words of each configuration code 0..7, as :func:`solve` spells them.
CONFIG_NAMES = tuple(
    f"{'RIGHTY' if c & RIGHTY_BIT else 'LEFTY'} {'BELOW' if c & BELOW_BIT else 'ABOVE'} "
    f"{'FLIP' if c & FLIP_BIT else 'NOFLIP'}"
    for c in range(8)
)


def config_words(codes: Any) -> np.ndarray:
    """VAL's configuration words of configuration codes (any shape of ints 0..7), as strings.

    No units: codes from :meth:`Robot.ik_batch` with ``configs=True``.
    """
    return np.asarray(CONFIG_NAMES)[np.asarray(codes, dtype=np.intp)]


def fit_turns(
    q: np.ndarray,
    exists: np.ndarray,
    lo: Sequence[float] = (-math.inf,) * 6,
    hi: Sequence[float] = (math.inf,) * 6,
) -> tuple[np.ndarray, np.ndarray]:
    """Shift each joint by whole turns into [lo, hi], as :func:`solve` does, slot by slot.

    Args:
        q: (N, 8, 6) [rad] from :func:`~puma_head.ik_branches.branches`.
        exists: (N, 8) from :func:`~puma_head.ik_branches.branches`.
        lo: (6,) [rad] the lower joint limits.
        hi: (6,) [rad] the upper joint limits.

    Returns:
        ``(q, valid)``: (N, K, 6) [rad] and (N, K), where K = 16 if J6 spans more than a turn
        (slot ``2 b`` is branch b, slot ``2 b + 1`` the same a turn of J6 later), else K = 8.
        A slot that is not valid holds NaN.
    """
    tau, eps = _TWO_PI, LIMIT_TOL
    low = np.array(_lows(lo))
    high = np.asarray(hi, dtype=np.float64)
    w = q - tau * np.floor((q - low + eps) * (1.0 / tau))
    over, under = w > high, w < low
    valid = exists & ~np.any(over & (w > high + eps), axis=-1)
    w = np.where(over, high, np.where(under, low, w))
    if not _span6(lo, hi):
        return np.where(valid[..., None], w, np.nan), valid
    n = q.shape[0]
    out = np.full((n, 8, 2, 6), np.nan)
    ok = np.empty((n, 8, 2), dtype=bool)
    ok[:, :, 0] = valid
    out[:, :, 0] = np.where(valid[..., None], w, np.nan)
    j6 = w[..., 5]
    ok[:, :, 1] = valid & (j6 + tau <= high[5] + eps)
    out[:, :, 1, :5] = np.where(ok[:, :, 1, None], w[..., :5], np.nan)
    out[:, :, 1, 5] = np.where(ok[:, :, 1], np.minimum(j6 + tau, high[5]), np.nan)
    return out.reshape(n, 16, 6), ok.reshape(n, 16)


def solve_batch(
    T: np.ndarray,
    a2: float,
    a3: float,
    d3: float,
    d4: float,
    flange: float,
    sense: Sequence[float] = (1.0,) * 6,
    lo: Sequence[float] = (-math.inf,) * 6,
    hi: Sequence[float] = (math.inf,) * 6,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every in-limit solution of N T6 poses: :func:`solve` element-wise, in its order.

    Worked in cache-sized blocks (a loop over N / 16384 blocks, none over poses).

    Args:
        T: (N, 3 or 4, 4) T6 in the arm's base frame [mm].
        a2: shoulder to elbow [mm].
        a3: the forearm offset [mm].
        d3: the shoulder offset [mm].
        d4: elbow to wrist centre [mm].
        flange: wrist centre to T6 [mm].
        sense: each joint's sign.
        lo: (6,) [rad] the lower joint limits.
        hi: (6,) [rad] the upper joint limits.

    Returns:
        ``(q, valid, config)``: (N, K, 6) [rad] (NaN where not valid), (N, K) bool, and
        (N, K) uint8 configuration codes (:data:`CONFIG_NAMES`; 0 where not valid). The
        valid slots of a row, in slot order, are :func:`solve`'s solutions in its order, with
        J4 = 0 at the wrist singularity.
    """
    n = T.shape[0]
    if _kernels.enabled(n):
        return _compiled(T, (a2, a3, d3, d4, flange), sense, lo, hi)[:3]
    span6 = _span6(lo, hi)
    k = 16 if span6 else 8
    q = np.empty((n, k, 6))
    valid = np.empty((n, k), dtype=bool)
    config = np.empty((n, k), dtype=np.uint8)
    rep = 2 if span6 else 1
    righty = np.repeat(np.arange(8) >= 4, rep)
    for s in blocks(n):
        raw, exists, below = branches(T[s], a2, a3, d3, d4, flange, sense)
        q[s], valid[s] = fit_turns(raw, exists, lo, hi)
        code = np.where(np.repeat(below, rep, axis=1), BELOW_BIT, 0) + np.where(
            righty, RIGHTY_BIT, 0
        )
        flip = q[s][..., 4] < 0  # NaN (not valid) compares False
        config[s] = np.where(valid[s], code + np.where(flip, FLIP_BIT, 0), 0)
    return q, valid, config


def _compiled(
    T: np.ndarray, geo: tuple[float, ...], sense: Sequence[float], lo: Any, hi: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The numba solver: ``(q, valid, config, rigidity errors (N, 3))``."""
    return _kernels.ik(T, geo, SNAPS, sense, _lows(lo), hi, _span6(lo, hi))


def _t6_targets(kin: Kinematics, locs: Any, tool: Any, defer: bool) -> tuple[np.ndarray, bool]:
    """T6 in the arm's base frame (N, 4, 4) [mm] for N TOOL locations in LAB, checked.

    With ``defer``, TOOL matrices that are already T6 (NULLTOOL, no base) are left unchecked
    for the compiled solver to measure in its own pass (a separate check costs 60 ms per
    million with numba, 0.37 s with numpy): ``(T, unchecked)``.

    Raises:
        BadInput: a wrong shape, NaN or inf; NotRigid: a matrix that is not a rigid motion.
    """
    a = np.asarray(locs) if not isinstance(locs, np.ndarray) else locs
    matrices = a.ndim == 3 and a.shape[1:] == (4, 4)
    if a.ndim == 2 and a.shape[1] == 6:
        T = matrix_from_loc(as_array(a, "locs", (6,)))
    elif matrices:
        T = as_array(a, "locs", (4, 4))
    else:
        raise BadInput(
            f"locs must be Locs (N, 6) [mm, deg] or matrices (N, 4, 4) [mm], got shape {a.shape}"
        )
    T_t6_tool = matrix_from_loc(tool)
    if T_t6_tool.ndim != 2:
        raise BadInput(f"tool must be one Loc of shape (6,), got {np.shape(tool)}")
    # NULLTOOL itself, not its matrix: matrix_from_loc(NULLTOOL) has entries of 6e-17, so a
    # test of the matrix against the identity never held, and this path was never taken
    if kin.base_is_identity and _is_nulltool(tool):
        if matrices and not defer:
            check_rigid(T, "locs")
        return T, matrices and defer
    if matrices:
        check_rigid(T, "locs")
    return _to_t6(kin, T, T_t6_tool), False


def _to_t6(kin: Kinematics, T_lab_tool: np.ndarray, T_t6_tool: np.ndarray) -> np.ndarray:
    """T6 in the arm's base frame, (..., 4, 4) [mm], of rigid TOOL poses (..., 4, 4) in LAB.

    BASE undone on the left, the TOOL transform (4, 4) [mm] on the right; not checked.
    """
    return np.asarray(kin.base_inv @ T_lab_tool @ invert(T_t6_tool))


def robot_batch(
    kin: Kinematics, locs: Any, tool: Any = NULLTOOL
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Robot.ik_batch``'s work: N TOOL locations to every in-limit solution of each.

    With numba, TOOL matrices are checked rigid by the compiled solver in the same pass
    (with the same errors as every other check: :class:`~puma_head.exceptions.NotRigid`
    with the measured error).

    Returns:
        ``(q (N, K, 6) [rad], valid (N, K), config (N, K) uint8)``; see :func:`solve_batch`.
    """
    T, unchecked = _t6_targets(kin, locs, tool, defer=_kernels.enabled(len(locs)))
    p = kin.ik_params
    args, lo, hi = p.lengths, p.lower, p.upper
    if not unchecked:
        return solve_batch(T, *args, p.sense, lo, hi)
    q, valid, config, rigid = _compiled(T, args, p.sense, lo, hi)
    raise_if_not_rigid("locs", tuple(float(v) for v in rigid.max(axis=0)))  # type: ignore[arg-type]
    return q, valid, config
