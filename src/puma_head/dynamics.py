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
    # the fast path (a float64 array of the right length): one sum checks NaN and inf
    if type(x) is np.ndarray and x.shape == (n,) and x.dtype == np.float64:
        if math.isfinite(sum(x.tolist())):  # NaN or inf anywhere makes the sum so
            return x
    if np.shape(x) != (n,):
        raise BadInput(
            f"{name} must have shape ({n},): the full generalised vector "
            f"({', '.join(robot.joint_names)}), got {np.shape(x)}"
        )
    return as_array(x, name, (n,))


def _friction(robot: Kinematics, qd: np.ndarray, tau: Any = None) -> list[float]:
    """The friction torques of checked rates, as floats (added to ``tau``'s, if given).

    Scalar Python beats numpy's per-call cost on six or nine numbers: 1 us, against 4.6 us for
    a where, a compare and two products.
    """
    visc, pos, neg = robot.motors.friction_terms
    base = tau.tolist() if tau is not None else [0.0] * len(visc)
    return [
        t + b * w + (p if w > 0.0 else (c if w < 0.0 else 0.0))  # Tc+ forward, Tc- back, 0 at rest
        for t, b, p, c, w in zip(base, visc, pos, neg, qd.tolist())
    ]


def _vecs(robot: Kinematics, x: Any, v: Any, a: Any, names: tuple[str, str, str]) -> Any:
    """:func:`_vec` of three vectors, the common case in one test.

    That case is float64 arrays of the right length, all finite; otherwise each is checked on
    its own, for the message.
    """
    n = robot.model.nq
    if (
        type(x) is type(v) is type(a) is np.ndarray
        and x.shape == v.shape == a.shape == (n,)
        and x.dtype == v.dtype == a.dtype == _F64
        and math.isfinite(sum(x.tolist()) + sum(v.tolist()) + sum(a.tolist()))
    ):
        return x, v, a
    return _vec(robot, x, names[0]), _vec(robot, v, names[1]), _vec(robot, a, names[2])


_F64 = np.dtype(np.float64)


def friction(robot: Kinematics, v: Any) -> np.ndarray:
    """(nv,) [N m] the torque that friction takes at joint rates ``v`` (nv,) [rad/s].

    Viscous B G^2 v plus Coulomb |G| Tc+ for v > 0, |G| Tc- (negative) for v < 0, and none at
    rest: the torque a motor must add to move at ``v``, as roboticstoolbox's ``friction``
    with its sign reversed.
    """
    return np.array(_friction(robot, _vec(robot, v, "v")))


def gravity(robot: Kinematics, x: Any) -> np.ndarray:
    """(nv,) [N m] the torques that hold ``x`` (nq,) [rad] against gravity."""
    q = _vec(robot, x, "x")
    return pin.computeGeneralizedGravity(robot.model, robot.data, q).copy()


def mass_matrix(robot: Kinematics, x: Any) -> np.ndarray:
    """(nv, nv) [kg m^2] the joint-space inertia at ``x``, armature included; symmetric."""
    q = _vec(robot, x, "x")
    # C++ CRBA fills the upper triangle; Pinocchio's Python binding has always returned the
    # whole symmetric matrix (its crba_proxy makes it symmetric)
    return np.asarray(pin.crba(robot.model, robot.data, q).copy())


def inverse_dynamics(
    robot: Kinematics, x: Any, v: Any, a: Any, *, friction_on: bool = True
) -> np.ndarray:
    """(nv,) [N m] the torques for accelerations ``a`` at ``x``, ``v`` (RNEA, armature included)."""
    q, qd, qdd = _vecs(robot, x, v, a, ("x", "v", "a"))
    tau = pin.rnea(robot.model, robot.data, q, qd, qdd)
    return np.array(_friction(robot, qd, tau)) if friction_on else tau.copy()


def forward_dynamics(
    robot: Kinematics, x: Any, v: Any, tau: Any, *, friction_on: bool = True
) -> np.ndarray:
    """(nv,) [rad/s^2] the accelerations that torques ``tau`` give at ``x``, ``v`` (ABA)."""
    q, qd, t = _vecs(robot, x, v, tau, ("x", "v", "tau"))
    if friction_on:
        t = t - np.array(_friction(robot, qd))
    return pin.aba(robot.model, robot.data, q, qd, t).copy()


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
