"""The rule for tests that need a tool: skip with the reason locally, fail in CI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROS_DEBS

ROOT = Path(__file__).resolve().parents[1]


def run_marked(tmp_path: Path, ci: bool) -> subprocess.CompletedProcess:
    """The browser and ROS tests, with no tool on PATH (an empty folder)."""
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["PATH"] = str(tmp_path)  # hides chromium, roscore, colcon, check_urdf
    if ci:
        env["CI"] = "true"
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "-m"]
        + ["browser or ros", "tests/test_viz.py", "tests/test_docs.py", "tests/test_ros.py"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.slow
def test_without_the_tools_the_tests_skip_and_say_why(tmp_path: Path) -> None:
    res = run_marked(tmp_path, ci=False)
    assert res.returncode == 0, res.stdout[-3000:]
    assert " passed" not in res.stdout and " failed" not in res.stdout
    assert "headless Chromium is not installed (apt-get install chromium)" in res.stdout
    # each names what it needs, not the whole list
    assert "ROS 1 (roscore, rsp, rospy) is not installed (apt-get install ros-core " in res.stdout
    assert (
        "ROS 1 with PyKDL is not installed (apt-get install ros-core python3-pykdl)" in res.stdout
    )
    assert "colcon and ament_cmake is not installed (apt-get install colcon " in res.stdout
    assert "pykdl colcon" not in res.stdout
    skipped = int(res.stdout.rsplit(" skipped", 1)[0].split()[-1])
    assert skipped >= 10  # the four TF tests, the four KDL ones, colcon, the browser ones


@pytest.mark.slow
def test_in_ci_a_missing_tool_is_a_failure(tmp_path: Path) -> None:
    res = run_marked(tmp_path, ci=True)
    assert res.returncode == 1, res.stdout[-3000:]
    assert "CI must have headless Chromium" in res.stdout
    assert "CI must have ROS 1" in res.stdout


ROOT = Path(__file__).resolve().parents[1]


def test_ci_installs_every_debian_package_the_tests_name() -> None:
    text = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    debs = text.split('debs="', 1)[1].split('"', 1)[0].split()
    assert set(ROS_DEBS.split()) | {"chromium"} <= set(debs)
    assert "make test" in text
