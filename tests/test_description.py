"""The xacro description: generated files, check_urdf, and other tools loading it."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from puma_head import Robot, description

from .conftest import random_head, random_q

REPO = Path(__file__).resolve().parents[1]
COMMITTED = description.URDF_FILES


@pytest.mark.parametrize("name", sorted(COMMITTED))
def test_committed_urdf_is_up_to_date(name: str) -> None:
    committed = (REPO / "urdf" / name).read_text(encoding="utf-8")
    assert committed == description.urdf_string(*COMMITTED[name]), (
        f"urdf/{name} is stale: run `make urdf`"
    )


@pytest.mark.parametrize("name", sorted(COMMITTED))
def test_check_urdf_passes(name: str) -> None:
    exe = shutil.which("check_urdf", path=str(Path(sys.executable).parent)) or shutil.which(
        "check_urdf"
    )
    assert exe, "check_urdf (installed with pin) not found"
    res = subprocess.run([exe, str(REPO / "urdf" / name)], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Successfully Parsed XML" in res.stdout


def test_every_report_frame_is_a_link() -> None:
    import xml.etree.ElementTree as ET

    root = ET.fromstring(description.urdf_string("puma560"))
    links = {e.get("name") for e in root.findall("link")}
    joints = {e.get("name"): e.get("type") for e in root.findall("joint")}
    for f in (
        "lab",
        "t6",
        "nulltool",
        "flange",
        "cam_axis_left",
        "cam_axis_right",
        "cam_left",
        "cam_right",
    ):
        assert f in links
    for j in ("j1", "j2", "j3", "j4", "j5", "j6", "altitude", "azimuth_left", "azimuth_right"):
        assert joints[j] == "revolute"
    moving = [e for e in root.findall("link") if e.find("inertial") is not None]
    assert {e.get("name") for e in moving} >= {
        "link1",
        "link2",
        "link3",
        "link4",
        "link5",
        "link6",
        "head_platform",
        "eye_left",
        "eye_right",
    }
    assert root.find("mujoco/compiler").get("fusestatic") == "false"


def _pin_placements(robot: Robot, q: np.ndarray, head: np.ndarray) -> dict[str, np.ndarray]:
    P = robot.placements(q, head)
    return {k: v for k, v in P.items() if k != "tool"}


ROBOT_FILES = [(f, a, h) for f, (a, h) in COMMITTED.items() if a is not None]


def _random_state(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    return random_q(robot, rng), (random_head(robot, rng) if robot.has_head else np.zeros(3))


@pytest.mark.slow
@pytest.mark.parametrize(("file", "arm", "head"), ROBOT_FILES)
def test_yourdfpy_agrees_with_pinocchio(file, arm, head, rng: np.random.Generator) -> None:
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = Robot(arm, head=head)
    u = yourdfpy.URDF.load(str(REPO / "urdf" / file), load_meshes=False)
    assert u.validate()
    worst = 0.0
    for _ in range(200):
        q, head = _random_state(robot, rng)
        u.update_cfg(dict(zip(robot.joint_names, np.concatenate([q, head]))))
        for name, T in _pin_placements(robot, q, head).items():
            T_y = u.get_transform(frame_to=name, frame_from="lab")
            worst = max(
                worst,
                float(np.abs(T_y[:3, 3] - T[:3, 3] / 1000).max()),
                float(np.abs(T_y[:3, :3] - T[:3, :3]).max()),
            )
    assert worst < 1e-9


@pytest.mark.parametrize(("file", "arm", "head"), ROBOT_FILES)
def test_mujoco_agrees_with_pinocchio(file, arm, head, rng: np.random.Generator) -> None:
    mujoco = pytest.importorskip("mujoco")
    robot = Robot(arm, head=head)
    m = mujoco.MjModel.from_xml_path(str(REPO / "urdf" / file))
    d = mujoco.MjData(m)
    adr = [m.joint(n).qposadr[0] for n in robot.joint_names]
    worst = 0.0
    for _ in range(200):
        q, head = _random_state(robot, rng)
        d.qpos[adr] = np.concatenate([q, head])[: len(adr)]
        mujoco.mj_kinematics(m, d)
        for name, T in _pin_placements(robot, q, head).items():
            b = m.body(name).id
            worst = max(
                worst,
                float(np.abs(d.xpos[b] - T[:3, 3] / 1000).max()),
                float(np.abs(d.xmat[b].reshape(3, 3) - T[:3, :3]).max()),
            )
    assert worst < 1e-6


def test_head_alone_urdf_matches_the_full_model(rng: np.random.Generator) -> None:
    import pinocchio as pin

    robot = Robot("puma560")
    head_model = pin.buildModelFromUrdf(str(REPO / "urdf" / "rochester_head.urdf"))
    hd = head_model.createData()
    for _ in range(20):
        q, head = random_q(robot, rng), random_head(robot, rng)
        x = np.zeros(head_model.nq)
        for n, v in zip(("altitude", "azimuth_left", "azimuth_right"), head):
            x[head_model.joints[head_model.getJointId(n)].idx_q] = v
        pin.framesForwardKinematics(head_model, hd, x)
        for eye in ("cam_left", "cam_right"):
            M = hd.oMf[head_model.getFrameId(eye)].homogeneous
            M[:3, 3] *= 1000
            np.testing.assert_allclose(M, robot.relative(eye, "flange", q, head), atol=1e-9)


def test_wheel_carries_the_description(tmp_path: Path) -> None:
    """The installed wheel finds its xacro sources, not only an editable checkout."""
    pytest.importorskip("hatchling")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(REPO),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    (wheel,) = tmp_path.glob("puma_head-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for f in (
        "puma_head/urdf/puma_head.urdf.xacro",
        "puma_head/urdf/config/puma761.yaml",
        "puma_head/urdf/config/rochester_head.yaml",
        "puma_head/urdf/puma.xacro",
    ):
        assert f in names
    target = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(target)
    code = (
        "import puma_head, numpy as np; assert puma_head.__file__.startswith(%r); "
        "print(puma_head.Robot('puma761').loc(np.zeros(6)))" % str(target)
    )
    res = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(target), "PATH": ""},
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "TRANS(650, 190.13, 975, 90, -90, 0)"


# ------------------------------------------------------------------------ for ROS users
@pytest.mark.parametrize("name", sorted(description.URDF_FILES))
def test_the_urdf_survives_rosparam_set(name: str) -> None:
    """``rosparam set /robot_description "$(cat X.urdf)"`` reads the text as YAML: a comment
    holding ": " (or a colon at a line's end, or " #") broke it. The YAML string must be the
    same XML."""
    import xml.etree.ElementTree as ET

    import yaml

    text = (REPO / "urdf" / name).read_text(encoding="utf-8")
    value = yaml.safe_load(text)
    assert isinstance(value, str)

    def canon(e: ET.Element) -> tuple:
        return (e.tag, sorted(e.attrib.items()), (e.text or "").strip(), [canon(c) for c in e])

    assert canon(ET.fromstring(value)) == canon(ET.fromstring(text))


@pytest.mark.parametrize(
    ("name", "robot"),
    [
        ("puma560.urdf", "puma560"),
        ("puma761.urdf", "puma761"),
        ("puma560_head.urdf", "puma560_head"),
        ("puma761_head.urdf", "puma761_head"),
        ("rochester_head.urdf", "rochester_head"),
    ],
)
def test_each_urdf_and_srdf_names_its_own_robot(name: str, robot: str) -> None:
    import xml.etree.ElementTree as ET

    assert ET.parse(REPO / "urdf" / name).getroot().get("name") == robot
    srdf = ET.parse(REPO / "urdf" / name.replace(".urdf", ".srdf")).getroot()
    assert srdf.get("name") == robot  # MoveIt matches the SRDF to the URDF by this name


@pytest.mark.parametrize("arm", ["puma560", "puma761"])
def test_tool0_is_rep_199s_frame_on_the_flange_face(arm: str, rng: np.random.Generator) -> None:
    """tool0: on the flange face, Z out of the flange along J6's axis (REP 199); ``flange`` is
    TR 259's FLANGE, a different frame."""
    robot = Robot(arm, head=False)
    for q in random_q(robot, rng, 10):
        T0 = robot.placement("tool0", q)
        T5, T6 = robot.placement("link5", q), robot.placement("link6", q)
        np.testing.assert_allclose(T0, robot.placement("t6", q), atol=1e-12)
        # Z along J6's axis, pointing away from the wrist centre, at the flange face
        z6 = T6[:3, 2] * robot.ik_params.sense[5]
        np.testing.assert_allclose(abs(T0[:3, 2] @ z6), 1.0, atol=1e-12)
        out = T0[:3, 3] - T5[:3, 3]
        assert out @ T0[:3, 2] == pytest.approx(robot.geometry["flange"], abs=1e-9)
        assert not np.allclose(T0[:3, :3], robot.placement("flange", q)[:3, :3])
