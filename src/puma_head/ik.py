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

import math
from collections.abc import Sequence

__all__ = ["WRIST_SINGULAR_SIN", "expand", "loc_matrix", "solve"]

#: Below this |sin J5| the wrist is singular: only J4 + J6 (or J4 - J6) is determined.
WRIST_SINGULAR_SIN = 1e-9
_TWO_PI = 2.0 * math.pi
_PI = math.pi

Matrix = list[list[float]]


def loc_matrix(x: float, y: float, z: float, o: float, a: float, t: float) -> Matrix:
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
) -> tuple[list[tuple[list[float], str]], str]:
    """Every geometric solution for T6 in the base frame (rows of a 3x4 or 4x4, mm).

    Returns:
        ``([(q, config), ...], why)``: q as six floats [rad] (any turn; :func:`expand` puts
        them within the limits), VAL's configuration words, and, if there is no solution, why.
    """
    r00, r01, r02, tx = T[0][0], T[0][1], T[0][2], T[0][3]
    r10, r11, r12, ty = T[1][0], T[1][1], T[1][2], T[1][3]
    r20, r21, r22, tz = T[2][0], T[2][1], T[2][2], T[2][3]
    px, py, pz = tx - flange * r02, ty - flange * r12, tz - flange * r22
    r2 = px * px + py * py
    if r2 < d3 * d3 - 1e-9:
        return [], (
            f"the wrist centre is {math.sqrt(r2):.1f} mm from the J1 axis, inside the "
            f"shoulder offset d3 = {d3} mm"
        )
    L2 = a3 * a3 + d4 * d4
    X = math.sqrt(max(r2 - d3 * d3, 0.0))
    out: list[tuple[list[float], str]] = []
    why = ""
    base = math.atan2(py, px)
    for arm in (1.0, -1.0):
        u = arm * X
        q1 = base - math.atan2(d3, u)
        rho = math.hypot(u, pz)
        K = (u * u + pz * pz + a2 * a2 - L2) / (2.0 * a2)
        if rho < 1e-12 or abs(K) > rho * (1.0 + 1e-12):
            why = (
                f"the wrist centre is {math.sqrt(r2 - d3 * d3 + pz * pz):.1f} mm from the "
                f"shoulder; the arm reaches {abs(a2 - math.sqrt(L2)):.1f} to "
                f"{a2 + math.sqrt(L2):.1f} mm"
            )
            continue
        gamma = math.atan2(pz, u)
        acos_k = math.acos(max(-1.0, min(1.0, K / rho)))
        c1, s1 = math.cos(q1), math.sin(q1)
        # R1^T R: rotate the target back by q1 about Z
        m00, m01, m02 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        m10, m12 = -s1 * r00 + c1 * r10, -s1 * r02 + c1 * r12
        # stretched or folded (acos_k = 0): the two elbow branches are one solution
        for elbow in (1.0, -1.0) if acos_k > 1e-12 else (1.0,):
            q2 = -gamma + elbow * acos_k
            c2, s2 = math.cos(q2), math.sin(q2)
            du, dw = u - a2 * c2, pz + a2 * s2
            beta = math.atan2(d4 * du + a3 * dw, d4 * dw - a3 * du)
            q3 = beta - q2
            # VAL's ABOVE: the elbow above the shoulder-wrist line, seen with the wrist in front
            above = (abs(u) * (-a2 * s2) - pz * (arm * a2 * c2)) > 0.0
            cb, sb = math.cos(beta), math.sin(beta)
            # W = Ry(beta)^T (R1^T R) = Rz(q4) Ry(q5) Rz(q6)
            w02 = cb * m02 - sb * r22
            w12 = m12
            w22 = sb * m02 + cb * r22
            w20 = sb * m00 + cb * r20
            w21 = sb * m01 + cb * r21
            s5 = math.hypot(w02, w12)
            shoulder = "LEFTY" if arm > 0 else "RIGHTY"
            elbow_word = "ABOVE" if above else "BELOW"
            if s5 < WRIST_SINGULAR_SIN:
                w00 = cb * m00 - sb * r20
                w10 = m10
                q4 = q4_ref
                if w22 > 0:  # J5 = 0: R36 = Rz(q4 + q6)
                    q5, q6 = 0.0, math.atan2(w10, w00) - q4
                else:  # J5 = 180 deg: R36 = Rz(q4 - q6) Ry(180)
                    q5, q6 = _PI, q4 - math.atan2(-w10, -w00)
                out.append(([q1, q2, q3, q4, q5, q6], f"{shoulder} {elbow_word} NOFLIP"))
                continue
            for sgn in (1.0, -1.0):
                q5 = math.atan2(sgn * s5, w22)
                q4 = math.atan2(sgn * w12, sgn * w02)
                q6 = math.atan2(sgn * w21, -sgn * w20)
                flip = "FLIP" if q5 < 0 else "NOFLIP"
                out.append(([q1, q2, q3, q4, q5, q6], f"{shoulder} {elbow_word} {flip}"))
    return out, why


def expand(
    raw: list[tuple[list[float], str]],
    sense: Sequence[float],
    lo: Sequence[float],
    hi: Sequence[float],
) -> list[tuple[tuple[float, ...], str]]:
    """Apply joint senses and every 2 pi shift that lands within [lo, hi] (at most two turns)."""
    out: list[tuple[tuple[float, ...], str]] = []
    wide = [i for i in range(6) if hi[i] - lo[i] >= _TWO_PI - 1e-12]
    tau = _TWO_PI
    for q, words in raw:
        first = []
        for i in range(6):
            low = lo[i]
            w = low + (q[i] * sense[i] - low) % tau  # the smallest shift at or above lo
            if w - tau >= low - 1e-12:  # a hair below lo
                w = low
            if w > hi[i]:
                if w > hi[i] + 1e-12:
                    break
                w = hi[i]
            first.append(w)
        else:
            combos = [tuple(first)]
            for i in wide:  # joints spanning more than a turn (J6) have a second shift
                v = first[i] + tau
                if v <= hi[i] + 1e-12:
                    v = v if v <= hi[i] else hi[i]
                    combos += [c[:i] + (v,) + c[i + 1 :] for c in combos]
            out.extend((c, words) for c in combos)
    return out
