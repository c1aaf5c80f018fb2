"""Collision geometry, the SRDF, complete inertials, the bare arm, the head macro, loaders."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import puma_head as ph
from puma_head import JntAng, Rig, Robot, description
from puma_head.collision import PATH_MARGIN_M, model_name, srdf_string
from puma_head.exceptions import BadInput, SelfCollision

from .conftest import random_head, random_q

REPO = Path(__file__).resolve().parents[1]
ROBOTS = [("puma560", True), ("puma761", True), ("puma560", False), ("puma761", False)]
#: READY with the wrist folded back to its limits (J4 -110, J5 100 deg): the neck is 8.6 mm
#: into the forearm.
FOLDED_560 = np.radians([0, -90, 90, -110, 100, 30])


@pytest.fixture(scope="module")
def bots() -> dict[tuple[str, bool], Robot]:
    return {(a, h): Robot(a, head=h) for a, h in ROBOTS}


def _sample(robot: Robot, rng: np.random.Generator, n: int):
    for _ in range(n):
        yield random_q(robot, rng), (random_head(robot, rng) if robot.has_head else np.zeros(3))


# ------------------------------------------------------------------ SRDF and named states
@pytest.mark.slow
@pytest.mark.parametrize(("arm", "head"), [*ROBOTS, (None, True)])
def test_committed_srdf_is_the_sampled_one(arm, head) -> None:
    """`make urdf` writes it; regenerating with the same seed gives the same file."""
    committed = (REPO / "urdf" / f"{model_name(arm, head)}.srdf").read_text(encoding="utf-8")
    assert committed == srdf_string(arm, head), "stale SRDF: run `make urdf`"
    root = ET.fromstring(committed)
    reasons = {e.get("reason") for e in root.findall("disable_collisions")}
    assert reasons <= {"Adjacent", "Never", "Always"} and "Adjacent" in reasons
    assert "10000 random in-limit configurations" in committed


def test_named_states(bots, monkeypatch: pytest.MonkeyPatch) -> None:
    from puma_head import collision

    monkeypatch.setattr(collision, "_STATES", {})  # read the SRDFs here, whatever ran before
    r = bots[("puma761", True)]
    assert r.named_states == ("zero", "ready", "init")
    assert bots[("puma560", True)].named_states == ("zero", "ready")
    q, head = r.named_state("ready")
    np.testing.assert_allclose(q, np.radians([0, -90, 90, 0, 0, 0]))
    np.testing.assert_array_equal(head, np.zeros(3))
    assert r.loc(r.named_state("init")[0]) == ph.Loc(650, 190.13, 975, 90, -90, 0)  # INIT
    with pytest.raises(BadInput, match="no named state 'home'; this model has zero, ready"):
        r.named_state("home")
    q[:] = 1.0  # the SRDF is read once: what a caller does to a copy does not come back
    np.testing.assert_allclose(r.named_state("ready")[0], np.radians([0, -90, 90, 0, 0, 0]))
    assert len(collision._STATES) == 2  # once per SRDF
    bare = bots[("puma560", False)]
    assert bare.named_states == ("zero", "ready")
    np.testing.assert_array_equal(bare.named_state("ready")[1], np.zeros(3))


def test_named_and_demo_poses_are_collision_free(bots) -> None:
    poses = [
        JntAng(10, -35, 75, 0, 35, 0),  # make demo's working pose, examples 04 and 08
        JntAng(10, -30, 60, 5, 20, 0),  # example 02
        JntAng(20, -60, 150, 30, 40, 50),  # example 03
        JntAng(0, -35, 70, 0, 30, 0),  # example 06
        JntAng(0, -40, 80, 0, 30, 0),  # example 06's orbit
    ]
    for r in bots.values():
        for name in r.named_states:
            assert not r.in_collision(*r.named_state(name)), (r.arm, name)
            assert r.distance(*r.named_state(name)) > 0.0
        for p in poses:
            assert not r.in_collision(p.radians), (r.arm, p)


# ------------------------------------------------------------------ self-collision
def test_the_head_strikes_the_forearm_when_the_wrist_folds_back(bots) -> None:
    r = bots[("puma560", True)]
    assert ("link4", "neck") in r.collisions(FOLDED_560)
    assert r.in_collision(FOLDED_560) and r.distance(FOLDED_560) <= 0.0
    assert not bots[("puma560", False)].in_collision(FOLDED_560)  # the bare arm does not
    with pytest.raises(ph.exceptions.Unreachable, match="self-collision"):
        r.ik_or_raise(r.loc(FOLDED_560), collision_free=True)  # every solution folds so


def test_ik_can_drop_the_colliding_solutions(bots, rng) -> None:
    r = bots[("puma560", True)]
    for q in random_q(r, rng, 3000):
        sols = r.ik(r.loc(q))
        hit = [r.in_collision(s) for s in sols]
        if any(hit) and not all(hit):
            free = r.ik(r.loc(q), collision_free=True)
            assert len(free) == hit.count(False)
            np.testing.assert_array_equal(free, sols[~np.array(hit)])
            return
    pytest.fail("no pose with both colliding and free solutions in 3000 samples")


@pytest.mark.parametrize(("arm", "head"), ROBOTS)
def test_in_collision_agrees_with_pinocchio_on_the_urdf_and_srdf(arm, head, bots, rng) -> None:
    """The check against Pinocchio's own computeCollisions on the loaded URDF + SRDF."""
    r = bots[(arm, head)]
    w = ph.load(model_name(arm, head))
    hits = 0
    for q, h in _sample(r, rng, 400):
        x = np.concatenate([q, h])[: w.model.nq]
        theirs = pin.computeCollisions(
            w.model, w.data, w.collision_model, w.collision_data, x, False
        )
        assert r.in_collision(q, h) == bool(theirs)
        assert bool(r.collisions(q, h)) == bool(theirs)
        hits += bool(theirs)
    assert 0 < hits < 400  # some samples collide, most do not


