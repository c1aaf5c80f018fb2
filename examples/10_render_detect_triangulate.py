"""Render what the Rochester cameras see, detect a target in both eyes, triangulate it.

1. Fixate a red sphere on the table with Robot.aim (closed form, TR 259 §10 corrected).
2. Render both eyes in MuJoCo (offscreen, the head's own intrinsics, 512 x 512).
3. Detect the sphere's centroid in each image with OpenCV.
4. Triangulate with puma_head.triangulate, and compare with the truth.
5. Save the stereo pair with the detections drawn (PNG), and the same scene in the meshcat
   viewer (a static HTML page).
6. Gaze stabilisation, seen: the arm sweeps while the stabiliser moves the head; every tenth
   step both eyes are rendered and the sphere found again. The pixel drift measured in the
   images is plotted against the model's prediction (PNG), and the left eye's view is saved
   as an animated GIF.

Run: python examples/10_render_detect_triangulate.py [out]
"""

import sys
from pathlib import Path

import numpy as np

from puma_head import Robot, sim
from puma_head.viz import Viewer


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)
    robot = Robot("puma761")
    q = np.radians([10, -35, 75, 0, 35, 0])  # make demo's working pose
    target = np.array([850.0, 1600.0, 250.0])  # [mm] in LAB
    res = sim.fixate_and_locate(robot, q, target, radius_mm=8.0)
    for eye, pred, det in zip(("left", "right"), res["predicted"], res["detected"]):
        print(f"{eye:>5}: predicted {np.round(pred, 3)}, detected {np.round(det, 3)} px")
    print(f"triangulated {np.round(res['estimate'], 3)} mm; truth {target} mm; "
          f"error {res['error_mm']:.3f} mm")  # fmt: skip
    png = sim.side_by_side(res["images"], res["detected"], str(out / "stereo_pair.png"))
    print(f"wrote {png}")
    scene = Viewer(robot)
    try:
        scene.show(q, res["head"], fixation=target, points=res["estimate"][None])
        print(f"wrote {scene.save_html(out / 'render_scene.html')}")
    finally:
        scene.close()
    stabilisation_seen(robot, out)


def stabilisation_seen(robot: Robot, out: Path) -> None:
    t = np.arange(0, 1.0, 2e-3)
    q0 = np.radians([0, -35, 70, 0, 30, 0])
    amp = np.radians([15, 6, -8, 12, 10, 20])
    w = 2 * np.pi * 0.7
    qs, qdots = q0 + amp * np.sin(w * t)[:, None], amp * w * np.cos(w * t)[:, None]
    T = robot.placement("flange", q0)
    p = T[:3, :3] @ np.array([69.85, -150.0, 1200.0]) + T[:3, 3]
    head0 = robot.aim(p, q0)
    runs = {
        name: sim.stabilisation_seen(robot, p, qs, qdots, head0, 2e-3, every=10, **kw)
        for name, kw in (("stabilised", {}), ("head still", {"compensate": False}))
    }
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for (name, run), colour in zip(runs.items(), ("tab:blue", "tab:orange")):
        drift_model = np.linalg.norm(run["predicted"][:, 0] - 255.0, axis=1)
        drift_seen = np.linalg.norm(run["detected"][:, 0] - 255.0, axis=1)
        ax.plot(run["t"], drift_model, "-", color=colour, label=f"{name}: model")
        ax.plot(run["t"], drift_seen, "o", color=colour, mfc="none", label=f"{name}: rendered")
        worst = np.nanmax(np.abs(run["detected"] - run["predicted"]))
        print(f"{name}: rendered vs model, worst {worst:.3f} px over {len(run['t'])} frames")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("left-eye drift of the fixated point [px]")
    ax.set_title("gaze stabilisation, seen in the rendered images")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "stabilisation_seen.png", dpi=110)
    print(f"wrote {out / 'stabilisation_seen.png'}")
    from PIL import Image

    frames = [Image.fromarray(f) for f in runs["stabilised"]["frames"]]
    frames[0].save(
        out / "left_eye.gif", save_all=True, append_images=frames[1:], duration=40, loop=0
    )
    print(f"wrote {out / 'left_eye.gif'}")


if __name__ == "__main__":
    main()
