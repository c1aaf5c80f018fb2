"""The main job (``make demo``, ``puma-head demo``): a newcomer's first run.

It sets up the Rochester robot, prints TR 259's Figure 1 state, moves to a working pose,
fixates a point with both cameras and projects it, triangulates it back from noisy pixels,
and writes ``scene.html`` (meshcat) and ``stereo_noise.png``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from .model import REPORT_FRAMES, Robot, frame_table
from .records import JntAng
from .rig import Rig
from .stereo import METHODS, noise_study

#: The working pose: the arm raised and reaching forward, the head looking down at a table.
WORK_POSE = JntAng(10.0, -35.0, 75.0, 0.0, 35.0, 0.0)
#: A point on a table 1.2 m in front of the window, in LAB [mm].
TABLE_POINT = (850.0, 1600.0, 250.0)


class _Progress:
    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def step(self, text: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:5.1f} s] {text}", flush=True)


def run(
    out: str = "out",
    arm: str = "puma761",
    as_json: bool = False,
    *,
    seed: int = 259,
    scene: bool = True,
) -> Any:
    """Run the demo.

    Args:
        out: folder for ``scene.html`` and ``stereo_noise.png``.
        arm: the arm (the lab's is ``puma761``).
        as_json: return a mapping and print nothing.
        seed: the pixel-noise seed.
        scene: write the meshcat page (needs the ``[viz]`` extra and a local meshcat server).

    Returns:
        With ``as_json``, a mapping of everything computed; else None.
    """
    say = _Progress(as_json)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    result: dict[str, Any] = {"arm": arm}
    rig = Rig(arm)
    if not as_json:
        print("TR 259 Figure 1: JntAng = 0, TOOL = NULLTOOL, Head = 0")
        print(rig)
        print()
    result["figure1_loc"] = list(rig.loc)

    rig.move(WORK_POSE)
    point = np.array(TABLE_POINT)
    head = rig.look_at(point)
    px_l, px_r = rig.project(point)
    result.update(
        work_pose=list(WORK_POSE),
        work_loc=list(rig.loc),
        point=point,
        head_deg=np.degrees(head),
        pixels_left=px_l,
        pixels_right=px_r,
    )
    if not as_json:
        print(f"Moved to {WORK_POSE}: Loc = {rig.loc}")
        print(
            f"Fixating the table point {point.tolist()} mm (LAB): head (alt, azL, azR) = "
            f"({', '.join(f'{v:.3f}' for v in np.degrees(head))}) deg"
        )
        print(
            f"  it projects to left {np.round(px_l, 6).tolist()}, right "
            f"{np.round(px_r, 6).tolist()} px: the image centre (255, 255)"
        )

    rng = np.random.default_rng(seed)
    sigma = 0.5
    n = 1000
    nl = px_l + rng.normal(0.0, sigma, (n, 2))
    nr = px_r + rng.normal(0.0, sigma, (n, 2))
    errors = {}
    for method in METHODS:
        X = rig.locate(nl, nr, method=method)
        errors[method] = float(np.median(np.linalg.norm(X - point, axis=1)))
    one = rig.locate(nl[0], nr[0])
    result.update(sigma_px=sigma, median_error_mm=errors, one_estimate=one)
    if not as_json:
        print(f"Triangulating it back from {n} noisy pixel pairs (sigma = {sigma} px):")
        print(
            f"  one pair: {np.round(one, 2).tolist()} mm, off by "
            f"{np.linalg.norm(one - point):.2f} mm"
        )
        for method, e in errors.items():
            print(f"  median error, {method:<8}: {e:6.2f} mm")

    say.step("stereo noise study (Monte Carlo and covariance) ...")
    study = noise_study(sigma=1.0, samples=2000)
    from .viz import plot_stereo_noise

    png = plot_stereo_noise(study, outdir / "stereo_noise.png")
    i = int(np.argmin(np.abs(study["distance"] - 2000.0)))
    result.update(
        stereo_noise_png=str(png),
        depth_error_1px_at_2m=study["depth_per_px"][i],
        x_error_1deg_at_2m=study["x_err_1deg"][i],
    )
    say.step(
        f"wrote {png}: 1 px in x^ moves depth {study['depth_per_px'][i]:.1f} mm at 2 m "
        f"(TR 259 says ~20 mm); 1 deg of azimuth moves x {study['x_err_1deg'][i]:.1f} mm"
    )

    if scene:
        say.step("starting meshcat to draw the scene ...")
        from .viz import Viewer

        sc = Viewer(rig.robot)
        try:
            sc.show(rig.q, rig.head, fixation=point, points=rig.locate(nl[:50], nr[:50]))
            html = sc.save_html(outdir / "scene.html")
        finally:
            sc.close()
        result["scene_html"] = str(html)
        say.step(f"wrote {html}: open it in a browser (it works offline)")

    if not as_json:
        other = Robot("puma560")
        print(
            f"\nThe Puma 560 preset at JntAng = 0, for comparison (Loc = {other.loc(np.zeros(6))}):"
        )
        print(frame_table(other.placements(np.zeros(6)), REPORT_FRAMES))
    return result if as_json else None
