"""Properties the newer modules must keep, each a plausible bug's test (issue 25's classes):
a fast path equals its slow path, defaults are the documented ones, order is as documented, a
state changes only once accepted, a formula is its definition."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import Camera, JntAng, Loc, Rig, Robot, _kernels
from puma_head.exceptions import BadInput, CannotAim, OutsideLimits
from puma_head.frames import frame_table

from .conftest import Rx, random_q


# ----------------------------------------------------------------------- fast path = slow path
def test_a_large_batch_through_a_lens_is_the_small_batch_path() -> None:
    """Above the compiled kernel's threshold the pinhole kernel must not take a distorted
    camera's points: the big batch equals the same points projected in small pieces."""
    cam = Camera(990.0, 1.27, (249.0, 258.0), distortion=(-0.21, 0.08, 0.0011, -0.0007, 0.01))
    rng = np.random.default_rng(4)
    n = max(_kernels.MIN_BATCH, 20_000) + 17
    pts = np.column_stack([rng.uniform(-400, 400, (n, 2)), rng.uniform(800, 2000, n)])
    big = cam.project(pts)
    small = np.vstack([cam.project(pts[i : i + 1000]) for i in range(0, n, 1000)])
    np.testing.assert_array_equal(big, small)
    assert np.abs(big - cam.pinhole().project(pts)).max() > 1.0  # the lens does move them
    # the pinhole camera does take the kernel there, with the numpy path's answer
    plain = Camera()
    np.testing.assert_allclose(plain.project(pts), plain._project_numpy(pts)[0], atol=1e-9)


def test_aim_of_one_point_is_the_batch_path_and_reaches_its_fast_path(monkeypatch) -> None:
    """One float64 point aims through Pinocchio's actInv and scalar floats; the batch goes
    through numpy. They agree on seeded arms and points, with encoder zeros set, and the one
    point never touches the general path, which a broken fast path would hide behind."""
    from puma_head import gaze

    robot = Robot("puma761")
    robot.head_zeros = (0.01, -0.02, 0.015)
    rng = np.random.default_rng(25)
    qs = random_q(robot, rng, 40)
    local = np.column_stack([rng.uniform(-400, 400, (40, 2)), rng.uniform(300, 3000, 40)])
    expected, pts = [], []
    for q, p_f in zip(qs, local):
        T = robot.placement("flange", q)
        p = T[:3, :3] @ p_f + T[:3, 3]
        pts.append(p)
        expected.append(robot.aim(p[None], q, return_mask=True))
    calls = []
    real = gaze.aim_from_flange_pose
    monkeypatch.setattr(
        gaze, "aim_from_flange_pose", lambda *a, **k: calls.append(1) or real(*a, **k)
    )
    aimed = 0
    for q, p, (want, ok) in zip(qs, pts, expected):
        if ok[0]:
            np.testing.assert_allclose(robot.aim(p, q), want[0], rtol=0, atol=1e-12)
            aimed += 1
    assert aimed == 40 and not calls  # the fast path alone answered
    # what cannot aim takes the general path, for its reason
    T = robot.placement("flange", qs[0])
    behind = T[:3, :3] @ np.array([0.0, 0.0, -500.0]) + T[:3, 3]
    with pytest.raises(CannotAim, match="behind the head"):
        robot.aim(behind, qs[0])
    with pytest.raises(BadInput, match="point must be finite"):
        robot.aim(np.array([np.nan, 0.0, 900.0]), qs[0])
    assert len(calls) == 2


def test_aim_one_is_aim_in_flange_with_per_eye_lens_offsets() -> None:
    """The scalar path's constants (per-eye AZ, widened limits) are the batch path's: the
    two accept the same points, near the lenses and the limits too, and give the same angles."""
    from dataclasses import replace

    from puma_head.head import HeadGeometry, aim_in_flange

    g = replace(HeadGeometry.default(), az_left=95.0, az_right=40.0)
    rng = np.random.default_rng(26)
    pts = np.column_stack([rng.uniform(-250, 250, (4000, 2)), rng.uniform(-20, 300, 4000)])
    want, ok = aim_in_flange(pts, g, return_mask=True)
    got = [g.aim_one(*p) for p in pts.tolist()]
    assert [o is not None for o in got] == ok.tolist()
    assert 0.2 < ok.mean() < 0.9  # both sides of the checks are reached
    np.testing.assert_allclose(np.array([o for o in got if o is not None]), want[ok], atol=1e-12)