@pytest.mark.parametrize(("arm", "head"), ROBOTS)
def test_distance_is_mujocos_least_distance_over_the_checked_pairs(arm, head, bots, rng) -> None:
    """Robot.distance [mm] against MuJoCo's mj_geomDistance [m] on the same URDF, pair by pair
    among those the SRDF checks: agreeing to 0.01 mm (seen: 0.0014 mm at worst)."""
    mujoco = pytest.importorskip("mujoco")
    r = bots[(arm, head)]
    m = mujoco.MjModel.from_xml_path(str(REPO / "urdf" / f"{model_name(arm, head)}.urdf"))
    d = mujoco.MjData(m)
    geoms: dict[str, list[int]] = {}
    for g in range(m.ngeom):
        if m.geom_contype[g] or m.geom_conaffinity[g]:
            geoms.setdefault(m.body(m.geom_bodyid[g]).name, []).append(g)
    checked = {tuple(sorted(p)) for p in r._checker().pairs}
    adr = [m.joint(n).qposadr[0] for n in r.joint_names]
    ours, theirs = [], []
    for q, h in _sample(r, rng, 30):
        d.qpos[adr] = np.concatenate([q, h])[: len(adr)]
        mujoco.mj_forward(m, d)
        least = min(
            mujoco.mj_geomDistance(m, d, ga, gb, 2.0, None)
            for a, b in checked
            for ga in geoms[a]
            for gb in geoms[b]
        )
        ours.append(r.distance(q, h))
        theirs.append(1000.0 * least)
    np.testing.assert_allclose(ours, theirs, rtol=0.0, atol=0.01)
    assert max(ours) > 20.0  # far enough apart that a scale error shows


@pytest.mark.parametrize(("arm", "head"), ROBOTS)
def test_mujoco_sees_the_same_collisions(arm, head, bots, rng) -> None:
    """MuJoCo's contact list, among the pairs the SRDF checks, against ours."""
    mujoco = pytest.importorskip("mujoco")
    r = bots[(arm, head)]
    m = mujoco.MjModel.from_xml_path(str(REPO / "urdf" / f"{model_name(arm, head)}.urdf"))
    d = mujoco.MjData(m)
    moving = {m.body(i).name for i in range(m.nbody) if m.body_mass[i] > 0}
    for b in moving:
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body(b).id]
        assert any(m.geom_contype[g] and m.geom_conaffinity[g] for g in geoms), b
    checked = {tuple(sorted(p)) for p in r._checker().pairs}
    adr = [m.joint(n).qposadr[0] for n in r.joint_names]
    agree = total = 0
    for q, h in _sample(r, rng, 300):
        d.qpos[adr] = np.concatenate([q, h])[: len(adr)]
        mujoco.mj_forward(m, d)
        theirs = set()
        for c in d.contact[: d.ncon]:
            pair = tuple(
                sorted((m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name))
            )
            if pair in checked and c.dist < -1e-4:  # touching by more than 0.1 mm
                theirs.add(pair)
        ours = set(r.collisions(q, h))
        total += 1
        agree += theirs <= ours and (not ours or bool(theirs) or r.distance(q, h) > -2.0)
    assert agree / total >= 0.98
    d.qpos[adr[:6]] = FOLDED_560 if arm == "puma560" else d.qpos[adr[:6]]
    if arm == "puma560" and head:
        mujoco.mj_forward(m, d)
        names = {
            tuple(
                sorted((m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name))
            )
            for c in d.contact[: d.ncon]
        }
        assert ("link4", "neck") in names  # MuJoCo sees the head strike the forearm too


def test_a_base_set_after_a_query_moves_the_bases_shape_too(rng) -> None:
    """The base's collision shape hangs from the model's root: a BASE set after the first
    query (VAL's BASE in a program) moves it with the arm, so every pair keeps the distance
    it had, as on a robot made with that BASE; the shape left where it was put the arm
    0.985 m from it, then 1.006 m."""

    def pairs(robot: Robot, q: np.ndarray) -> np.ndarray:
        checker = robot._checker()
        d = checker._datas
        x = robot.config_vector(q)
        pin.computeDistances(checker.model, d.data, checker.geometry, d.geometry, x)
        return np.array([r.min_distance for r in d.geometry.distanceResults])

    B = np.eye(4)
    B[:3, :3], B[:3, 3] = pin.utils.rotate("z", 0.7), (300.0, -120.0, 40.0)
    late, early = Robot("puma560"), Robot("puma560", base=B)
    qs = [random_q(late, rng) for _ in range(20)]
    before = np.array([pairs(late, q) for q in qs])
    late.set_base(B)
    after, want = np.array([pairs(late, q) for q in qs]), np.array([pairs(early, q) for q in qs])
    np.testing.assert_allclose(after, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-12)  # rigid: nothing moved


def test_the_rig_refuses_a_self_colliding_target(rng) -> None:
    rig = Rig("puma560")
    before = (rig.q, rig.head, rig.tool)
    # the path from zero folds the wrist onto the neck before it gets there
    pattern = r"self-collision at sample \d+ of \d+ \([\d.]+ s\) of the path: link4 with neck"
    with pytest.raises(SelfCollision, match=pattern) as e:
        rig.move(JntAng.from_radians(FOLDED_560))
    assert ("link4", "neck") in e.value.pairs
    assert isinstance(e.value, ph.PumaHeadError)
    np.testing.assert_array_equal(rig.q, before[0])
    # a pose from which the head, turned, strikes the arm: found by sampling
    r = rig.robot
    for q in random_q(r, rng, 4000):
        if r.in_collision(q):
            continue
        for h in random_head(r, rng, 5):
            if r.in_collision(q, h):
                rig2 = Rig("puma560")
                rig2.move(JntAng.from_radians(q))
                head = rig2.head
                with pytest.raises(SelfCollision, match="with these head angles"):
                    rig2.move_head(*h)
                np.testing.assert_array_equal(rig2.head, head)
                return
    pytest.fail("no head pose that collides was found")


def test_the_srdf_leaves_only_the_pairs_that_can_touch(bots) -> None:
    """The checker keeps the SRDF's enabled pairs only: a few dozen of the 136 link pairs."""
    r = bots[("puma560", True)]
    pairs = {tuple(sorted(p)) for p in r._checker().pairs}
    root = ET.parse(REPO / "urdf" / "puma560_head.srdf").getroot()
    disabled = {
        tuple(sorted((e.get("link1"), e.get("link2")))) for e in root.findall("disable_collisions")
    }
    assert not pairs & disabled
    assert ("link4", "neck") in pairs and ("link1", "link2") not in pairs
    assert 10 <= len(pairs) < 60


