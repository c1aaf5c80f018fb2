"""Calibrate the head on its arm, and compare with what OpenCV's camera calibration reaches.

1. Simulate a lab whose head is off the report's constants by a few mm, half a degree and about
   1 %, seen through lenses with some barrel distortion: a dot grid on the table, from 30 arm
   poses planned with ``calibration.plan`` (0.3 px of pixel noise).
2. Calibrate every parameter (intrinsics with distortion, the head's offsets, the encoder
   zeros) with the head's kinematic chain as the model.
3. Reprojection error before and after, and the stereo 3-D error on held-out points.
4. OpenCV on the same observations, each head pose a view: ``calibrateCamera`` per eye (it
   fits its own extrinsics per view, so its reprojection is good, but it learns nothing about
   the head), and ``stereoCalibrate`` (one fixed rig: the verging eyes are not one).

Run: python examples/11_calibrate_head.py [out]
"""

import sys
import warnings
from pathlib import Path

import numpy as np

from puma_head import Robot
from puma_head import calibration as cb

TRUTH, GRID = cb.example_lab()  # a head off the report by a few mm, 0.5 deg and ~1 %


def grid(offset=(0.0, 0.0)) -> np.ndarray:
    return GRID + [offset[0], offset[1], 0.0]


def stereo_error(robot: Robot, obs: cb.Observations) -> np.ndarray:
    """[mm] The midpoint of the two eyes' rays (the robot's own cameras) against the truth."""
    errs = []
    left = np.flatnonzero(obs.eye == "left")
    for k in left:
        same = np.flatnonzero(
            (obs.eye == "right")
            & np.all(obs.point == obs.point[k], axis=1)
            & np.all(obs.q == obs.q[k], axis=1)
        )
        if not len(same):
            continue
        j = same[0]
        o1, d1 = robot.rays(obs.pixel[k], obs.q[k], obs.head[k], "left")
        o2, d2 = robot.rays(obs.pixel[j], obs.q[j], obs.head[j], "right")
        w = o1 - o2
        a, b, c, d, e = d1 @ d1, d1 @ d2, d2 @ d2, d1 @ w, d2 @ w
        s, t = (b * e - c * d) / (a * c - b * b), (a * e - b * d) / (a * c - b * b)
        errs.append(np.linalg.norm(0.5 * (o1 + s * d1 + o2 + t * d2) - obs.point[k]))
    return np.array(errs)


