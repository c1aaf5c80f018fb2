"""Dynamics on Pinocchio (RNEA, CRBA, ABA) with the Puma 560's published parameters.

The links' masses, centres of mass and inertias are in the URDF (from ``dynamics.links`` of
``urdf/config/<arm>.yaml``: Armstrong, Khatib & Burdick 1986, as roboticstoolbox's
``Puma560`` tabulates them). The motors are joint-side here, as roboticstoolbox reflects them:

- armature (``model.armature``): Jm G^2;
- friction: viscous B G^2 qd plus Coulomb |G| Tc+ (qd > 0) or |G| Tc- (qd < 0).

Every function takes full generalised vectors of length ``model.nq`` (6 for the bare arm; 9 with
the head: j1..j6, altitude, azimuth_left, azimuth_right) in SI: rad, rad/s, rad/s^2, N m.
Gravity is 9.81 m/s^2 along LAB -Z. The head's motors are not modelled (no armature, no
friction).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from . import _kernels
from ._checks import as_array
from .exceptions import BadInput
from .kinematics import Kinematics, Motors, motor_parameters

__all__ = [
    "Motors",
    "forward_dynamics",
    "friction",
    "gravity",
    "inverse_dynamics",
    "mass_matrix",
    "motor_parameters",
    "set_payload",
]


def _vec(robot: Kinematics, x: Any, name: str) -> np.ndarray:
    n = robot.model.nq
    if np.shape(x) != (n,):
        raise BadInput(
            f"{name} must have shape ({n},): the full generalised vector "
            f"({', '.join(robot.joint_names)}), got {np.shape(x)}"
        )
    return as_array(x, name, (n,))


_F64 = np.dtype(np.float64)
_ND = np.ndarray
# Pinocchio's calls and math.isfinite as module globals: the fast paths' lookups are one
# dictionary probe each, not an attribute of a module as well
_GRAVITY, _CRBA, _RNEA = pin.computeGeneralizedGravity, pin.crba, pin.rnea
_isfinite = math.isfinite


def _plain3(shape: tuple[int], x: Any, v: Any, a: Any) -> bool:
    """True for three float64 arrays of ``shape``: a fast path, checked through its output.

    One expression: a generator over the three costs 0.5 us.
    """
    return (
        type(x) is type(v) is type(a) is _ND
        and x.shape == v.shape == a.shape == shape
        and x.dtype is v.dtype is a.dtype is _F64
    )


def _checked(robot: Kinematics, out: np.ndarray, probe: float, args: Any) -> np.ndarray:
    """``out`` if ``probe`` (one of its entries, or their sum) is finite; else say why not.

    The fast paths check their inputs through the result: a NaN or inf in any slot of any
    argument makes every term that depends on it NaN (``0 * inf`` is NaN too), and each
    probe depends on every slot (tested slot by slot, for each preset and the head). Then the
    slow check names the argument; finite arguments whose result overflows are refused too.
    """
    if math.isfinite(probe):
        return out
    for name, x in args:
        _vec(robot, x, name)
    raise BadInput(f"the result overflows (not finite) for finite {', '.join(n for n, _ in args)}")


def _pin_copies() -> bool:
    """Whether Pinocchio's Python ``rnea``, ``crba``, ... return new arrays (4.x does).

    If a version returned a view of ``Data``, the next call would overwrite a result that a
    caller kept; then every result is copied.
    """
    model = pin.Model()
    model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j")
    data = model.createData()
    first = pin.computeGeneralizedGravity(model, data, np.zeros(1))
    return not np.shares_memory(first, pin.computeGeneralizedGravity(model, data, np.zeros(1)))


_PIN_COPIES = _pin_copies()  # once, at import (20 us)


def _own(x: np.ndarray) -> np.ndarray:
    return x if _PIN_COPIES else x.copy()


def _friction(robot: Kinematics, qd: np.ndarray, tau: Any = None) -> tuple[np.ndarray, float]:
    """The friction torques (nv,) at checked rates ``qd`` (plus ``tau``), and their sum.

    The torques are a new array; a NaN or inf anywhere makes the sum so (the fast paths'
    check).

    One compiled loop (0.3 us) once numba is loaded in the process (:func:`_kernels.friction`);
    else scalar Python, which beats numpy's per-call cost on six or nine numbers (1 us, against
    3.4 us for two wheres, a compare and a product). Both add in the same order, so they agree
    to the bit.
    """
    out = np.zeros(len(qd)) if tau is None else _own(tau)
    kernel = _kernels.friction()
    if kernel is not None:
        return out, kernel(out, qd, robot.motors.friction_array)
    visc, pos, neg = robot.motors.friction_terms
    rows = [
        t + b * w + (p if w > 0.0 else (c if w < 0.0 else 0.0))  # Tc+ forward, Tc- back
        for t, b, p, c, w in zip(out.tolist(), visc, pos, neg, qd.tolist())
    ]
    return np.array(rows), sum(rows)


def friction(robot: Kinematics, v: Any) -> np.ndarray:
    """(nv,) [N m] the torque that friction takes at joint rates ``v`` (nv,) [rad/s].

    Viscous B G^2 v plus Coulomb |G| Tc+ for v > 0, |G| Tc- (negative) for v < 0, and none at
    rest: the torque a motor must add to move at ``v``, as roboticstoolbox's ``friction``
    with its sign reversed.
    """
    return _friction(robot, _vec(robot, v, "v"))[0]


def gravity(robot: Kinematics, x: Any) -> np.ndarray:
    """(nv,) [N m] the torques that hold ``x`` (nq,) [rad] against gravity."""
    # the fast path compares the shape with a cached tuple, and calls Pinocchio through a
    # module global: 0.3 us of a 1.3 us call
    if type(x) is _ND and x.shape == robot.x_shape and x.dtype is _F64:
        g = _GRAVITY(robot.model, robot.data, x)
        # J2's torque holds every link beyond it, each placed through J1 too: a NaN or inf
        # in any slot of x reaches it (tested slot by slot)
        if _isfinite(g.item(1)):
            return g if _PIN_COPIES else g.copy()
        return _checked(robot, g, math.nan, (("x", x),))
    q = _vec(robot, x, "x")
    return _own(_GRAVITY(robot.model, robot.data, q))


def mass_matrix(robot: Kinematics, x: Any) -> np.ndarray:
    """(nv, nv) [kg m^2] the joint-space inertia at ``x``, armature included; symmetric."""
    # C++ CRBA fills the upper triangle; Pinocchio's Python binding has always returned the
    # whole symmetric matrix (its crba_proxy makes it symmetric)
    if type(x) is _ND and x.shape == robot.x_shape and x.dtype is _F64:
        M = _CRBA(robot.model, robot.data, x)
        # M does not depend on J1, and M11 depends on every other joint: x[0] + M11 is
        # finite only if all of x is (tested slot by slot)
        if _isfinite(x.item(0) + M.item(0, 0)):
            return M if _PIN_COPIES else M.copy()
        return _checked(robot, M, math.nan, (("x", x),))
    q = _vec(robot, x, "x")
    return _own(_CRBA(robot.model, robot.data, q))


def inverse_dynamics(
    robot: Kinematics, x: Any, v: Any, a: Any, *, friction_on: bool = True
) -> np.ndarray:
    """(nv,) [N m] the torques for accelerations ``a`` at ``x``, ``v`` (RNEA, armature included)."""
    if not _plain3(robot.x_shape, x, v, a):
        x, v, a = _vec(robot, x, "x"), _vec(robot, v, "v"), _vec(robot, a, "a")
    tau = _RNEA(robot.model, robot.data, x, v, a)
    if friction_on:
        tau, total = _friction(robot, v, tau)
    else:
        tau, total = _own(tau), sum(tau.tolist())
    if _isfinite(total):
        return tau
    return _checked(robot, tau, total, (("x", x), ("v", v), ("a", a)))


def forward_dynamics(
    robot: Kinematics, x: Any, v: Any, tau: Any, *, friction_on: bool = True
) -> np.ndarray:
    """(nv,) [rad/s^2] the accelerations that torques ``tau`` give at ``x``, ``v`` (ABA)."""
    model = robot.model
    if not _plain3(robot.x_shape, x, v, tau):
        x, v, tau = _vec(robot, x, "x"), _vec(robot, v, "v"), _vec(robot, tau, "tau")
    t = tau - _friction(robot, v)[0] if friction_on else tau
    acc = _own(pin.aba(model, robot.data, x, v, t))
    return _checked(robot, acc, sum(acc.tolist()), (("x", x), ("v", v), ("tau", tau)))


def set_payload(robot: Kinematics, mass_kg: float, com_mm: Any, inertia: Any = None) -> None:
    """Carry a payload at TOOL: link 6 gains its mass and inertia (replacing any earlier one).

    The payload is placed at the TOOL in force when this is called.

    Args:
        robot: the robot; its ``model`` is changed in place.
        mass_kg: [kg], >= 0 (0 removes the payload).
        com_mm: (3,) [mm] the payload's centre of mass in TOOL.
        inertia: (3, 3) [kg m^2] about its centre of mass, in TOOL axes; default none (a
            point mass).
    """
    m = as_array([mass_kg], "mass_kg", (1,))[0]
    c = as_array(com_mm, "com_mm", (3,))
    inertia_m = np.zeros((3, 3)) if inertia is None else as_array(inertia, "inertia", (3, 3))
    if m < 0 or c.ndim != 1 or inertia_m.ndim != 2:
        raise BadInput("mass_kg must be >= 0, com_mm (3,) and inertia (3, 3)")
    if np.abs(inertia_m - inertia_m.T).max() > 1e-12 or np.linalg.eigvalsh(inertia_m).min() < 0:
        raise BadInput("inertia must be symmetric positive semi-definite [kg m^2]")
    j6 = robot.model.getJointId("j6")
    if robot.motors.link6 is None:
        robot.motors.link6 = robot.model.inertias[j6].copy()
    tool = robot.model.frames[robot.frame_id("tool")].placement  # TOOL in j6's frame (SI)
    payload = tool.act(pin.Inertia(m, c / 1000.0, inertia_m))  # from TOOL to j6's frame
    robot.model.inertias[j6] = robot.motors.link6 + payload
    robot.payload = (float(m), c.copy(), inertia_m.copy())
