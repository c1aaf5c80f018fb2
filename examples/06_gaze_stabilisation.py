"""Gaze stabilisation: the report's "obvious lack" (TR 259 §1), and the §3.2 orbit.

The arm sweeps for 1 s while the head holds a point still: at 1 kHz, at the 30 Hz of video,
and not at all. Plots the pixel drift against time (PNG), then orbits the head 30 degrees
about the point with a remote TOOL, the head motors still, and draws it in meshcat (HTML).

Run: python examples/06_gaze_stabilisation.py [out_dir]
"""

import sys
from pathlib import Path

import numpy as np

from puma_head import Robot
from puma_head.gaze import stabilise
from puma_head.motion import orbit, remote_tool


def main(out: str = "out") -> None:
    robot = Robot("puma761")
    t = np.arange(1001) / 1000.0
    q0 = np.radians([0, -35, 70, 0, 30, 0])
    amp = np.radians([25, 10, -12, 20, 15, 30])
    w = 2 * np.pi * 0.7
    qs = q0 + amp * np.sin(w * t)[:, None]
    qdots = amp * w * np.cos(w * t)[:, None]
    T = robot.placement("flange", q0)
    point = T[:3, :3] @ np.array([60.0, -120.0, 1500.0]) + T[:3, 3]
    head = robot.aim(point, q0)
    runs = {
        "1 kHz": stabilise(robot, point, qs, qdots, head, dt=1e-3),
        "30 Hz (video)": stabilise(robot, point, qs, qdots, head, dt=1e-3, update_every=33),
        "feedforward only, 1 kHz": stabilise(robot, point, qs, qdots, head, dt=1e-3, gain=0.0),
        "no compensation": stabilise(robot, point, qs, qdots, head, dt=1e-3, compensate=False),
    }
    for name, r in runs.items():
        print(f"{name:>26}: worst drift {r.drift.max():8.3f} px")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    for name, r in runs.items():
        ax.semilogy(r.t, np.maximum(r.drift, 1e-4), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("drift of the fixated point [px]")
    ax.set_title("Gaze stabilisation during a 1 s arm sweep (puma761)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    fig.savefig(outdir / "gaze_stabilisation.png", dpi=110)
    print(f"wrote {outdir / 'gaze_stabilisation.png'}")

    # the remote-TOOL orbit: the wrist keeps the cameras on the point, the head is still
    q = np.radians([0, -40, 80, 0, 30, 0])
    T = robot.placement("flange", q)
    point = T[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + T[:3, 3]
    head = robot.aim(point, q)
    tool = remote_tool(robot, point, q)
    locs, path = orbit(robot, q, tool, np.radians(np.linspace(0, 30, 16)), axis=(1, 0, 0))
    drift = max(np.abs(robot.project(point, qk, head, "left") - 255).max() for qk in path)
    print(f"orbit: {len(locs)} Locs from {locs[0]} to {locs[-1]}; drift {drift:.1e} px")
    try:
        from puma_head.viz import Viewer
    except ImportError:
        return
    scene = Viewer(robot)
    try:
        scene.show(
            path[-1],
            head,
            fixation=point,
            points=[robot.placement("cam_left", qk, head)[:3, 3] for qk in path],
        )
        print(f"wrote {scene.save_html(outdir / 'orbit.html')}")
    finally:
        scene.close()


if __name__ == "__main__":
    main(*sys.argv[1:2])
