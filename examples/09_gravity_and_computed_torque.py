"""Gravity torques over a J2/J3 sweep, and computed-torque tracking with and without the head.

1. The Puma 560's gravity torques (Armstrong, Khatib & Burdick's parameters) over J2 and J3,
   plotted for J2 and J3.
2. A computed-torque controller tracks a 2 s joint trajectory, simulated with Pinocchio's ABA
   on the arm *with* the head (the plant). The controller's model either knows the head's mass
   or does not (the bare arm's model): the plot shows what ignoring the head costs.

Run: python examples/09_gravity_and_computed_torque.py [out/dynamics.png]
"""

import sys
from pathlib import Path

import numpy as np

from puma_head import Robot


def trajectory(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth swing of J1..J3 and the wrist: (q, qd, qdd), each (T, 6) [rad, /s, /s^2]."""
    q0 = np.radians([0, -45, 60, 0, 30, 0])
    amp = np.radians([40, 25, -30, 30, 25, 45])
    w = 2 * np.pi * 0.5
    s, c = np.sin(w * t)[:, None], np.cos(w * t)[:, None]
    return q0 + amp * s, amp * w * c, -amp * w * w * s


def track(plant: Robot, model: Robot, t: np.ndarray, kp: float = 400.0, kd: float = 40.0):
    """Computed torque with ``model``'s dynamics on ``plant`` (ABA, semi-implicit Euler)."""
    dt = t[1] - t[0]
    qr, vr, ar = trajectory(t)
    n, m = plant.model.nv, model.model.nv  # 9 with the head, 6 for the bare arm
    x, v = np.zeros(n), np.zeros(n)
    x[:6], v[:6] = qr[0], vr[0]
    err = np.empty(len(t))
    for k in range(len(t)):
        e, ed = qr[k] - x[:6], vr[k] - v[:6]
        err[k] = np.degrees(np.abs(e).max())
        a_cmd = np.zeros(n)
        a_cmd[:6] = ar[k] + kd * ed + kp * e
        a_cmd[6:] = -kd * v[6:] - kp * x[6:]  # the head's own servos hold it at zero
        tau = np.zeros(n)
        tau[:6] = model.inverse_dynamics(x[:m], v[:m], a_cmd[:m])[:6]  # the arm's controller
        if n > 6:  # the head's servos know their own load (the plant's head joints)
            tau[6:] = plant.inverse_dynamics(x, v, a_cmd)[6:]
        a = plant.forward_dynamics(x, v, tau)
        v = v + dt * a
        x = x + dt * v
    return err


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/dynamics.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    bare, with_head = Robot("puma560", head=False), Robot("puma560")

    j2 = np.radians(np.linspace(-200, 40, 121))
    g = np.array([bare.gravity(np.array([0, a, np.pi / 2, 0, 0, 0]))[1:3] for a in j2])
    gh = np.array([with_head.gravity(np.r_[0, a, np.pi / 2, 0, 0, 0, 0, 0, 0])[1:3] for a in j2])
    print(f"largest J2 gravity torque: {np.abs(g[:, 0]).max():.1f} N m (bare arm), "
          f"{np.abs(gh[:, 0]).max():.1f} N m with the head")  # fmt: skip

    t = np.arange(0, 2.0, 1e-3)
    knows = track(with_head, with_head, t)
    ignores = track(with_head, bare, t)
    print(f"tracking error, model with the head:    {knows.max():.4f} deg")
    print(f"tracking error, model ignoring the head: {ignores.max():.4f} deg")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for k, name in ((0, "J2"), (1, "J3")):
        ax1.plot(np.degrees(j2), g[:, k], label=f"{name}, bare arm")
        ax1.plot(np.degrees(j2), gh[:, k], "--", label=f"{name}, with the head")
    ax1.set_xlabel("J2 [deg] (J3 = 90 deg)")
    ax1.set_ylabel("gravity torque [N m]")
    ax1.set_title("Puma 560: holding torques")
    ax1.legend()
    ax2.semilogy(t, np.maximum(knows, 1e-6), label="model knows the head")
    ax2.semilogy(t, np.maximum(ignores, 1e-6), label="model ignores the head")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("worst joint error [deg]")
    ax2.set_title("computed-torque tracking (kp 400, kd 40)")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