def opencv(obs: cb.Observations, poses) -> None:
    import cv2

    report = cb.defaults()
    per_view: dict[str, list] = {"left": [], "right": []}
    for q, h in poses:
        for eye in ("left", "right"):
            rows = np.flatnonzero(
                (obs.eye == eye) & np.all(obs.q == q, axis=1) & np.all(obs.head == h, axis=1)
            )
            if len(rows) >= 8:
                local = obs.point[rows] - [700.0, 1500.0, -100.0]  # the grid's own frame
                per_view[eye].append((q.tobytes(), local, obs.pixel[rows], rows))
    Ks = {}
    for eye, views in per_view.items():
        K0 = np.array(
            [[report[f"f_{eye}"], 0, 255], [0, report[f"f_{eye}"] * 1.289, 255], [0, 0, 1]]
        )
        rms, K, dist, _, _ = cv2.calibrateCamera(
            [v[1].astype(np.float32) for v in views],
            [v[2].astype(np.float32) for v in views],
            (512, 512),
            K0,
            np.zeros(5),
            flags=cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_K3,
        )
        Ks[eye] = (K, dist)
        f_true = TRUTH.get(f"f_{eye}", report[f"f_{eye}"])
        print(
            f"OpenCV calibrateCamera, {eye} eye ({len(views)} views): RMS {rms:.3f} px, "
            f"fx {K[0, 0]:.1f} (truth {f_true:.1f}), k1 {dist.ravel()[0]:+.3f} "
            f"(truth {TRUTH.get(f'k1_{eye}', 0.0):+.3f}); its extrinsics are per view: "
            "nothing about the head"
        )
    left = {v[0]: v for v in per_view["left"]}
    obj, il, ir = [], [], []
    for key, _, px_r, rows_r in per_view["right"]:
        if key not in left:
            continue
        _, local_l, px_l, rows_l = left[key]
        common = [
            (i, j)
            for i, a in enumerate(obs.point[rows_l])
            for j, b in enumerate(obs.point[rows_r])
            if np.array_equal(a, b)
        ]
        if len(common) >= 8:
            i, j = map(list, zip(*common))
            obj.append(local_l[i].astype(np.float32))
            il.append(px_l[i].astype(np.float32))
            ir.append(px_r[j].astype(np.float32))
    rms, *_ = cv2.stereoCalibrate(
        obj, il, ir, *Ks["left"], *Ks["right"], (512, 512), flags=cv2.CALIB_FIX_INTRINSIC
    )
    print(
        f"OpenCV stereoCalibrate ({len(obj)} views): RMS {rms:.1f} px: one fixed rig cannot "
        "model eyes that verge differently at every pose"
    )


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    out.mkdir(parents=True, exist_ok=True)
    poses = cb.plan("puma761", grid(), 30, seed=1)
    obs = cb.simulate(TRUTH, poses, grid(), 0.3, seed=2)
    held = cb.simulate(TRUTH, poses, grid((40.0, 40.0)), 0.3, seed=9)
    print(f"{len(obs)} observations from {len(poses)} poses; {len(held)} held out")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", cb.CalibrationWarning)
        cal = cb.calibrate(obs)
    for w in caught:
        print(f"note: {w.message}")
    print(f"reprojection RMS |d pixel|: {cal.rms_before_px:.2f} px with the report's constants, "
          f"{cal.rms_px:.3f} px calibrated ({cal.seconds:.2f} s)")  # fmt: skip
    report = cb.defaults()
    print(f"{'parameter':<20}{'truth':>12}{'calibrated':>14}{'std':>10}{'report':>12}")
    for n in cb.PARAMETERS:
        t = TRUTH.get(n, report[n])
        print(f"{n:<20}{t:>12.5g}{cal.params[n]:>14.5g}{cal.std[n]:>10.2g}{report[n]:>12.5g}")
    before = stereo_error(Robot("puma761"), held)
    after = stereo_error(cal.robot(out / "calibrated_head.yaml"), held)
    print(f"held-out stereo 3-D error: median {np.median(before):.1f} mm with the report's "
          f"constants, {np.median(after):.2f} mm calibrated ({len(after)} points)")  # fmt: skip
    print(f"wrote {out / 'calibrated_head.yaml'}")
    plot_residuals(obs, cal, out / "residuals.png")
    print(f"wrote {out / 'residuals.png'}")
    opencv(obs, poses)


def plot_residuals(obs: cb.Observations, cal: cb.Calibration, path: Path) -> None:
    """Observed minus modelled pixels, with the report's constants and calibrated (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report = Robot("puma761")
    before = np.empty((len(obs), 2))
    for eye in ("left", "right"):  # one batched projection per pose and eye
        rows = np.flatnonzero(obs.eye == eye)
        keys = np.round(np.column_stack([obs.q[rows], obs.head[rows]]), 12)
        _, group = np.unique(keys, axis=0, return_inverse=True)
        for g in np.unique(group):
            r = rows[group.ravel() == g]
            before[r] = obs.pixel[r] - report.project(
                obs.point[r], obs.q[r[0]], obs.head[r[0]], eye
            )
    after = cal.residuals
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), constrained_layout=True)
    for ax, res, title in (
        (axes[0], before, "the report's constants"),
        (axes[1], after, "calibrated"),
    ):
        for eye, colour in (("left", "tab:blue"), ("right", "tab:red")):
            m = obs.eye == eye
            ax.plot(res[m, 0], res[m, 1], ".", ms=3, alpha=0.5, color=colour, label=f"{eye} eye")
        rms = np.sqrt(np.mean(np.sum(res**2, axis=1)))
        ax.set_title(f"residuals, {title}: RMS {rms:.2f} px")
        ax.set_xlabel("x [px]")
        ax.set_ylabel("y [px]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    d_b, d_a = np.linalg.norm(before, axis=1), np.linalg.norm(after, axis=1)
    bins = np.logspace(np.log10(max(min(d_a.min(), d_b.min()), 1e-3)), np.log10(d_b.max()), 50)
    axes[2].hist(d_b, bins=bins, alpha=0.6, label="report's constants")
    axes[2].hist(d_a, bins=bins, alpha=0.6, label="calibrated")
    axes[2].set_xscale("log")
    axes[2].set_xlabel("|observed - modelled| [px]")
    axes[2].set_ylabel("observations")
    axes[2].legend()
    axes[2].set_title(f"{len(obs)} observations, 0.3 px of noise")
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
