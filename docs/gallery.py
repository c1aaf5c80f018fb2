"""``make gallery``: run the examples and collect the figures the site's gallery shows.

Each figure comes from one example, run headless exactly as ``docs/gallery.md`` says. The
meshcat pages are photographed with headless Chromium, as the browser test does. The
images go to ``docs/gallery/`` (or ``--out``), where the site picks them up.

Run: python docs/gallery.py [--out docs/gallery]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from puma_head.viz import screenshot

ROOT = Path(__file__).resolve().parents[1]

#: (example, its arguments relative to a scratch folder, {file it writes: gallery image})
RUNS: list[tuple[str, list[str], dict[str, str]]] = [
    ("05_stereo_noise.py", ["noise.png"], {"noise.png": "stereo_noise.png"}),
    ("06_gaze_stabilisation.py", ["."], {"gaze_stabilisation.png": "gaze_drift.png"}),
    ("08_viewer.py", ["scene.html"], {"scene.html": "scene.png"}),
    ("09_gravity_and_computed_torque.py", ["dynamics.png"], {"dynamics.png": "dynamics.png"}),
    (
        "10_render_detect_triangulate.py",
        ["."],
        {"stereo_pair.png": "stereo_pair.png", "stabilisation_seen.png": "drift_seen.png"},
    ),
    ("11_calibrate_head.py", ["."], {"residuals.png": "calibration_residuals.png"}),
    (
        "12_motions_and_workspace.py",
        ["."],
        {
            "workspace.png": "workspace.png",
            "workspace.html": "workspace_scene.png",
            "joint_speeds.png": "joint_speeds.png",
            "program.html": "program.png",
        },
    ),
    ("13_gaze_control.py", ["."], {"gaze_control.png": "gaze_control.png"}),
    ("15_gaze_benchmark.py", ["."], {"gaze_scenarios.png": "gaze_scenarios.png"}),
]


def main() -> None:
    """Run every example in a scratch folder, then copy or photograph its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "gallery"), help="image folder")
    args = parser.parse_args()
    if not any(shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")):
        # before running anything: the pages are photographed at the end of each example
        raise SystemExit(
            "make gallery: the gallery's pages are photographed by headless Chromium, which "
            "is not installed (apt-get install chromium)"
        )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for script, script_args, figures in RUNS:
            work = scratch / Path(script).stem
            work.mkdir()
            res = subprocess.run(
                [sys.executable, str(ROOT / "examples" / script), *script_args],
                cwd=work,
                env=env,
                capture_output=True,
                text=True,
                timeout=600,
            )
            if res.returncode != 0:
                raise SystemExit(f"{script} failed: {res.stderr[-2000:]}")
            for made, image in figures.items():
                source = work / made
                if source.suffix == ".html":
                    screenshot(source, out / image)
                else:
                    shutil.copyfile(source, out / image)
                print(f"{script}: {out / image}")


if __name__ == "__main__":
    main()