# ------------------------------------------------------------------ inertials, PyBullet
@pytest.mark.parametrize("file", sorted(description.URDF_FILES))
def test_every_link_has_a_valid_inertial(file: str) -> None:
    root = ET.parse(REPO / "urdf" / file).getroot()
    children = {j.find("child").get("link") for j in root.findall("joint")}
    roots = [e for e in root.findall("link") if e.get("name") not in children]
    assert [e.get("name") for e in roots] == ["flange" if file == "rochester_head.urdf" else "lab"]
    # KDL (so robot_state_publisher) refuses an inertia on the root: it has none
    assert roots[0].find("inertial") is None
    for link in root.findall("link"):
        if link is roots[0]:
            continue
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        mass = float(inertial.find("mass").get("value"))
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        inertia = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        if mass == 0.0:
            assert not inertia.any(), link.get("name")
            assert link.find("visual") is None or link.get("name") == "base_link"
            continue
        w = np.linalg.eigvalsh(inertia)
        assert mass > 0 and w.min() > 0, link.get("name")  # positive definite
        a, b, c = np.sort(w)
        assert c <= a + b + 1e-12, link.get("name")  # the triangle inequality


#: [m, and rotation entries] PyBullet's link poses against Pinocchio's. The PyPI wheel builds
#: Bullet in single precision (btScalar is float): positions differ by multiples of 2^-28 m
#: and rotations by ~2e-7, so the 1e-9 m the issue asked for cannot be met by any URDF.
PYBULLET_ATOL = 1e-6

_PYBULLET = """
import json, sys
import numpy as np
import pybullet as p
p.connect(p.DIRECT)
body = p.loadURDF(sys.argv[1], useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
n = p.getNumJoints(body)
masses = [p.getDynamicsInfo(body, j)[0] for j in range(-1, n)]
rng = np.random.default_rng(3)
poses = []
for _ in range(20):
    q = {}
    for j in range(p.getNumJoints(body)):
        info = p.getJointInfo(body, j)
        if info[2] == p.JOINT_REVOLUTE:
            v = float(rng.uniform(info[8], info[9]))
            p.resetJointState(body, j, v)
            q[info[1].decode()] = v
    links = {}
    for j in range(p.getNumJoints(body)):
        s = p.getLinkState(body, j, computeForwardKinematics=True)
        links[p.getJointInfo(body, j)[12].decode()] = [list(s[4]), list(s[5])]
    poses.append([q, links])
print("RESULT" + json.dumps({"masses": masses, "poses": poses}))
"""


