"""The package's own tests (colcon test): every model expands and passes check_urdf.

Needs ``xacro`` and ``check_urdf`` (liburdfdom-tools) on PATH, as a ROS install has them.
"""

import shutil
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent.parent
URDF = HERE / "urdf"
CHOICES = [(arm, head) for arm in ("puma560", "puma761") for head in ("true", "false")]
SHIPPED = sorted(p.name for p in URDF.glob("*.urdf"))


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(("arm", "head"), CHOICES)
def test_xacro_expands_and_check_urdf_passes(arm: str, head: str, tmp_path: Path) -> None:
    assert shutil.which("xacro") and shutil.which("check_urdf"), "xacro and check_urdf on PATH"
    res = run("xacro", str(URDF / "puma_head.urdf.xacro"), f"arm:={arm}", f"head:={head}")
    assert res.returncode == 0, res.stderr
    out = tmp_path / f"{arm}_{head}.urdf"
    out.write_text(res.stdout, encoding="utf-8")
    check = run("check_urdf", str(out))
    assert check.returncode == 0 and "Successfully Parsed XML" in check.stdout, check.stdout
    name = arm + ("_head" if head == "true" else "")
    assert f"robot name is: {name}" in check.stdout


@pytest.mark.parametrize("name", SHIPPED)
def test_each_shipped_urdf_passes_check_urdf(name: str) -> None:
    check = run("check_urdf", str(URDF / name))
    assert check.returncode == 0 and "Successfully Parsed XML" in check.stdout, check.stdout
