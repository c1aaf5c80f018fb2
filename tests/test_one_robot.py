"""One robot: a calibrated head whose eyes differ, honoured on every path, Python and CLI."""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

import puma_head as ph
from puma_head import JntAng, Rig, Robot
from puma_head import ik as ik_mod
from puma_head.description import head_config
from puma_head.exceptions import BadInput, Unreachable

from .conftest import random_q

CMD = [sys.executable, "-m", "puma_head.cli"]
Q = np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0])
POINT = np.array([850.0, 1600.0, 250.0])


def two_eyed_head(folder: Path) -> Path:
    """A head YAML as a calibration writes one: offsets, per-eye AZ, zeros, and two eyes that
    differ in f, s, centre and lens."""
    cfg = head_config()
    cfg = {k: (dict(v) if isinstance(v, dict) else v) for k, v in cfg.items()}
    cfg["head"] = {
        "neck_offset_mm": -151.0,
        "left_offset_mm": -14.1,
        "right_offset_mm": 150.9,
        "alt_offset_mm": -63.8,
        "az_offset_mm": 35.5,
        "az_offset_left_mm": 36.2,
        "az_offset_right_mm": 34.8,
        "encoder_zeros_rad": {"altitude": 0.011, "azimuth_left": -0.017, "azimuth_right": 0.009},
    }
    cfg["cameras"] = {
        "left": {
            "f_px": 990.0,
            "s": 1.27,
            "cx_px": 249.0,
            "cy_px": 258.0,
            "distortion": [-0.21, 0.08, 0.0011, -0.0007, 0.0],
        },
        "right": {
            "f_px": 1012.0,
            "s": 1.30,
            "cx_px": 261.0,
            "cy_px": 251.0,
            "distortion": [-0.16, 0.05, -0.0009, 0.0012, 0.0],
        },
    }
    path = folder / "two_eyes.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def head_yaml(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return two_eyed_head(tmp_path_factory.mktemp("head"))


@pytest.fixture(scope="module")
def calibrated(head_yaml: Path) -> Robot:
    return Robot("puma761", head_config=head_yaml)


def off_centre(robot: Robot, q: np.ndarray, head: np.ndarray) -> np.ndarray:
    """Points spread over both images (not only the centre, where a lens does little)."""
    T = robot.placement("cam_left", q, head)
    rng = np.random.default_rng(11)
    pc = np.column_stack([rng.uniform(-0.2, 0.2, (12, 2)), np.ones(12)]) * rng.uniform(
        900, 1500, (12, 1)
    )
    return pc @ T[:3, :3].T + T[:3, 3]


def test_the_calibrated_eyes_really_differ(calibrated: Robot) -> None:
    left, right = calibrated.cameras()
    assert left is not right and left.has_distortion and right.has_distortion
    assert (left.f, left.s, left.center) != (right.f, right.s, right.center)
    assert np.any(calibrated.head_zeros != 0)


@pytest.mark.parametrize("method", ["pinv", "midpoint", "optimal"])
def test_rig_locate_brings_robot_project_back(
    calibrated: Robot, head_yaml: Path, method: str
) -> None:
    for rig in (Rig("puma761", head_config=head_yaml), Rig(robot=calibrated)):
        rig.move(JntAng.from_radians(Q))
        rig.look_at(POINT)
        pts = off_centre(calibrated, rig.q, rig.head)
        pl = calibrated.project(pts, rig.q, rig.head, "left")
        pr = calibrated.project(pts, rig.q, rig.head, "right")
        np.testing.assert_allclose(rig.locate(pl, pr, method=method), pts, atol=1e-6)
        np.testing.assert_array_equal(rig.project(pts)[1], pr)
    # and the report's one camera for both eyes would miss by far: the test can fail
    wrong = ph.triangulate(
        pl, pr, rig.camera_pose("left"), rig.camera_pose("right"), camera=ph.Camera()
    )
    assert np.abs(wrong - pts).max() > 5.0