def test_one_poses_rigidity_errors_are_the_batch_paths() -> None:
    """rigid_errors of one (4, 4) takes scalar floats; a stack of one takes numpy. They agree
    on rigid, skewed, reflected and scaled matrices, and a NaN is never dropped by max()."""
    from puma_head._checks import rigid_errors

    rng = np.random.default_rng(27)
    for k in range(200):
        T = np.eye(4)
        T[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        T[:3, 3] = rng.uniform(-500, 500, 3)
        T[:3, :3] += [0.0, 1e-9, 1e-3, 0.05][k % 4] * rng.normal(size=(3, 3))
        T[3] += [0.0, 1e-7][k % 2] * rng.normal(size=4)
        np.testing.assert_allclose(rigid_errors(T), rigid_errors(T[None]), rtol=1e-9, atol=1e-15)
    T[1, 2] = np.nan
    with np.errstate(invalid="ignore"):
        assert all(np.isnan(rigid_errors(T)[1:]))


# ----------------------------------------------------------------------- the lens's Jacobian
@pytest.mark.parametrize(
    "dist",
    [(0.0, 0.3, 0.0, 0.0, 0.0), (0.0, 0.0, 0.004, 0.0, 0.0), (0.0, 0.0, 0.0, -0.003, 0.0),
     (-0.2, 0.09, 0.002, -0.0015, 0.02)],
)  # fmt: skip
def test_the_lens_jacobian_is_its_finite_difference_where_each_term_is_live(dist) -> None:
    """k2, p1 and p2 each alone (at the truth they are zero, so a wrong term passed there)."""
    cam = Camera(distortion=dist)
    rng = np.random.default_rng(9)
    x, y = rng.uniform(-0.3, 0.3, 20), rng.uniform(-0.3, 0.3, 20)
    J = cam.distortion_jacobian(x, y)
    h = 1e-7
    for k, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
        plus, minus = cam._distort(x + dx, y + dy), cam._distort(x - dx, y - dy)
        fd = np.stack([(plus[0] - minus[0]) / (2 * h), (plus[1] - minus[1]) / (2 * h)], -1)
        np.testing.assert_allclose(J[..., :, k], fd, atol=1e-7)


# ----------------------------------------------------------------------- order
def test_detect_blobs_returns_the_largest_blob_first() -> None:
    from puma_head import sim

    img = np.zeros((60, 80, 3), dtype=np.uint8)
    img[5:9, 5:9] = (255, 0, 0)  # a small blob, first in the image
    img[30:50, 40:70] = (255, 0, 0)  # a large one
    img[20:26, 10:16] = (255, 0, 0)  # a middle one
    found = sim.detect_blobs(img, (255, 0, 0))
    np.testing.assert_allclose(found, [[54.5, 39.5], [12.5, 22.5], [6.5, 6.5]], atol=1e-9)


def test_frame_table_gives_each_axis_as_a_column() -> None:
    """Columns are the frame's X, Y and Z axes in LAB (R's columns), not R's rows."""
    T = np.eye(4) @ Rx(np.pi / 2)  # X stays +X, Y goes to +Z, Z goes to -Y
    T[:3, 3] = (1.0, 2.0, 3.0)
    line = frame_table({"f": T}).splitlines()[-1].split()
    assert line == ["f", "1.00", "2.00", "3.00", "+X", "+Z", "-Y"]


# ----------------------------------------------------------------------- defaults
def test_a_table_map_takes_the_robots_tool_by_default() -> None:
    from puma_head import workspace

    robot = Robot("puma761", tool=Loc(0, 0, 400, 90, -90, 0))
    xs, ys = np.array([0.0, 200.0]), np.array([1200.0])
    default = workspace.table_map(robot, -150.0, (xs, ys))
    assert tuple(default.tool) == tuple(robot.tool)
    given = workspace.table_map(robot, -150.0, (xs, ys), robot.tool)
    np.testing.assert_array_equal(default.reachable, given.reachable)
    null = workspace.table_map(robot, -150.0, (xs, ys), Loc(0, 0, 0, 90, -90, 0))
    assert not np.array_equal(default.manipulability, null.manipulability)


def test_the_simulated_table_top_is_where_the_table_says() -> None:
    """The box's top face, not its centre or half a thickness off, is top_above_floor_mm."""
    from puma_head import sim

    robot = Robot("puma761")
    m = sim.model("puma761")
    g = m.geom("table")
    floor_z = -robot.config["physical"]["pedestal_height_mm"]
    top_mm = (g.pos[2] + g.size[2]) * 1000.0
    assert top_mm == pytest.approx(floor_z + sim.TABLE["top_above_floor_mm"], abs=1e-9)


def test_an_object_added_after_a_render_is_in_the_next_render() -> None:
    from puma_head import sim

    robot = Robot("puma761")
    q = np.radians([10, -35, 75, 0, 35, 0])
    p = np.array([850.0, 1600.0, 250.0])
    head = robot.aim(p, q)
    s = sim.Scene(robot)
    try:
        s.set_state(q, head)
        first = s.render("left")
        s.add_sphere(p, 10.0, (0, 1, 0, 1))
        second = s.render("left")
    except sim.RenderUnavailable as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    finally:
        s.close()
    assert len(sim.detect_blobs(first, (0, 255, 0))) == 0
    found = sim.detect_blobs(second, (0, 255, 0))
    np.testing.assert_allclose(found[0], robot.project(p, q, head, "left"), atol=0.3)


# ----------------------------------------------------------------------- state, once accepted
class Refuses:
    """A controller that refuses every path (and records nothing)."""

    mode = "refusing"

    def move_joints(self, q: np.ndarray) -> None:
        raise RuntimeError("refused")

    def move_head(self, head: np.ndarray) -> None:
        raise RuntimeError("refused")

    def move_path(self, qs: np.ndarray) -> None:
        raise RuntimeError("refused")


def test_the_rig_records_a_path_only_once_the_controller_takes_it() -> None:
    rig = Rig("puma560", controller=Refuses())
    before = (rig.q, rig.head, len(rig.history), dict(rig.modified))
    with pytest.raises(RuntimeError, match="refused"):
        rig.move(JntAng(10, -30, 40, 0, 20, 0))
    after = (rig.q, rig.head, len(rig.history), dict(rig.modified))
    np.testing.assert_array_equal(after[0], before[0])
    assert after[2] == before[2] == 0 and after[3] == before[3]


def test_follow_checks_the_limits_of_every_sample_on_a_float_array_path() -> None:
    """The path arrays are float64, the fast case: a sample past a limit is still refused."""
    from puma_head import motion

    rig = Rig("puma560")
    traj = motion.drive(rig.robot, rig.q, 2, -30.0)
    q = traj.q.copy()
    q[len(q) // 2, 1] = rig.robot.upper[1] + 1e-6  # one sample just past J2's limit
    bad = motion.Trajectory(traj.t, q, traj.qd, traj.qdd, traj.kind, traj.knots, traj.speed,
                            traj.config, traj.at)  # fmt: skip
    with pytest.raises(OutsideLimits, match="j2="):
        rig.follow(bad)
    assert len(rig.history) == 0 and np.array_equal(rig.q, np.zeros(6))


# ----------------------------------------------------------------------- config words, batched
def test_config_of_refuses_what_is_not_joints(robot: Robot) -> None:
    from puma_head import ik

    with pytest.raises(BadInput, match="q"):
        ik.config_of([0.0, np.nan, 0.0, 0.0, 0.0, 0.0], robot)
    q = random_q(robot, np.random.default_rng(2), 3)
    assert list(ik.config_of(q, robot)) == [ik.config_of(x, robot) for x in q]


# ----------------------------------------------------------------------- an atomic save
def test_a_save_that_fails_part_way_leaves_the_good_file(tmp_path, monkeypatch) -> None:
    import yaml

    from puma_head import calibration as cb

    truth, grid = cb.example_lab()
    obs = cb.simulate(truth, cb.plan("puma761", grid, 8, seed=3), grid, 0.3, arm="puma761")
    cal = cb.calibrate(obs, arm="puma761")
    path = tmp_path / "head.yaml"
    cal.save(path)
    good = path.read_text()
    assert Robot("puma761", head_config=path).has_head

    beside = []

    def broken(data, stream, **kw):  # writes half, then the disk is full
        stream.write("head:\n  neck_offset_mm: ")
        beside.extend(p.name for p in tmp_path.iterdir())
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(yaml, "safe_dump", broken)
    with pytest.raises(OSError, match="No space left"):
        cal.save(path)
    assert path.read_text() == good  # the good file is as it was
    # the half-written YAML was a temporary file beside it (one rename away, on one disk)
    assert next(n for n in beside if n != "head.yaml").startswith(".head.yaml.")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["head.yaml"]  # no temporary left


def test_frame_table_is_the_table_a_person_reads() -> None:
    """The whole text, worked out by hand: names and axes left, numbers right, a rule under
    the header, rows in the order asked; an axis within 1e-9 of a LAB axis is named (+X, -Y),
    one a milliradian off is printed as its direction; default: every frame, in the dict's order."""
    from puma_head.frames import frame_table

    t6 = np.eye(4)
    t6[:3, :3] = [[0, 0, 1], [0, -1, 0], [1, 0, 0]]
    flange = np.eye(4)
    flange[:3, 3] = [650.0, 190.13, 975.0]
    c = np.cos(np.pi / 4)
    cam = np.eye(4)
    cam[:3, :3] = [[c, -c, 0], [c, c, 0], [0, 0, 1]]
    cam[:3, 3] = [-1.5, 0.0, 12.25]
    near = np.eye(4)
    near[:3, 0] = [1.0 - 1e-12, 1e-12, 0.0]  # a hair off +X: named
    near[:3, 1] = [np.sin(1e-3), np.cos(1e-3), 0.0]  # a milliradian off +Y: not named
    frames = {"flange": flange, "cam_left": cam, "t6": t6, "near": near}
    want = "\n".join(
        [
            "frame     x [mm]  y [mm]  z [mm]  X axis                    Y axis                    Z axis",  # noqa: E501
            "-" * 92,
            "t6          0.00    0.00    0.00  +Z                        -Y                        +X",  # noqa: E501
            "flange    650.00  190.13  975.00  +X                        +Y                        +Z",  # noqa: E501
            "cam_left   -1.50    0.00   12.25  (+0.707, +0.707, +0.000)  (-0.707, +0.707, +0.000)  +Z",  # noqa: E501
            "near        0.00    0.00    0.00  +X                        (+0.001, +1.000, +0.000)  +Z",  # noqa: E501
        ]
    )
    assert frame_table(frames, ["t6", "flange", "cam_left", "near"]) == want
    default = frame_table(frames).splitlines()
    assert [line.split()[0] for line in default[2:]] == list(frames)


@pytest.mark.parametrize(
    ("blocked", "call", "what", "module", "extra"),
    [
        ("mujoco", lambda: __import__("puma_head.sim").sim.model(), "the simulator", "mujoco",
         "sim"),
        ("scipy.optimize", lambda: __import__("puma_head").calibrate(None), "calibration", "scipy",
         "calib"),
        ("meshcat", lambda: __import__("puma_head.viz").viz.Viewer(Robot("puma761")), "the viewer",
         "meshcat", "viz"),
    ],
)  # fmt: skip
def test_a_missing_extra_names_the_package_and_the_extra_that_installs_it(
    monkeypatch: pytest.MonkeyPatch, blocked, call, what, module, extra
) -> None:
    """Without an optional package the call says what needs it and the pip line that installs
    it (the top-level package, not the submodule imported), as an ImportError too."""
    import re
    import sys

    from puma_head.exceptions import MissingExtra

    monkeypatch.setitem(sys.modules, blocked, None)  # import raises ImportError
    from pathlib import Path

    import tomllib

    # the extra's own requirements, as pyproject.toml declares them: puma-head is not on PyPI,
    # so 'puma-head[sim]' installs nothing; the packages do, in any venv
    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    pkgs = " ".join(sorted(f"'{r}'" for r in project["project"]["optional-dependencies"][extra]))
    text = (
        f"{what} needs {module}, in puma-head's [{extra}] extra: in this venv, pip install {pkgs} "
        f"(in a checkout, pip install -e '.[{extra}]' does the same)"
    )
    with pytest.raises(MissingExtra, match=re.escape(text)) as info:
        call()
    assert isinstance(info.value, ImportError)
    assert (info.value.module, info.value.extra) == (module, extra)