@pytest.mark.parametrize("file", sorted(description.URDF_FILES))
def test_pybullet_loads_every_urdf_with_its_own_inertials(file: str) -> None:
    import json

    pytest.importorskip("pybullet")
    res = subprocess.run(
        [sys.executable, "-c", _PYBULLET, str(REPO / "urdf" / file)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    # only the root, fixed to the world, has no inertial (PyBullet warns once, and a fixed base
    # has mass 0 there anyway); every other link keeps its own
    assert (res.stdout + res.stderr).count("No inertial data") == 1
    out = json.loads(res.stdout.split("RESULT", 1)[1])
    root = ET.parse(REPO / "urdf" / file).getroot()
    total = sum(float(e.find("inertial/mass").get("value")) for e in root.findall("link[inertial]"))
    assert out["masses"][0] == 0.0
    assert sum(out["masses"]) == pytest.approx(total, abs=1e-9)
    model = pin.buildModelFromUrdf(str(REPO / "urdf" / file))
    data = model.createData()
    for q, links in out["poses"]:
        x = pin.neutral(model)
        for name, v in q.items():
            x[model.joints[model.getJointId(name)].idx_q] = v
        pin.framesForwardKinematics(model, data, x)
        for name, (pos, quat) in links.items():
            M = data.oMf[model.getFrameId(name)]
            np.testing.assert_allclose(pos, M.translation, atol=PYBULLET_ATOL)
            R = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
            np.testing.assert_allclose(R, M.rotation, atol=PYBULLET_ATOL)


# ------------------------------------------------------------------ the bare arm
def test_the_bare_arm(bots) -> None:
    bare, full = bots[("puma560", False)], bots[("puma560", True)]
    assert bare.model.nq == 6 and not bare.has_head
    assert {"lab", "t6", "nulltool", "flange", "tool"} <= set(bare.frames)
    assert not {"cam_left", "neck"} & set(bare.frames)
    q = np.radians([10, -30, 60, 5, 20, 0])
    for frame in ("t6", "flange", "tool", "link3"):
        np.testing.assert_allclose(bare.placement(frame, q), full.placement(frame, q), atol=1e-12)
    assert bare.loc(q) == full.loc(q)
    for call in (
        lambda: bare.project([0, 0, 1000], q, np.zeros(3), "left"),
        lambda: bare.aim([0, 0, 1000], q),
        lambda: bare.campos(np.zeros(3), "left"),
        lambda: bare.image_jacobian([0, 0, 1000], q, np.zeros(3), "left"),
        lambda: bare.placement("flange", q, (0.1, 0, 0)),
    ):
        with pytest.raises(BadInput, match=r"need the head, and this is the bare puma560"):
            call()
    with pytest.raises(BadInput, match="head must be True or False"):
        Robot("puma560", head="no")


# ------------------------------------------------------------------ loaders
@pytest.mark.parametrize("name", description.MODELS)
def test_load_gives_a_robot_wrapper_that_agrees_with_robot(name: str, rng) -> None:
    w = ph.load(name)
    assert isinstance(w, pin.RobotWrapper)
    assert w.collision_model.ngeoms > 0 and w.visual_model.ngeoms > 0
    assert len(w.collision_model.collisionPairs) > 0
    if name == "rochester_head":
        return
    arm, head = name.split("_")[0], name.endswith("_head")
    r = Robot(arm, head=head)
    for q, h in _sample(r, rng, 20):
        x = np.concatenate([q, h])[: w.model.nq]
        w.framesForwardKinematics(x)
        for frame in ("flange", "t6", "link4") + (("cam_left",) if head else ()):
            M = w.data.oMf[w.model.getFrameId(frame)].homogeneous.copy()
            M[:3, 3] *= 1000.0
            np.testing.assert_allclose(M, r.placement(frame, q, h), atol=1e-9)
    # one damped least-squares IK step toward a nearby pose reduces the error
    fid = w.model.getFrameId("t6")
    x0 = pin.neutral(w.model)
    x0[:6] = np.radians([10, -40, 80, 0, 30, 0])
    target = w.framesForwardKinematics(x0 + 0.05) or w.data.oMf[fid].copy()
    w.framesForwardKinematics(x0)
    err0 = pin.log6(w.data.oMf[fid].actInv(target)).vector
    J = pin.computeFrameJacobian(w.model, w.data, x0, fid, pin.LOCAL)
    step = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err0)
    x1 = pin.integrate(w.model, x0, step)
    w.framesForwardKinematics(x1)
    err1 = pin.log6(w.data.oMf[fid].actInv(target)).vector
    assert np.linalg.norm(err1) < 0.1 * np.linalg.norm(err0)
    assert r.wrapper.model is r.model and r.wrapper.collision_model.ngeoms > 0


def test_yourdfpy_model_has_the_collision_scene() -> None:
    u = ph.yourdfpy_model("puma560_head")
    assert u.collision_scene is not None
    with_shapes = [link for link in u.robot.links if link.collisions]
    assert sum(len(link.collisions) for link in with_shapes) == 19  # on 11 links
    assert len(u.collision_scene.graph.nodes_geometry) == len(with_shapes) == 11
    with pytest.raises(BadInput, match="name must be one of 'puma560'"):
        ph.load("puma600")


# ------------------------------------------------------------------ the head macro
def test_two_heads_with_prefixes_in_a_users_xacro_outside_the_repo(tmp_path: Path) -> None:
    """The plain PyPI xacro, a file in another folder, the macro included by path, twice."""
    macro = (REPO / "urdf" / "rochester_head.xacro").resolve()
    user = tmp_path / "elsewhere" / "two_heads.urdf.xacro"
    user.parent.mkdir()
    user.write_text(
        textwrap.dedent(
            f"""\
            <?xml version="1.0"?>
            <robot name="two_heads" xmlns:xacro="http://www.ros.org/wiki/xacro">
              <xacro:include filename="{macro}"/>
              <link name="world"/>
              <xacro:rochester_head parent="world" prefix="a_">
                <origin xyz="0.1 0.2 1.0" rpy="0.3 -0.2 0.1"/>
              </xacro:rochester_head>
              <xacro:rochester_head parent="world" prefix="b_">
                <origin xyz="1 0 1" rpy="0 0 1.5707963267948966"/>
              </xacro:rochester_head>
            </robot>
            """
        ),
        encoding="utf-8",
    )
    xacro = Path(sys.executable).parent / "xacro"
    res = subprocess.run(
        [str(xacro), str(user)], capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert res.returncode == 0, res.stderr
    model = pin.buildModelFromXML(res.stdout)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    head = pin.buildModelFromUrdf(str(REPO / "urdf" / "rochester_head.urdf"))
    hd = head.createData()
    pin.framesForwardKinematics(head, hd, pin.neutral(head))
    for prefix, xyz, rpy in (
        ("a_", (0.1, 0.2, 1.0), (0.3, -0.2, 0.1)),
        ("b_", (1, 0, 1), (0, 0, np.pi / 2)),
    ):
        origin = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz, dtype=float))
        for cam in ("cam_left", "cam_right", "cam_left_optical_frame"):
            M = data.oMf[model.getFrameId(prefix + cam)]
            expect = origin * hd.oMf[head.getFrameId(cam)]
            np.testing.assert_allclose(M.homogeneous, expect.homogeneous, atol=1e-12)
    assert model.nq == 6  # two heads, three joints each


def test_ros_frames(bots) -> None:
    r = bots[("puma761", True)]
    q, h = np.radians([10, -30, 60, 5, 20, 0]), np.radians([5, 10, -10])
    for eye in ("left", "right"):
        cam = r.placement(f"cam_{eye}", q, h)
        np.testing.assert_allclose(r.placement(f"cam_{eye}_optical_frame", q, h), cam, atol=1e-12)
        link = r.placement(f"cam_{eye}_link", q, h)
        np.testing.assert_allclose(link[:3, 3], cam[:3, 3], atol=1e-12)
        np.testing.assert_allclose(link[:3, 0], cam[:3, 2], atol=1e-12)  # X forward
        np.testing.assert_allclose(link[:3, 1], -cam[:3, 0], atol=1e-12)  # Y left
        np.testing.assert_allclose(link[:3, 2], -cam[:3, 1], atol=1e-12)  # Z up
    assert (REPO / "package.xml").is_file()


def test_the_head_on_a_ur5_sits_as_on_the_puma(bots) -> None:
    """examples/07: tool0 -> cam_left on the UR5 equals T6 -> cam_left on the Puma (head zero)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("ex07", REPO / "examples" / "07_head_on_ur5.py")
    ex07 = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex07)
    model = ex07.ur5_with_head()
    data = model.createData()
    x = pin.neutral(model)
    x[:6] = np.radians([10, -80, 70, -60, -90, 20])
    pin.framesForwardKinematics(model, data, x)
    tool0_cam = data.oMf[model.getFrameId("tool0")].actInv(data.oMf[model.getFrameId("cam_left")])
    puma = bots[("puma560", True)]
    T = puma.relative("cam_left", "t6", np.zeros(6))
    np.testing.assert_allclose(tool0_cam.translation * 1000, T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(tool0_cam.rotation, T[:3, :3], atol=1e-12)


def test_the_rig_checks_every_step_of_an_orbit(monkeypatch) -> None:
    """A collision at the orbit's 4th step (stubbed in the checker) refuses the whole orbit."""
    rig = Rig("puma761")
    rig.move(JntAng(0, -40, 80, 0, 30, 0))
    p = rig.flange[:3, :3] @ np.array([69.85, -200.0, 1200.0]) + rig.flange[:3, 3]
    rig.look_at(p)
    angles = np.radians(np.linspace(0, 30, 7))
    _, qs = ph.motion.orbit(
        rig.robot, rig.q, ph.motion.remote_tool(rig.robot, p, rig.q), angles, (1, 0, 0)
    )
    real = rig.robot.collisions

    def collisions(q, head=(0.0, 0.0, 0.0)):
        return [("link4", "neck")] if np.allclose(q, qs[3]) else real(q, head)

    monkeypatch.setattr(rig.robot, "collisions", collisions)
    before = (rig.q, rig.head, rig.tool, len(rig.controller.log))
    with pytest.raises(SelfCollision, match="at step 4 of 7 of the orbit: link4 with neck"):
        rig.orbit(p, angles, axis=(1, 0, 0))
    assert (rig.tool, len(rig.controller.log)) == before[2:]
    np.testing.assert_array_equal(rig.q, before[0])