def test_a_rig_refuses_a_robot_that_disagrees(calibrated: Robot, head_yaml: Path) -> None:
    with pytest.raises(BadInput, match="arm='puma560' but the robot given is a puma761"):
        Rig("puma560", robot=calibrated)
    with pytest.raises(BadInput, match="head_config=.*but the robot given has"):
        Rig(robot=Robot("puma761"), head_config=head_yaml)
    with pytest.raises(BadInput, match="robot must be a Robot with the head"):
        Rig(robot=Robot("puma761", head=False))
    assert Rig(robot=calibrated).robot is calibrated
    assert str(head_yaml) in str(Rig(robot=calibrated))
    assert "Camera L" in str(Rig(robot=calibrated)) and "Camera R" in str(Rig(robot=calibrated))


def cli(*args: str, stdin: str | None = None) -> dict:
    from .test_cli import run  # a subprocess, or cli.main in process under make mutate

    res = run(*args, "--json", stdin=stdin)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def deg(values: np.ndarray) -> list[str]:
    return [repr(float(v)) for v in np.degrees(values)]


def test_the_cli_triangulates_robot_project_back(calibrated: Robot, head_yaml: Path) -> None:
    head = calibrated.aim(POINT, Q)
    pts = off_centre(calibrated, Q, head)[:4]
    pl = calibrated.project(pts, Q, head, "left")
    pr = calibrated.project(pts, Q, head, "right")
    rows = "\n".join(",".join(repr(float(v)) for v in row) for row in np.hstack([pl, pr]))
    common = ["--arm", "puma761", "--head-config", str(head_yaml)]
    common += ["--joints", *deg(Q), "--head", *deg(head)]
    for method in ("pinv", "midpoint"):
        out = cli("triangulate", *common, "--method", method, "--input", "-", stdin=rows)
        np.testing.assert_allclose(out["points"], pts, atol=1e-6)
    got = cli("project", *common, *[repr(float(v)) for v in pts[0]])
    np.testing.assert_allclose(got["left"][0], pl[0], atol=1e-9)
    np.testing.assert_allclose(got["right"][0], pr[0], atol=1e-9)


def test_the_cli_reads_and_prints_readings_of_a_calibrated_head(
    calibrated: Robot, head_yaml: Path
) -> None:
    common = ["--arm", "puma761", "--head-config", str(head_yaml), "--joints", *deg(Q)]
    aimed = cli("aim", *common, *[repr(float(v)) for v in POINT])
    np.testing.assert_allclose(np.radians(aimed["head_deg"]), calibrated.aim(POINT, Q), atol=1e-12)
    head = calibrated.aim(POINT, Q)
    fk = cli("fk", *common, "--head", *deg(head))
    for name in ("cam_left", "cam_right"):
        np.testing.assert_allclose(
            fk["frames"][name], calibrated.placement(name, Q, head), atol=1e-9
        )
    nominal = Robot("puma761")  # the same readings on the report's head are elsewhere
    assert np.abs(nominal.placement("cam_left", Q, head) - fk["frames"]["cam_left"]).max() > 1.0


@pytest.mark.slow
def test_every_head_command_takes_head_config() -> None:
    from .test_cli import run

    for cmd in ("fk", "project", "aim", "triangulate", "view", "render", "mjcf", "workspace"):
        res = run(cmd, "--help")
        assert "--head-config" in res.stdout, cmd
    res = run("aim", "--head-config", "no-such.yaml", "--joints", *["0"] * 6, "700", "1700", "0")
    assert res.returncode != 0 and "Traceback" not in res.stderr
    assert "no-such.yaml" in res.stderr


