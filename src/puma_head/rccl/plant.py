"""The arm's joint servos on the URDF's dynamics: the plant behind RCCL's real-time channel.

:class:`ServoPlant` is the arm alone, with no protocol, no clock and no port: it is told a
setpoint and the time to reach it, and integrates. The channel's protocol (what a packet
means, when a sample is late) is :class:`~puma_head.rccl.ServoEmulator`'s.

As in the Unimate that RCCL drove, the joint-servo cards close the joint loops; the host only
sends setpoints (the controller's LSI-11 gathered data and passed them on). Between two
setpoints the servos follow the straight joint line from the last one to the newest, over the
time between them.

The arm is the preset's URDF dynamics with the head on it, locked at the head's zero (a
reduced Pinocchio model, ``buildReducedModel``: the arm's six joints, the head's links rigid on
the last), motors' armature and friction included. Each joint has a PD servo with gravity,
friction, velocity and acceleration feed-forward; the gains are the joint's inertia times a
10 Hz natural frequency, critically damped. The gains and the inertia of the acceleration
feed-forward are taken once a sample, at the segment's start, as a servo card's table would
be loaded once a sample; gravity once a step. The arm's acceleration is Pinocchio's ABA of the
torques, integrated by semi-implicit Euler at :data:`SERVO_DT_S` (1 kHz) or finer.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..model import Robot
from ..records import loc_from_matrix
from .packets import Fault

__all__ = ["SERVO_DT_S", "SERVO_HZ", "STALL_S", "VELOCITY_MARGIN", "ServoPlant"]

#: [s] the servos' integration step, at most.
SERVO_DT_S = 0.001
#: [Hz] the servos' natural frequency, and their damping ratio.
SERVO_HZ = 10.0
SERVO_ZETA = 1.0
#: [rad/s] the velocity over which Coulomb friction builds up: smoothed, so that the 1 kHz
#: integration of it is stable for every joint (its slope times the step over the inertia < 1).
STICTION_RAD_S = 0.02
#: [s] an amplifier saturated this long is a motor current fault (a stall).
STALL_S = 0.05
#: The observed velocity may exceed the URDF's limit by this factor before the arm stops.
VELOCITY_MARGIN = 1.05


class ServoPlant:
    """The arm's six joint servos and their dynamics, from joints ``q0`` (6,) [rad].

    Args:
        robot: the arm's :class:`~puma_head.model.Robot` (its URDF dynamics and limits).
        q0: (6,) [rad] where the arm stands.

    Attributes:
        q, qd: (6,) [rad], [rad/s] the arm's joints and rates now.
        tau: (6,) [N m] the torques the servos commanded last.
        powered: arm power.
        fault: the :class:`~puma_head.rccl.packets.Fault` that powered it off, or NONE.
    """

    def __init__(self, robot: Robot, q0: np.ndarray) -> None:
        self.robot = robot
        m = robot.model
        self.lower, self.upper = np.array(robot.lower[:6]), np.array(robot.upper[:6])
        self.vmax = np.array(m.velocityLimit[:6]) * VELOCITY_MARGIN
        self.tmax = np.array(m.effortLimit[:6])
        visc, pos, neg = robot.motors.friction_terms
        self._visc = np.array(visc[:6])
        # Coulomb friction c+ s for s > 0 and c- s below: s (mid + half sign(s))
        c_pos, c_neg = np.array(pos[:6]), np.array(neg[:6])
        self._coul_mid, self._coul_half = (c_pos - c_neg) / 2.0, (c_pos + c_neg) / 2.0
        self.q, self.qd = np.array(q0, dtype=float), np.zeros(6)
        # the head locked where it reads zero: the arm's six joints, in the arm's own order
        head = [m.getJointId(n) for n in m.names[1:] if m.idx_vs[m.getJointId(n)] >= 6]
        self._model = pin.buildReducedModel(m, head, robot.config_vector(np.zeros(6)))
        self._data = self._model.createData()
        self.tau = np.zeros(6)
        self.powered = True
        self.fault = Fault.NONE
        self._saturated_s = 0.0
        self.hold_here()

    def hold_here(self) -> None:
        """The servos hold where the arm stands: the segment is empty, its rate zero."""
        self._sp_prev, self._sp = self.q.copy(), self.q.copy()
        self._span, self._vel_prev, self._saturated_s = 0.0, np.zeros(6), 0.0
        self._n = self._i = 0  # the segment's integration steps, and those done
        self._dt = SERVO_DT_S

    @property
    def setpoint(self) -> np.ndarray:
        """(6,) [rad] the setpoint the servos go to (a copy)."""
        return self._sp.copy()

    def power_on(self) -> None:
        """ARM POWER ON: clears a fault; the arm holds where it stands."""
        self.powered, self.fault = True, Fault.NONE
        self.hold_here()

    def power_off(self, fault: Fault) -> None:
        """Arm power off, with the fault that caused it: the brakes hold the arm where it is."""
        if self.powered:
            self.powered, self.fault = False, Fault(fault)
            self.qd[:] = 0.0
            self.hold_here()

    def t6(self, q: np.ndarray | None = None) -> np.ndarray:
        """(4, 4) [mm] T6 in the arm's base frame, at ``q`` (6,) [rad] or where the arm is."""
        return self.robot.base_inv @ self.robot.placement("t6", self.q if q is None else q)

    def loc(self) -> np.ndarray:
        """(6,) T6's Loc now: X, Y, Z [mm], O, A, T [deg], in the arm's base frame."""
        return np.array(tuple(loc_from_matrix(self.t6())), dtype=float)

    def check(self, q: np.ndarray, span: float) -> Fault:
        """The fault a setpoint ``q`` (6,) [rad] reached in ``span`` [s] would cause, or NONE.

        A joint limit, or an observed velocity (the step from the last setpoint over the
        time between them) over the URDF's limit.
        """
        if np.any(q < self.lower - 1e-9) or np.any(q > self.upper + 1e-9):
            return Fault.JOINT_LIMIT
        if span > 0.0 and np.any(np.abs(q - self._sp) / span > self.vmax):
            return Fault.JOINT_VELOCITY_LIMIT
        return Fault.NONE

    def follow(self, q: np.ndarray, span: float) -> None:
        """Finish the segment under way, then take the next: to ``q`` (6,) [rad] in ``span`` [s]."""
        self.finish()
        self._sp_prev, self._sp, self._span = self._sp.copy(), np.array(q, float), span
        self._begin()

    def hold(self, span: float) -> None:
        """No new setpoint: finish the segment under way, then hold its end for ``span`` [s]."""
        self.finish()
        self._sp_prev, self._span = self._sp.copy(), span
        self._begin()

    def advance(self, elapsed_s: float) -> None:
        """Integrate the segment under way up to ``elapsed_s`` [s] after its start.

        The steps are the ones :meth:`finish` would take, in the same order, so the arm is
        the same however time was cut: only where it is between two samples is now known.
        """
        if self._n:
            self._run_to(min(self._n, int(elapsed_s / self._dt + 1e-9)))

    def finish(self) -> None:
        """Integrate what is left of the segment under way."""
        self._run_to(self._n)

    def _friction(self, qd: np.ndarray) -> np.ndarray:
        s = np.tanh(qd / STICTION_RAD_S)
        return self._visc * qd + s * (self._coul_mid + self._coul_half * np.sign(s))

    def _begin(self) -> None:
        """Set the new segment up: its steps, its rate, and the servo's gains at its start.

        The servo's torque is gravity and friction at the segment's rate, the inertia times
        the change of rate from the segment before (spread over this one), and PD on the
        error; the amplifier saturates at the URDF's effort limit, and a saturation that
        lasts :data:`STALL_S` is a motor current fault.
        """
        span = self._span
        if not self.powered or span <= 0.0:
            self._n = self._i = 0
            return
        self._n, self._i = max(1, math.ceil(span / SERVO_DT_S - 1e-9)), 0
        self._dt = span / self._n
        vel = (self._sp - self._sp_prev) / span  # the segment's rate: velocity feed-forward
        acc_ff = (vel - self._vel_prev) / span
        self._vel_prev = vel
        w = 2.0 * math.pi * SERVO_HZ
        M = pin.crba(self._model, self._data, self.q)  # the whole symmetric matrix (Pinocchio 3)
        k = np.diag(M)
        self._kp, self._kd = k * (w * w), k * (2.0 * SERVO_ZETA * w)
        self._ff = self._friction(vel) + M @ acc_ff
        self._vel = vel
        self._step = (self._sp - self._sp_prev) / self._n

    def _run_to(self, i_end: int) -> None:
        """Integrate steps ``_i`` up to ``i_end`` of the segment (semi-implicit Euler)."""
        m, d, dt = self._model, self._data, self._dt
        lo, hi = -self.tmax, self.tmax
        while self._i < i_end:
            if not self.powered:
                self._n = self._i = 0
                return
            self._i += 1
            q_d = self._sp_prev + self._i * self._step
            g = pin.computeGeneralizedGravity(m, d, self.q)
            err = self._kp * (q_d - self.q) + self._kd * (self._vel - self.qd)
            tau = np.minimum(np.maximum(g + self._ff + err, lo), hi)  # the amplifiers saturate
            self.tau = tau
            if (np.abs(tau) >= self.tmax).any():
                self._saturated_s += dt
                if self._saturated_s >= STALL_S:
                    self.power_off(Fault.MOTOR_CURRENT_LIMIT)
                    return
            else:
                self._saturated_s = 0.0
            acc = pin.aba(m, d, self.q, self.qd, tau - self._friction(self.qd))
            self.qd = self.qd + dt * acc
            self.q = self.q + dt * self.qd