# ------------------------------------------------------------------------- paths
def _brute_first(robot, Q, head) -> int | None:
    return next((k for k in range(len(Q)) if robot.in_collision(Q[k], head)), None)


@pytest.fixture(params=["capsules", "compiled", "numpy"])
def advancement(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Conservative advancement on the capsules' bounds (numba loaded), with the compiled
    kernels on coal's queries alone (a description with no capsules), and with numpy's."""
    from puma_head import _kernels

    if request.param == "numpy":
        monkeypatch.setattr(_kernels, "path_travel", lambda: None)
        monkeypatch.setattr(_kernels, "first_unproved", lambda: None)
    else:
        pytest.importorskip("numba")
        if _kernels.first_unproved() is None:
            pytest.skip("PUMA_HEAD_NUMBA=0 turns the compiled kernels off")
    if request.param != "capsules":
        monkeypatch.setattr(_kernels, "capsule_advance", lambda: None)
    return str(request.param)


def _coal_capsules(checker) -> tuple[pin.GeometryModel, pin.GeometryData]:
    """The checker's shapes as coal's own capsules: each cylinder's with its axis and radius,
    each box's along its longest side with the half-diagonal of the other two."""
    import coal

    gm = checker.geometry.copy()
    turn = {0: pin.SE3(pin.utils.rotate("y", np.pi / 2), np.zeros(3)),
            1: pin.SE3(pin.utils.rotate("x", np.pi / 2), np.zeros(3))}  # fmt: skip
    for g in gm.geometryObjects:
        shape = g.geometry
        if isinstance(shape, coal.Cylinder):
            g.geometry = coal.Capsule(shape.radius, 2.0 * shape.halfLength)
        else:
            sides = np.asarray(shape.halfSide)
            axis = int(np.argmax(sides))
            g.placement = g.placement * turn.get(axis, pin.SE3.Identity())
            g.geometry = coal.Capsule(float(np.hypot(*np.delete(sides, axis))), 2.0 * sides[axis])
    return gm, pin.GeometryData(gm)


@pytest.mark.parametrize("arm, head", ROBOTS)
def test_the_capsule_bounds_are_coals_capsules_and_below_each_pairs_distance(
    arm: str, head: bool, bots, rng
) -> None:
    """The compiled bound of each checked pair is the distance of coal's own capsules around
    the two shapes, less the slack (its chain's placements and its segments' closest points,
    to rounding), and never above the shapes' true distance: what proves a path free."""
    pytest.importorskip("numba")
    from puma_head import _kernels

    checker = bots[(arm, head)]._checker()
    caps, kernel = checker.capsules, _kernels.capsule_bounds()
    assert caps is not None and kernel is not None
    gm, gd = _coal_capsules(checker)
    data, d = checker.model.createData(), checker._datas
    lo, hi = checker.model.lowerPositionLimit, checker.model.upperPositionLimit
    out = np.empty(len(checker.pairs))
    tight = 0
    for x in rng.uniform(lo, hi, (300, checker.model.nq)):
        kernel(x, *caps, out)
        pin.computeDistances(checker.model, data, gm, gd, x)
        capsule = np.array([r.min_distance for r in gd.distanceResults])
        apart = capsule > 0.0  # coal's penetration depth of overlapping capsules is not a distance
        np.testing.assert_allclose(
            out[apart], capsule[apart] - _kernels.CAPSULE_SLACK_M, atol=1e-12
        )
        assert (out[~apart] <= 1e-12 - _kernels.CAPSULE_SLACK_M).all()
        pin.computeDistances(checker.model, d.data, checker.geometry, d.geometry, x)
        true = np.array([r.min_distance for r in d.geometry.distanceResults])
        assert (out <= true).all()
        tight += bool((true - out < 0.002).any())
    assert tight > 10  # some bound within 2 mm of its pair: the capsules hug the shapes


def test_a_shape_no_capsule_holds_leaves_the_proof_to_coal(
    bots, rng, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A shape of another kind than a cylinder or a box (a sphere here, a mesh in a user's
    description) gives no capsules: every proof is then coal's queries, with the same answer."""
    pytest.importorskip("numba")
    import coal

    from puma_head import collision

    robot = bots[("puma560", True)]
    checker = collision.SelfCollisionChecker(robot)
    checker.geometry.geometryObjects[0].geometry = coal.Sphere(0.09)
    assert checker.capsules is None
    queries = []
    real = collision.pin.computeDistances
    monkeypatch.setattr(collision.pin, "computeDistances", lambda *a: queries.append(1) or real(*a))
    lo, hi, head = robot.lower[:6], robot.upper[:6], np.zeros(3)
    for _ in range(6):
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        X = np.array([robot.config_vector(q, head) for q in np.linspace(a, b, 200)])
        want = next((k for k, x in enumerate(X) if checker.in_collision(x)), None)
        assert checker.first_collision(X) == want
    assert queries


def test_a_joint_off_the_axes_leaves_the_proof_to_coal(bots, rng) -> None:
    """A description whose joint turns about an axis that is not X, Y or Z (J4 tilted here,
    a revolute Pinocchio calls unaligned) gives no capsules: the compiled chain turns only
    about those three, and would place every shape past J4 wrongly. Coal's queries then
    decide every proof, with the row-by-row answer."""
    pytest.importorskip("numba")
    from types import SimpleNamespace

    from puma_head import collision

    robot = bots[("puma560", True)]
    z = '<axis xyz="0 0 1"/>'
    first = robot.urdf.index(z) + len(z)
    j4 = robot.urdf.index(z, first)  # J1 and J4 turn about z: J4's the second
    urdf = robot.urdf[:j4] + '<axis xyz="0 0.6 0.8"/>' + robot.urdf[j4 + len(z) :]
    model = pin.buildModelFromXML(urdf)
    kinds = [j.shortname() for j in model.joints]
    assert kinds[4] == "JointModelRevoluteUnaligned" and kinds.count(kinds[4]) == 1, kinds
    tilted = SimpleNamespace(model=model, urdf=urdf, arm=robot.arm, has_head=robot.has_head)
    checker = collision.SelfCollisionChecker(tilted)
    assert checker.capsules is None
    lo, hi, found = model.lowerPositionLimit, model.upperPositionLimit, 0
    for k in range(8):  # from a free state; every other path to one in collision
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        while checker.in_collision(a):
            a = rng.uniform(lo, hi)
        while k % 2 and not checker.in_collision(b):
            b = rng.uniform(lo, hi)
        X = np.linspace(a, b, 150)
        want = next((i for i, x in enumerate(X) if checker.in_collision(x)), None)
        assert checker.first_collision(X) == want
        found += want is not None
    assert 4 <= found < 8, found  # paths into a collision and free ones


def test_a_free_path_the_capsules_clear_asks_coal_nothing(
    bots, rng, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Where every pair's capsules stay apart, the compiled pass proves the whole path with no
    coal query; where two capsules touch and the shapes do not, coal decides there, and the
    answer is still the one row-by-row checks give."""
    pytest.importorskip("numba")
    from puma_head import _kernels, collision

    robot = bots[("puma560", True)]
    checker, head = robot._checker(), np.zeros(3)
    queries = []
    real = collision.pin.computeDistances
    monkeypatch.setattr(collision.pin, "computeDistances", lambda *a: queries.append(1) or real(*a))
    caps, bounds = checker.capsules, _kernels.capsule_bounds()
    out = np.empty(len(checker.pairs))
    lo, hi = robot.lower[:6], robot.upper[:6]
    clear = close = 0
    while clear < 10 or close < 5:
        a = rng.uniform(lo, hi)
        Q = a + np.linspace(0.0, 1.0, 200)[:, None] * (rng.uniform(lo, hi) * 0.2)
        if np.any((Q < lo) | (Q > hi)):
            continue
        mins = []
        for q in Q:
            bounds(robot.config_vector(q, head), *caps, out)
            mins.append(out.min())
        want = _brute_first(robot, Q, head)
        before = len(queries)
        assert robot.first_collision(Q, head) == want
        if min(mins) > PATH_MARGIN_M:
            assert len(queries) == before
            clear += 1
        elif want is None:
            assert len(queries) > before
            close += 1


@pytest.mark.parametrize("arm", ["puma560", "puma761"])
def test_a_paths_first_collision_is_the_one_row_by_row_checks_find(
    arm: str, advancement: str, bots, rng
) -> None:
    """With the compiled advancement (once numba is loaded) and with numpy's alone."""
    robot = bots[(arm, True)]
    lo, hi = robot.lower[:6], robot.upper[:6]
    found = 0
    for k in range(60):  # joint lines from free states, half of them into a collision
        head = rng.uniform(robot.lower[6:], robot.upper[6:]) * 0.5
        a = rng.uniform(lo, hi)
        while robot.in_collision(a, head):
            a = rng.uniform(lo, hi)
        b = rng.uniform(lo, hi)
        while k % 2 and not robot.in_collision(b, head):
            b = rng.uniform(lo, hi)
        Q = a + np.linspace(0.0, 1.0, 400)[:, None] * (b - a)
        want = _brute_first(robot, Q, head)
        assert robot.first_collision(Q, head) == want
        X = np.array([robot.config_vector(q, head) for q in Q])  # the checker's whole rows
        assert robot._checker().first_collision(X) == want
        found += want is not None
    assert 30 <= found <= 58, found  # both kinds of path were tried
    with pytest.raises(BadInput, match=r"qs must have shape \(M, 6\)"):
        robot.first_collision(np.zeros(6))
    # a path of no samples has none in collision (its travel's first row does not exist)
    assert robot.first_collision(np.zeros((0, 6))) is None
    assert robot._checker().first_collision(np.zeros((0, robot.model.nq))) is None


def test_a_lone_colliding_sample_inside_a_long_free_stretch_is_found(
    advancement: str, bots, rng
) -> None:
    """A query made past the first sample not yet proved must prove the ones behind it: one
    colliding sample (the path jumps into a collision and back) inside a slow free stretch,
    where each query proves a long way ahead, is the answer, not a sample after it."""
    robot = bots[("puma560", True)]
    lo, hi, head = robot.lower[:6], robot.upper[:6], np.zeros(3)
    hit = rng.uniform(lo, hi)
    while not robot.in_collision(hit, head):
        hit = rng.uniform(lo, hi)
    checked = 0
    while checked < 12:
        a = rng.uniform(lo, hi) * 0.6
        Q = a + np.linspace(0.0, 0.05, 600)[:, None] * rng.normal(size=6)  # slow and short
        if np.any((Q < lo) | (Q > hi)) or _brute_first(robot, Q, head) is not None:
            continue
        i = int(rng.integers(50, 550))
        Q[i] = hit
        assert robot.first_collision(Q, head) == i
        checked += 1


def test_a_path_from_where_the_last_ended_starts_from_its_proof(
    advancement: str, bots, rng, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The rig's motions follow one another: a path that starts where the last one proved
    free ended takes the distances proved there instead of a query, and still finds what
    row-by-row checks find, also into a collision; with the head moved in between, or the
    last path's array changed after its check, the start is queried again."""
    from puma_head import collision

    robot = bots[("puma560", True)]
    lo, hi, head = robot.lower[:6], robot.upper[:6], np.zeros(3)
    queries = []
    real = collision.pin.computeDistances
    monkeypatch.setattr(
        collision.pin, "computeDistances", lambda *a: queries.append(a[4][:6].copy()) or real(*a)
    )
    a = rng.uniform(lo, hi)
    while robot.in_collision(a, head):
        a = rng.uniform(lo, hi)
    skipped = found = 0
    for k in range(40):
        b = rng.uniform(lo, hi)
        while k % 2 and not robot.in_collision(b, head):
            b = rng.uniform(lo, hi)
        Q = a + np.linspace(0.0, 1.0, 300)[:, None] * (b - a)
        want = _brute_first(robot, Q, head)
        before = len(queries)
        assert robot.first_collision(Q, head) == want
        asked = queries[before:]
        skipped += not asked or not np.array_equal(asked[0], Q[0])  # no query at its start
        found += want is not None
        if want is None:
            a = Q[-1]  # the next path starts where this one, proved free, ended
        else:
            a = Q[0]  # start again from a free state no proof ended at
    assert found >= 15 and skipped >= 5
    # the head moved between two paths: the arm's joints match, the configuration does not
    q = rng.uniform(lo, hi)
    h2 = rng.uniform(robot.lower[6:], robot.upper[6:])
    while robot.in_collision(q, head) or not robot.in_collision(q, h2):
        q, h2 = rng.uniform(lo, hi), rng.uniform(robot.lower[6:], robot.upper[6:])
    assert robot.first_collision(np.array([q - 0.01, q]), head) is None
    assert robot.first_collision(np.array([q, q]), h2) == 0
    # an array changed after its check: its end is the one the check saw (the checker's own
    # rows, which it does not copy otherwise)
    checker = robot._checker()
    P = np.array([robot.config_vector(q - 0.01, head), robot.config_vector(q, head)])
    assert checker.first_collision(P) is None
    c = rng.uniform(lo, hi)
    while not robot.in_collision(c, head):
        c = rng.uniform(lo, hi)
    P[-1] = robot.config_vector(c, head)
    assert checker.first_collision(P[-1:].copy()) == 0


def test_what_a_free_path_leaves_at_its_end_is_at_most_each_pairs_distance_there(bots, rng) -> None:
    """The distances a proved path hands to the next one, at its last sample, are lower bounds
    of the pairs' true distances there (the last query's, less what the travel since could
    close): a bound that kept the last query's distances overstates pairs that closed since."""
    robot = bots[("puma560", True)]
    checker = robot._checker()
    lo, hi, head = robot.lower[:6], robot.upper[:6], np.zeros(3)
    checked = closer = 0
    while checked < 30:
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        Q = a + np.linspace(0.0, 1.0, 400)[:, None] * (b - a)
        if robot.first_collision(Q, head) is not None:
            continue
        end, bound = checker._datas.end
        np.testing.assert_array_equal(end, robot.config_vector(Q[-1], head))
        d = checker._datas
        pin.computeDistances(checker.model, d.data, checker.geometry, d.geometry, end)
        true = np.array([r.min_distance for r in d.geometry.distanceResults])
        assert (bound <= true + 1e-12).all() and (bound > PATH_MARGIN_M).all()
        closer += bool((bound < true - 1e-6).any())
        checked += 1
    assert closer > 20  # the bounds are below the truth, not equal to it


def test_the_pair_weights_bound_how_fast_each_pair_can_close(bots, rng) -> None:
    """d(q + dq) >= d(q) - W |dq| for every checked pair: the bound conservative advancement
    rests on (a weight that left out a link's length or its shape's radius fails it)."""
    robot = bots[("puma761", True)]
    checker = robot._checker()
    W = checker.pair_weights
    geom = checker.geometry_data

    def pair_distances(x: np.ndarray) -> np.ndarray:
        pin.computeDistances(checker.model, checker.data, checker.geometry, geom, x)
        return np.array([r.min_distance for r in geom.distanceResults])

    worst = 0.0
    for _ in range(300):
        x = robot.config_vector(rng.uniform(robot.lower[:6], robot.upper[:6]))
        dx = rng.normal(0.0, 0.05, x.size)
        d0, d1 = pair_distances(x), pair_distances(x + dx)
        closing = d0 - d1
        bound = W @ np.abs(dx)
        assert np.all(closing <= bound + 1e-9), np.max(closing - bound)
        worst = max(worst, float(np.max(np.where(bound > 0, closing / bound, 0.0))))
    assert worst > 0.05  # the bound is not idle: some pair closes at a fair part of it


@pytest.mark.parametrize("model", ["puma560_head", "puma761_head"])
def test_pybullet_and_mujoco_find_no_self_contact_at_rest(model: str) -> None:
    """Without the SRDF: PyBullet's self-collision (with and without EXCLUDE_PARENT) and
    MuJoCo's own contacts, at every named state. The eyes were 5.4 mm into the platform."""
    import mujoco
    import pybullet as pb

    robot = Robot(model.removesuffix("_head"))
    path = str(description.urdf_dir() / f"{model}.urdf")
    joints = (*description.ARM_JOINTS, "altitude", "azimuth_left", "azimuth_right")
    both = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    for flags in (pb.URDF_USE_SELF_COLLISION, both):
        cid = pb.connect(pb.DIRECT)
        try:
            body = pb.loadURDF(path, useFixedBase=True, flags=flags, physicsClientId=cid)
            index = {
                pb.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
                for j in range(pb.getNumJoints(body, physicsClientId=cid))
            }
            for name in robot.named_states:
                x = np.concatenate(robot.named_state(name))
                for j, v in zip(joints, x):
                    pb.resetJointState(body, index[j], v, physicsClientId=cid)
                pb.performCollisionDetection(physicsClientId=cid)
                touching = [c for c in pb.getContactPoints(body, body, physicsClientId=cid)
                            if c[8] <= 0.0]  # fmt: skip
                assert not touching, (flags, name, [(c[3], c[4], c[8]) for c in touching])
        finally:
            pb.disconnect(cid)
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    for name in robot.named_states:
        x = np.concatenate(robot.named_state(name))
        for j, v in zip(joints, x):
            d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]] = v
        mujoco.mj_forward(m, d)
        assert all(d.contact[k].dist > 0 for k in range(d.ncon)), name


@pytest.mark.parametrize("model", sorted(description.MODELS))
def test_links_a_joint_joins_never_come_within_a_millimetre(model: str) -> None:
    """Every pair the SRDF calls Adjacent, at every named state and 10 000 random in-limit
    states: at least 1 mm apart (the shapes keep 2-3 mm by construction), so a tool that does
    not read the SRDF finds no contact anywhere. The upper arm lay inside the elbow's hub, 87 mm
    deep, and the platform's plate swung 15.7 mm into the neck."""
    urdf = (REPO / "urdf" / f"{model}.urdf").read_text(encoding="utf-8")
    srdf = ET.parse(REPO / "urdf" / f"{model}.srdf").getroot()
    adjacent = {
        frozenset((e.get("link1"), e.get("link2")))
        for e in srdf.findall("disable_collisions")
        if e.get("reason") == "Adjacent"
    }
    m = pin.buildModelFromXML(urdf)
    gm = pin.buildGeomFromUrdfString(m, urdf, pin.GeometryType.COLLISION)
    links = [m.frames[g.parentFrame].name for g in gm.geometryObjects]
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            if frozenset((links[i], links[j])) in adjacent:
                gm.addCollisionPair(pin.CollisionPair(i, j))
    assert {frozenset((links[p.first], links[p.second])) for p in gm.collisionPairs} == adjacent
    gd, data = pin.GeometryData(gm), m.createData()
    rng = np.random.default_rng(34)
    states = [np.zeros(m.nq)]
    for gs in srdf.findall("group_state"):
        x = np.zeros(m.nq)
        for e in gs.findall("joint"):
            x[m.joints[m.getJointId(e.get("name"))].idx_q] = float(e.get("value"))
        states.append(x)
    states += list(rng.uniform(m.lowerPositionLimit, m.upperPositionLimit, (10_000, m.nq)))
    nearest = np.full(len(gm.collisionPairs), np.inf)
    for x in states:
        pin.computeDistances(m, data, gm, gd, x)
        nearest = np.minimum(nearest, [r.min_distance for r in gd.distanceResults])
    close = {
        f"{links[p.first]}-{links[p.second]}": round(1000 * d, 2)
        for p, d in zip(gm.collisionPairs, nearest)
        if d < 0.001
    }
    assert not close, close
    assert nearest.min() < 0.0031  # the 2-3 mm clearances are reached: no shape is shrunk more


@pytest.mark.parametrize("model", ["puma560_head", "puma761_head"])
def test_pybullet_finds_no_contact_between_joined_links_anywhere(model: str) -> None:
    """PyBullet's own distance query (its cylinders are convex meshes with a 1 mm margin, not
    ours), without the SRDF, at 300 random in-limit states: no two links that one joint joins
    come within 1 mm. (Its contact
    list after resetJointState keeps stale manifold points, so each state asks afresh.)"""
    import pybullet as pb

    robot = Robot(model.removesuffix("_head"))
    path = str(description.urdf_dir() / f"{model}.urdf")
    srdf = ET.parse(REPO / "urdf" / f"{model}.srdf").getroot()
    joints = (*description.ARM_JOINTS, "altitude", "azimuth_left", "azimuth_right")
    rng = np.random.default_rng(35)
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(
            path, useFixedBase=True, flags=pb.URDF_USE_SELF_COLLISION, physicsClientId=cid
        )
        n = pb.getNumJoints(body, physicsClientId=cid)
        info = [pb.getJointInfo(body, j, physicsClientId=cid) for j in range(n)]
        index = {i[1].decode(): i[0] for i in info}
        link = {i[12].decode(): i[0] for i in info}
        pairs = [
            (link[e.get("link1")], link[e.get("link2")])
            for e in srdf.findall("disable_collisions")
            if e.get("reason") == "Adjacent"
        ]
        nearest = np.inf
        for _ in range(300):
            x = np.concatenate([random_q(robot, rng), random_head(robot, rng)])
            for j, v in zip(joints, x):
                pb.resetJointState(body, index[j], v, physicsClientId=cid)
            for a, b in pairs:
                near = pb.getClosestPoints(body, body, 0.01, a, b, physicsClientId=cid)
                nearest = min([nearest, *(c[8] for c in near)])
        assert nearest >= 0.00095, nearest  # our 2-3 mm, less PyBullet's 1 mm padding
        assert nearest < 0.0015  # PyBullet does see the gaps close up: the query is not idle
    finally:
        pb.disconnect(cid)


@pytest.mark.parametrize("limit_deg", [30.0, 85.0])
def test_the_neck_clears_the_platform_for_a_heads_own_altitude_limits(tmp_path, limit_deg) -> None:
    """The neck bar's end is worked out in the xacro from the head YAML's altitude limits: a
    head that pitches further (85 deg) gets a shorter bar, one that pitches less (30 deg) a
    longer one, and across its whole range the platform stays 3 mm off the bar."""
    import yaml

    from puma_head.description import head_config

    cfg = {k: (dict(v) if isinstance(v, dict) else v) for k, v in head_config().items()}
    cfg["joints"] = {k: dict(v) for k, v in cfg["joints"].items()}
    cfg["joints"]["altitude"].update(lower_deg=-limit_deg, upper_deg=limit_deg)
    path = tmp_path / "head.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False), encoding="utf-8")
    robot = Robot("puma761", head_config=path)
    m = robot.model
    gm = pin.buildGeomFromUrdfString(m, robot.urdf, pin.GeometryType.COLLISION)
    names = [m.frames[g.parentFrame].name for g in gm.geometryObjects]
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if a == "head_platform" and b == "neck":
                gm.addCollisionPair(pin.CollisionPair(i, j))
    gd, data = pin.GeometryData(gm), m.createData()
    alt = m.joints[m.getJointId("altitude")].idx_q
    nearest = np.inf
    for phi in np.radians(np.linspace(-limit_deg, limit_deg, 241)):
        x = np.zeros(m.nq)
        x[alt] = phi
        pin.computeDistances(m, data, gm, gd, x)
        nearest = min(nearest, *(r.min_distance for r in gd.distanceResults))
    assert 0.0029 < nearest < 0.0032, nearest  # 3 mm at the limits, and no more