def test_the_viewer_draws_each_eyes_own_frustum(
    calibrated: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Viewer.show and Viewer.animate draw each eye's frustum with that eye's camera (they
    used the shared one), and a frustum's far corners are that camera's corner rays."""
    pytest.importorskip("meshcat")
    from puma_head import motion, viz

    drawn = []
    frustum = viz._frustum_lines
    monkeypatch.setattr(
        viz, "_frustum_lines", lambda cam, T, d: drawn.append(cam) or frustum(cam, T, d)
    )
    left, right = calibrated.cameras()
    scene = viz.Viewer(calibrated)
    try:
        scene.show(Q, calibrated.aim(POINT, Q))
        scene.animate(motion.drive(calibrated, Q, 1, 5.0), fps=5, trace=False)
    finally:
        scene.close()
    assert len(drawn) >= 4 and drawn == [left, right] * (len(drawn) // 2)  # show, then animate
    lines = frustum(right, np.eye(4), 1000.0)
    corners = right.rays(np.array([[0.0, 0.0], [512.0, 0.0], [512.0, 512.0], [0.0, 512.0]]))
    np.testing.assert_allclose(lines.T[1::4][:4], corners * (1000.0 / corners[:, 2:]) / 1000.0)


# ----------------------------------------------------------------------- one answer, computed once
def test_ik_solutions_carry_the_reason_when_empty(robot: Robot) -> None:
    far = ph.Loc(5000.0, 0.0, 0.0, 0.0, 90.0, 0.0)
    sols = robot.ik_solutions(far)
    assert sols == [] and sols.reason == "out of reach" and "reaches" in sols.detail
    with pytest.raises(Unreachable, match="out of reach") as exc:
        raise sols.error()
    assert exc.value.reason == "out of reach"
    loc = robot.loc(np.radians([0, -30, 60, 0, 40, 0]))
    none = robot.ik_solutions(loc, config="RIGHTY ABOVE FLIP BELOW")
    assert none.reason == "configuration not available"
    with pytest.raises(Unreachable, match="configuration not available"):
        robot.ik_or_raise(loc, config="RIGHTY ABOVE FLIP BELOW")


def test_a_refused_ik_is_solved_once(robot: Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    """cli ik and survey_pose used to solve again only to raise."""
    from puma_head import cli, workspace

    count = {"n": 0}
    solve = ik_mod.solve

    def counting(*a, **k):
        count["n"] += 1
        return solve(*a, **k)

    monkeypatch.setattr(ik_mod, "solve", counting)
    assert cli.main(["ik", "--arm", robot.arm, "5000", "0", "0", "0", "90", "0"]) != 0
    assert count["n"] == 1
    count["n"] = 0
    with pytest.raises(Unreachable, match="survey pose"):
        workspace.survey_pose(Robot(robot.arm), 5000.0, 0.0, 0.0)
    assert count["n"] == 1


def test_config_of_is_the_words_ik_gives(robot: Robot, rng: np.random.Generator) -> None:
    seen = set()
    for q in random_q(robot, rng, 400):
        sols = robot.ik_solutions(robot.loc(q), near=q)
        assert np.abs(sols[0].q - q).max() < 1e-7
        words = ik_mod.config_of(q, robot)
        assert words == sols[0].config, (np.degrees(q), words, sols[0].config)
        seen.add(words)
    assert len(seen) == 8  # every branch was reached
    qs = random_q(robot, rng, 50)
    batch = ik_mod.config_of(qs, robot)
    assert batch.shape == (50,) and list(batch) == [ik_mod.config_of(q, robot) for q in qs]
    with pytest.raises(BadInput, match="q"):
        ik_mod.config_of(np.zeros(5), robot)


# ----------------------------------------------------------------------- one vocabulary
def test_one_vocabulary() -> None:
    from puma_head import description, head, model, sim

    assert model.HEAD_JOINTS is head.HEAD_JOINTS and model.ARM_JOINTS is description.ARM_JOINTS
    assert sim.EYES is head.EYES
    assert ph.workspace.manipulability is ph.gaze.manipulability
    for name in ("robot_batch", "to_t6", "loc_matrix", "LIMIT_TOL", "WRIST_SINGULAR_SIN"):
        assert name not in ik_mod.__all__


def test_manipulability_is_one_quantity(robot: Robot, rng: np.random.Generator) -> None:
    qs = random_q(robot, rng, 20)
    batch = ph.gaze.manipulability(robot, qs)
    for q, w in zip(qs, batch):
        J = robot.jacobian(q, warn=False)
        J[:3] /= 1000.0
        assert w == pytest.approx(abs(np.linalg.det(J)), rel=1e-9)
        assert ph.gaze.manipulability(robot, q) == w
        # frames rigid to link 6 share it; one before the wrist does not
        assert ph.gaze.manipulability(robot, q, "flange") == w
    assert ph.gaze.manipulability(robot, qs[0], "link3") == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(ph.gaze.manipulability(robot, np.full((2, 6), np.nan))).all()
    with pytest.raises(BadInput, match="finite"):
        ph.gaze.manipulability(robot, np.full(6, np.nan))


def test_viz_scene_is_a_deprecated_viewer(monkeypatch: pytest.MonkeyPatch) -> None:
    from puma_head import viz

    made = []
    monkeypatch.setattr(viz.Viewer, "__init__", lambda self, robot, **kw: made.append(kw))
    assert issubclass(viz.Scene, viz.Viewer)
    with pytest.warns(DeprecationWarning, match=r"viz.Scene is deprecated .*viz\.Viewer"):
        scene = viz.Scene(Robot("puma761"), zmq_url="tcp://127.0.0.1:6000")
    assert isinstance(scene, viz.Viewer) and made == [{"zmq_url": "tcp://127.0.0.1:6000"}]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        viz.Viewer(Robot("puma761"))  # the new name does not warn


def test_print_robot_says_what_it_is(calibrated: Robot, head_yaml: Path) -> None:
    assert str(Robot("puma560", head=False)).startswith("Robot: puma560 with no head; TOOL")
    assert str(head_yaml) in str(calibrated) and "puma761" in repr(calibrated)


def test_print_robot_says_exactly_what_it_is(calibrated: Robot, head_yaml: Path) -> None:
    """str(Robot): the arm, which head (calibrated, from where), the TOOL and a BASE."""
    tool = "TOOL TRANS(0, 0, 0, 90, -90, 0)"
    assert str(Robot("puma761")) == f"Robot: puma761 with the Rochester head; {tool}"
    assert str(Robot("puma560", head=False)) == f"Robot: puma560 with no head; {tool}"
    assert str(calibrated) == (
        f"Robot: puma761 with the Rochester head, calibrated ({head_yaml}); {tool}"
    )
    r = Robot("puma761")
    B = np.eye(4)
    B[:3, 3] = [100.0, -50.0, 20.25]
    B[:2, :2] = [[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]]
    r.set_base(B)
    assert (
        str(r) == f"Robot: puma761 with the Rochester head; {tool}, BASE at [100.0, -50.0, 20.25]"
    )
    np.testing.assert_array_equal(r.base, B)


def test_a_base_moves_the_si_model_as_it_moves_the_mm_one(rng: np.random.Generator) -> None:
    """BASE is set on both models: the SI one (dynamics, Jacobians) places every frame where
    the millimetre one does, /1000, and its Jacobians turn with the BASE."""
    import pinocchio as pin

    r = Robot("puma761")
    B = np.eye(4)
    B[:3, 3] = [300.0, -120.0, 40.0]
    B[:2, :2] = [[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]]
    r.set_base(B)
    for _ in range(5):
        q = rng.uniform(r.lower[:6], r.upper[:6])
        x = r.config_vector(q)
        pin.framesForwardKinematics(r.model, r.data, x)
        for frame in ("flange", "tool", "cam_left", "cam_right", "link2"):
            T_si = r.data.oMf[r.frame_id(frame)].homogeneous
            T_mm = r.placement(frame, q)
            np.testing.assert_allclose(T_si[:3, :3], T_mm[:3, :3], atol=1e-12)
            np.testing.assert_allclose(T_si[:3, 3] * 1000.0, T_mm[:3, 3], atol=1e-9)


def test_a_base_carries_every_frame_but_lab_with_it(rng: np.random.Generator) -> None:
    """VAL's BASE moves the whole arm in LAB: every frame, the base's own fixed frames and the
    links' alike, is BASE times where it was; LAB stays put."""
    plain, based = Robot("puma761"), Robot("puma761")
    B = np.eye(4)
    B[:3, 3] = [300.0, -120.0, 40.0]
    B[:2, :2] = [[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]]
    based.set_base(B)
    names = [n for n in plain.frames if n != "lab"]
    fixed = {f.name for f in plain.mm_model.frames if f.parentJoint == 0} & set(names)
    assert fixed  # the base's own fixed frames are among them (base_link)
    for _ in range(3):
        q, head = rng.uniform(plain.lower[:6], plain.upper[:6]), rng.uniform(-0.3, 0.3, 3)
        for name in names:
            np.testing.assert_allclose(
                based.placement(name, q, head),
                B @ plain.placement(name, q, head),
                atol=1e-9,
                err_msg=name,
            )
        np.testing.assert_array_equal(based.placement("lab", q, head), np.eye(4))
