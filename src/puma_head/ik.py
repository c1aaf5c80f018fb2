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
from .exceptions import BadInput, Unreachable
from .kinematics import Kinematics
from .records import NULLTOOL, loc_from_matrix, matrix_from_loc

__all__ = [
    "CONFIG_NAMES",
    "Solutions",
    "branches",
    "config_of",
    "config_words",
    "fit_turns",
    "one_branch",
    "solve",
    "solve_batch",
]

#: Below this |sin J5| the wrist is singular: only J4 + J6 (or J4 - J6) is determined.
WRIST_SINGULAR_SIN = 1e-9
#: VAL's configuration words.
CONFIG_WORDS = frozenset({"LEFTY", "RIGHTY", "ABOVE", "BELOW", "FLIP", "NOFLIP"})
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
_TWO_PI = 2.0 * math.pi
_F64 = np.dtype(np.float64)
_PI = math.pi
#: The tolerances above, in the order the compiled solver takes them.
_SNAPS = (SHOULDER_SNAP_MM, REACH_TOL_MM, ELBOW_SNAP, WRIST_SINGULAR_SIN, LIMIT_TOL, ABOVE_TIE_MM2)
_SNAPS_ARRAY = np.array(_SNAPS)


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
    so, co, sa, ca, st, ct = (
        math.sin(o),
        math.cos(o),
        math.sin(a),
        math.cos(a),
        math.sin(t),
        math.cos(t),
    )
    return [
        [co * st - so * sa * ct, co * ct + so * sa * st, so * ca, x],
        [so * st + co * sa * ct, so * ct - co * sa * st, -co * ca, y],
        [-ca * ct, ca * st, -sa, z],
    ]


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
    # each joint is fitted inline, as: the turn of sense * v in [low - eps, low + 2 pi),
    # clipped onto a limit within eps, or none (IK's hot path: a call costs more than a fit)
    l0, l1, l2, l3, l4, l5 = lows
    h0, h1, h2, h3, h4, h5 = hi
    s0, s1_, s2_, s3, s4, s5_ = sense

    r00, r01, r02, tx = T[0][0], T[0][1], T[0][2], T[0][3]
    r10, r11, r12, ty = T[1][0], T[1][1], T[1][2], T[1][3]
    r20, r21, r22, tz = T[2][0], T[2][1], T[2][2], T[2][3]
    px, py, pz = tx - flange * r02, ty - flange * r12, tz - flange * r22
    r2 = px * px + py * py
    # |p_xy|^2 - d3^2 = 2 d3 (|p_xy| - d3) near the circle: snap a radial distance of rounding
    delta, snap = r2 - d3 * d3, 2.0 * abs(d3) * SHOULDER_SNAP_MM
    if delta < -snap:
        why = (
            f"the wrist centre is {math.sqrt(r2):.1f} mm from the J1 axis, inside the "
            f"shoulder offset d3 = {d3} mm"
        )
        return [], False, why
    L2 = a3 * a3 + d4 * d4
    X = math.sqrt(delta) if delta > snap else 0.0
    out: list[tuple[tuple[float, ...], str]] = []
    reachable = False
    why = ""
    base = atan2(py, px)
    for arm in (1.0, -1.0):
        u = arm * X
        rho = math.hypot(u, pz)
        K = (u * u + pz * pz + a2 * a2 - L2) / (2.0 * a2)
        if rho < 1e-12 or abs(K) > rho + REACH_TOL_MM:  # beyond reach by more than rounding
            why = (
                f"the wrist centre is {math.sqrt(r2 - d3 * d3 + pz * pz):.1f} mm from the "
                f"shoulder; the arm reaches {abs(a2 - math.sqrt(L2)):.1f} to "
                f"{a2 + math.sqrt(L2):.1f} mm"
            )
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
            cb, sb = cos(beta), sin(beta)
            # W = Ry(beta)^T (R1^T R) = Rz(q4) Ry(q5) Rz(q6)
            w02 = cb * m02 - sb * r22
            w12 = m12
            w22 = sb * m02 + cb * r22
            s5 = math.hypot(w02, w12)
            if s5 < WRIST_SINGULAR_SIN:
                w00, w10 = cb * m00 - sb * r20, m10
                if w22 > 0:  # J5 = 0: R36 = Rz(q4 + q6)
                    wrists = [(q4_ref, 0.0, atan2(w10, w00) - q4_ref)]
                else:  # J5 = 180 deg: R36 = Rz(q4 - q6) Ry(180)
                    wrists = [(q4_ref, _PI, q4_ref - atan2(-w10, -w00))]
            else:
                w20, w21 = sb * m00 + cb * r20, sb * m01 + cb * r21
                q4 = atan2(w12, w02)
                q5 = atan2(s5, w22)
                q6 = atan2(w21, -w20)
                # the flipped wrist: (q4 + pi, -q5, q6 + pi)
                wrists = [(q4, q5, q6), (q4 + _PI, -q5, q6 + _PI)]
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
                out.append(((j1, j2, j3, j4, j5, j6), words))
                if span6 and j6 + tau <= h5 + eps:  # J6 spans more than a turn
                    out.append(((j1, j2, j3, j4, j5, min(j6 + tau, h5)), words))
    return out, reachable, why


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
    found = None if one is None else _compiled_one(one[0], one[1], kin.ik_params, q4_ref)
    if found is not None:  # the compiled solver's, as solve's (its reasons are solve's)
        sols = [(tuple(q), CONFIG_NAMES[c]) for q, c in zip(*(a.tolist() for a in found))]
        reachable = True
    else:
        T = _t6_target(kin, loc, tool)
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
    packed = np.array([*p.lengths, *_SNAPS, *p.sense, *_lows(lo), *hi, float(_span6(lo, hi))])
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

    The same arithmetic as :func:`solve`, element-wise over the batch: branch
    ``b = 4 * (RIGHTY) + 2 * (elbow down) + (flipped wrist)``, in :func:`solve`'s order. At the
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
    if b == -1:  # every branch, (N, 8, 6) and (N, 8): a path's start picks its own
        if kernel is None:
            raw, ok, _ = branches(T, a2, a3, d3, d4, flange, sense)
            return raw, ok
        each = [one_branch(T, a2, a3, d3, d4, flange, sense, k) for k in range(8)]
        return np.stack([e[0] for e in each], axis=1), np.stack([e[1] for e in each], axis=1)
    if kernel is not None:
        q = np.empty((n, 6))
        exists = np.empty(n, dtype=bool)
        geo = np.array([a2, a3, d3, d4, flange], dtype=np.float64)
        kernel(
            np.ascontiguousarray(T, dtype=np.float64), geo, _SNAPS_ARRAY,
            np.asarray(sense, dtype=np.float64), int(b), q, exists,
        )  # fmt: skip
        return q, exists
    q = np.empty((n, 6))
    exists = np.empty(n, dtype=bool)
    for blk in blocks(n):  # a long path's 200 000 poses took 0.85 s whole, 0.56 s in blocks
        raw, ok, _ = branches(T[blk], a2, a3, d3, d4, flange, sense, only=b)
        q[blk], exists[blk] = raw[:, b], ok[:, b]
    return q, exists


def fit_turns(
    q: np.ndarray,
    exists: np.ndarray,
    lo: Sequence[float] = (-math.inf,) * 6,
    hi: Sequence[float] = (math.inf,) * 6,
) -> tuple[np.ndarray, np.ndarray]:
    """Shift each joint by whole turns into [lo, hi], as :func:`solve` does, slot by slot.

    Args:
        q: (N, 8, 6) [rad] from :func:`branches`.
        exists: (N, 8) from :func:`branches`.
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
    return _kernels.ik(T, geo, _SNAPS, sense, _lows(lo), hi, _span6(lo, hi))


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
