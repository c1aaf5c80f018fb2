"""Render what the Rochester cameras see, detect a target in both eyes, triangulate it.

1. Fixate a red sphere on the table with Robot.aim (closed form, TR 259 §10 corrected).
2. Render both eyes in MuJoCo (offscreen, the head's own intrinsics, 512 x 512).
3. Detect the sphere's centroid in each image with OpenCV.
4. Triangulate with puma_head.triangulate, and compare with the truth.
5. Save the stereo pair with the detections drawn (PNG), and the same scene in the meshcat
   viewer (a static HTML page).

Run: python examples/10_render_detect_triangulate.py [out]
"""

import sys
from pathlib import Path

import numpy as np

from puma_head import Robot, sim
from puma_head.viz import Scene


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
    scene = Scene(robot)
    try:
        scene.show(q, res["head"], fixation=target, points=res["estimate"][None])
        print(f"wrote {scene.save_html(out / 'render_scene.html')}")
    finally:
        scene.close()


if __name__ == "__main__":
    main()
