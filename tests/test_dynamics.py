"""Dynamics: the published Puma 560 parameters through Pinocchio, against roboticstoolbox,
MuJoCo and PyBullet, and physics' own checks."""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pytest

from puma_head import Loc, Robot, description
from puma_head.exceptions import BadInput

from . import _published_dynamics as pub
from .conftest import random_q

ARMS = ("puma560", "puma761")


@pytest.fixture(scope="module")
def bare() -> dict[str, Robot]:
    return {a: Robot(a, head=False) for a in ARMS}


def _scale(arm: str, bare: dict[str, Robot]) -> list[float] | None:
    if arm == "puma560":
        return None
    return pub.scale_761(bare["puma761"].geometry, bare["puma560"].geometry)


def _state(robot: Robot, rng: np.random.Generator):
    q = random_q(robot, rng)
    x = np.concatenate([q, np.zeros(robot.model.nq - 6)])
    return x, rng.uniform(-2, 2, robot.model.nv), rng.uniform(-5, 5, robot.model.nv)


# ------------------------------------------------------------------ the numbers and their source
@pytest.mark.parametrize("arm", ARMS)
def test_the_yaml_holds_the_published_set_in_our_frames(arm: str, bare) -> None:
    """Derived again from roboticstoolbox's Puma560: every number in dynamics.links."""
    derived = pub.derive(bare[arm], _scale(arm, bare))
    yaml_links = description.arm_config(arm)["dynamics"]["links"]
    for name, d in derived.items():
        y = yaml_links[name]
        assert y["mass_kg"] == pytest.approx(d["mass"], rel=1e-8)
        np.testing.assert_allclose(y["com_mm"], d["com"], atol=1e-6)
        inertia = d["inertia"]
        np.testing.assert_allclose(
            y["inertia_kgm2"],
            [inertia[i, j] for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))],
            rtol=1e-8,
            atol=1e-12,
        )
    motors = description.arm_config(arm)["dynamics"]["motors"]
    p = pub.rtb_puma(bare[arm].geometry)
    for i, L in enumerate(p.links):
        m = motors[f"j{i + 1}"]
        assert (m["jm_kgm2"], m["gear"], m["viscous_nms"]) == (L.Jm, L.G, L.B)
        assert (m["coulomb_pos_nm"], m["coulomb_neg_nm"]) == tuple(L.Tc)


def test_the_published_link3_breaks_the_triangle_inequality() -> None:
    """Why link 3's axial moment is raised: as published it is not a physical body."""
    rtb = pytest.importorskip("roboticstoolbox")
    moments = np.diag(rtb.models.DH.Puma560().links[2].I)
    assert moments[0] + moments[2] < moments[1]  # 0.066 + 0.0125 < 0.086
    assert moments[0] + pub.LINK3_IZZ >= moments[1]


# ------------------------------------------------------------------ against roboticstoolbox
@pytest.mark.parametrize("arm", ARMS)
def test_gravity_mass_matrix_and_rne_equal_roboticstoolbox(arm: str, bare, rng) -> None:
    pytest.importorskip("roboticstoolbox")
    robot = bare[arm]
    p = pub.rtb_puma(robot.geometry, _scale(arm, bare))
    p.links[0].I = np.diag([0.0, float(pub.LINK1["inertia"][2, 2]), 0.0])  # about J1
    nofr = p.nofriction(coulomb=True, viscous=True)
    for _ in range(30):
        x, v, a = _state(robot, rng)
        qr = x + pub.OFFSET
        np.testing.assert_allclose(robot.gravity(x), p.gravload(qr), rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(robot.mass_matrix(x), p.inertia(qr), rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(
            robot.inverse_dynamics(x, v, a, friction=False),
            nofr.rne(qr, v, a),
            rtol=1e-8,
            atol=1e-9,
        )
        np.testing.assert_allclose(
            robot.inverse_dynamics(x, v, a), p.rne(qr, v, a), rtol=1e-8, atol=1e-9
        )
        # roboticstoolbox's friction is the torque friction applies: minus ours
        np.testing.assert_allclose(robot.friction(v), -p.friction(v), rtol=1e-12)
    # at rest and at round speeds: no Coulomb torque at exactly 0, its own sign's on each side
    v = np.array([0.0, 1.0, -1.0, 0.5, -2.0, 0.0])
    np.testing.assert_allclose(robot.friction(v), -p.friction(v), rtol=1e-12, atol=0.0)
    assert robot.friction(np.zeros(6)).tolist() == [0.0] * 6


# ------------------------------------------------------------------ physics' own checks
@pytest.mark.parametrize(("arm", "head"), [("puma560", False), ("puma761", True)])
def test_mass_matrix_aba_and_rnea_are_consistent(arm: str, head: bool, rng) -> None:
    robot = Robot(arm, head=head)
    for _ in range(30):
        x, v, a = _state(robot, rng)
        if head:
            x[6:] = rng.uniform(robot.lower[6:], robot.upper[6:])
        M = robot.mass_matrix(x)
        assert M.shape == (robot.model.nv,) * 2
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0
        tau = robot.inverse_dynamics(x, v, a)
        np.testing.assert_allclose(robot.forward_dynamics(x, v, tau), a, atol=1e-8)
        # RNEA = M a + the bias, so M is d(tau)/d(a)
        tau0 = robot.inverse_dynamics(x, v, np.zeros_like(a), friction=False)
        np.testing.assert_allclose(
            robot.inverse_dynamics(x, v, a, friction=False) - tau0, M @ a, atol=1e-9
        )
        np.testing.assert_allclose(
            robot.inverse_dynamics(x, np.zeros_like(v), np.zeros_like(a), friction=False),
            robot.gravity(x),
            atol=1e-10,
        )


def test_kinetic_energy_differentiated_twice_is_the_mass_matrix(bare, rng) -> None:
    robot = bare["puma560"]
    x, _, _ = _state(robot, rng)
    M = robot.mass_matrix(x)

    def energy(v: np.ndarray) -> float:
        # Pinocchio's kinetic energy counts the motors' armature too (Jm G^2 v^2 / 2)
        return float(pin.computeKineticEnergy(robot.model, robot.data, x, v))

    h = 1e-3
    H = np.empty((6, 6))
    for i in range(6):
        for j in range(6):
            ei, ej = np.eye(6)[i] * h, np.eye(6)[j] * h
            H[i, j] = (energy(ei + ej) - energy(ei - ej) - energy(-ei + ej) + energy(-ei - ej)) / (
                4 * h * h
            )
    np.testing.assert_allclose(H, M, rtol=1e-6, atol=1e-9)  # exact for a quadratic, to rounding


def _simulate(robot: Robot, x0: np.ndarray, seconds: float, dt: float, tau=None):
    """Semi-implicit Euler on ABA, no friction: (x, v) at the end and the energy per step."""
    x, v = x0.copy(), np.zeros(robot.model.nv)
    energies = []
    for _ in range(round(seconds / dt)):
        t = np.zeros_like(v) if tau is None else tau(x)
        a = robot.forward_dynamics(x, v, t, friction=False)
        v = v + dt * a
        x = pin.integrate(robot.model, x, v * dt)
        pot = pin.computePotentialEnergy(robot.model, robot.data, x)
        kin = pin.computeKineticEnergy(robot.model, robot.data, x, v)
        energies.append(kin + pot)  # the kinetic energy includes the armature's
    return x, v, np.array(energies)


def test_a_free_swing_conserves_energy(bare) -> None:
    """Semi-implicit Euler is symplectic: its energy error is O(dt), bounded, with no drift.

    A free fall from a bent pose for 1 s exchanges ~10 J between potential and kinetic energy
    (measured: 17 mJ of swing at dt = 1e-4 s, 8.8 mJ at 5e-5 s). So: under 0.5 % of the
    energy exchanged, and halving with dt, as a first-order method's error must.
    """
    robot = bare["puma560"]
    x0 = np.radians([0, -30, 60, 20, 40, 0])
    _, _, e1 = _simulate(robot, x0, 1.0, 1e-4)
    _, _, e2 = _simulate(robot, x0, 1.0, 5e-5)
    pot = pin.computePotentialEnergy(robot.model, robot.data, x0)
    exchanged = pot - min(
        pin.computePotentialEnergy(robot.model, robot.data, x)
        for x in [_simulate(robot, x0, t, 1e-4)[0] for t in (0.25, 0.5, 0.75, 1.0)]
    )
    assert exchanged > 5.0  # joules: it really fell
    assert np.ptp(e1) < 0.005 * exchanged
    assert np.ptp(e2) == pytest.approx(np.ptp(e1) / 2, rel=0.1)


def test_holding_with_gravity_does_not_drift(bare) -> None:
    robot = bare["puma560"]
    x0 = np.radians([15, -40, 70, 10, 30, 5])
    x, v, _ = _simulate(robot, x0, 1.0, 1e-3, tau=robot.gravity)
    np.testing.assert_allclose(x, x0, atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)


def test_mujoco_swings_as_pinocchio_does(bare) -> None:
    """The same URDF in MuJoCo (its inertials, armature from the model), a passive 1 s swing.

    Both integrate with semi-implicit Euler at 1e-4 s, so they agree to the integrators'
    rounding, not only to their O(dt) error: 1e-6 rad after 1 s.
    """
    mujoco = pytest.importorskip("mujoco")
    robot = bare["puma560"]
    m = mujoco.MjModel.from_xml_path(str(description.urdf_dir() / "puma560.urdf"))
    m.opt.timestep = 1e-4
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    m.dof_damping[:] = 0.0
    m.dof_frictionloss[:] = 0.0
    m.jnt_limited[:] = 0  # Pinocchio's ABA knows no joint limits
    adr = [m.joint(n).qposadr[0] for n in robot.joint_names]
    dof = [m.joint(n).dofadr[0] for n in robot.joint_names]
    m.dof_armature[dof] = robot.model.armature
    d = mujoco.MjData(m)
    x0 = np.radians([0, -30, 60, 20, 40, 0])
    d.qpos[adr] = x0
    for _ in range(10_000):
        mujoco.mj_step(m, d)
    x, _, _ = _simulate(robot, x0, 1.0, 1e-4)
    np.testing.assert_allclose(d.qpos[adr], x, atol=1e-6)
    moved = np.abs(x - x0).max()
    assert moved > 0.5  # it really fell


def test_pybullet_inverse_dynamics_without_armature(bare, rng) -> None:
    """PyBullet's calculateInverseDynamics knows no armature or friction: compare without."""
    import subprocess
    import sys

    pytest.importorskip("pybullet")
    robot = bare["puma560"]
    states = [_state(robot, rng) for _ in range(10)]
    script = (
        "import json, sys, pybullet as p\n"
        "p.connect(p.DIRECT); p.setGravity(0, 0, -9.81)\n"
        "b = p.loadURDF(sys.argv[1], useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)\n"
        "movable = [j for j in range(p.getNumJoints(b)) if p.getJointInfo(b, j)[2] == 0]\n"
        "out = []\n"
        "for q, v, a in json.loads(sys.stdin.read()):\n"
        "    out.append(p.calculateInverseDynamics(b, q, v, a))\n"
        "print('RESULT' + json.dumps(out))\n"
    )
    import json

    res = subprocess.run(
        [sys.executable, "-c", script, str(description.urdf_dir() / "puma560.urdf")],
        input=json.dumps([[s[0].tolist(), s[1].tolist(), s[2].tolist()] for s in states]),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    theirs = json.loads(res.stdout.split("RESULT", 1)[1])
    armature = robot.model.armature.copy()
    try:
        robot.model.armature = np.zeros(6)
        for (x, v, a), t in zip(states, theirs):
            ours = robot.inverse_dynamics(x, v, a, friction=False)
            # PyBullet is single precision (see test_collision.PYBULLET_ATOL)
            np.testing.assert_allclose(t, ours, rtol=1e-4, atol=1e-4)
    finally:
        robot.model.armature = armature


# ------------------------------------------------------------------ payload, input checks
def test_a_payload_at_tool(bare) -> None:
    robot = Robot("puma560", head=False)
    x = np.radians([0, -45, 45, 0, 30, 0])
    g0 = robot.gravity(x)
    robot.set_payload(2.0, [0.0, 0.0, 100.0])
    g1 = robot.gravity(x)
    # 2 kg at 100 mm beyond T6: its weight's moment about each joint axis, from FK
    T = robot.placement("tool", x)
    p = T[:3, :3] @ np.array([0.0, 0.0, 100.0]) + T[:3, 3]
    J = robot.jacobian(x, "tool", warn=False)  # at TOOL's origin; shift to the payload's point
    r = (p - T[:3, 3]) / 1000.0
    Jv = J[:3] / 1000.0 - np.cross(r, J[3:].T).T  # v_p = v_o + w x r
    np.testing.assert_allclose(g1 - g0, Jv.T @ np.array([0.0, 0.0, 2.0 * 9.81]), atol=1e-9)
    robot.set_payload(0.0, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(robot.gravity(x), g0, atol=1e-12)
    with pytest.raises(BadInput, match="mass_kg must be >= 0"):
        robot.set_payload(-1.0, [0, 0, 0])
    with pytest.raises(BadInput, match="inertia must be symmetric positive semi-definite"):
        robot.set_payload(1.0, [0, 0, 0], -np.eye(3))
    skew = np.diag([0.02, 0.03, 0.015])
    skew[0, 1] = 1e-9  # not symmetric by a hair: still refused
    with pytest.raises(BadInput, match="inertia must be symmetric positive semi-definite"):
        robot.set_payload(1.0, [0, 0, 0], skew)
    with pytest.raises(BadInput, match="com_mm must be finite"):
        robot.set_payload(1.0, [0, np.nan, 0])
    with pytest.raises(BadInput, match="inertia must be finite"):
        robot.set_payload(1.0, [0, 0, 0], np.full((3, 3), np.inf))


def test_a_payloads_inertia_in_a_turned_tool() -> None:
    """The payload's inertia, given about its centre in TOOL axes, as the mass matrix sees it:
    m Jv^T Jv + Jw^T (R I R^T) Jw, with Jv at its centre and R TOOL's axes in LAB."""
    robot = Robot("puma560", head=False, tool=Loc(10, -20, 80, 30, 60, -45))
    x = np.radians([20, -60, 100, 40, 50, -30])
    M0 = robot.mass_matrix(x)
    m, c = 1.5, np.array([5.0, -10.0, 60.0])
    inertia = np.array([[0.02, 0.001, 0.0], [0.001, 0.03, 0.002], [0.0, 0.002, 0.015]])
    robot.set_payload(m, c, inertia)
    T = robot.placement("tool", x)
    R = T[:3, :3]
    r = (R @ c) / 1000.0  # TOOL's origin to the payload's centre [m], LAB axes
    J = robot.jacobian(x, "tool", warn=False)
    Jv, Jw = J[:3] / 1000.0 - np.cross(r, J[3:].T).T, J[3:]
    expected = m * Jv.T @ Jv + Jw.T @ (R @ inertia @ R.T) @ Jw
    np.testing.assert_allclose(robot.mass_matrix(x) - M0, expected, atol=1e-12)
    assert robot.payload[0] == m
    np.testing.assert_array_equal(robot.payload[1], c)
    np.testing.assert_array_equal(robot.payload[2], inertia)
    robot.set_payload(m, c)  # replaces it: a point mass now
    np.testing.assert_allclose(robot.mass_matrix(x) - M0, m * Jv.T @ Jv, atol=1e-12)


def test_dynamics_bad_input(bare) -> None:
    robot = bare["puma560"]
    with pytest.raises(BadInput, match=r"x must have shape \(6,\): the full generalised vector"):
        robot.gravity(np.zeros(9))
    with pytest.raises(BadInput, match="v must be finite"):
        robot.inverse_dynamics(np.zeros(6), [np.nan] * 6, np.zeros(6))
    full = Robot("puma560")
    with pytest.raises(BadInput, match=r"x must have shape \(9,\)"):
        full.mass_matrix(np.zeros(6))
    assert full.gravity(np.zeros(9)).shape == (9,)


def test_mujoco_held_by_gravity_torques_does_not_drift(bare) -> None:
    """MuJoCo, told Robot.gravity as applied joint torques, keeps the arm still (1 s)."""
    mujoco = pytest.importorskip("mujoco")
    robot = bare["puma560"]
    m = mujoco.MjModel.from_xml_path(str(description.urdf_dir() / "puma560.urdf"))
    m.opt.timestep = 1e-3
    m.dof_frictionloss[:] = 0.0
    m.dof_damping[:] = 0.0
    m.jnt_limited[:] = 0
    m.dof_armature[:] = robot.model.armature
    d = mujoco.MjData(m)
    x0 = np.radians([15, -40, 70, 10, 30, 5])
    d.qpos[:] = x0
    free = mujoco.MjData(m)
    free.qpos[:] = x0
    for _ in range(1000):
        d.qfrc_applied[:] = robot.gravity(d.qpos.copy())
        mujoco.mj_step(m, d)
        mujoco.mj_step(m, free)
    np.testing.assert_allclose(d.qpos, x0, atol=1e-9)
    assert np.abs(free.qpos - x0).max() > 0.1  # unheld, it falls


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize(("arm", "head"), [("puma560", False), ("puma761", True)])
def test_the_fast_path_refuses_nan_and_inf_in_every_slot(bad: float, arm: str, head: bool) -> None:
    """float64 arrays of the right length take the fast path, which checks them through the
    result; a NaN or inf in any slot of any argument must still be refused, naming the
    argument, with friction on and off, on the bare arm and with the head (whose joints have
    no friction and little inertia)."""
    from puma_head.exceptions import BadInput

    robot = Robot(arm, head=head)
    n = robot.model.nq
    good = np.radians([10.0, -30.0, 50.0, 5.0, 20.0, 0.0, 4.0, -3.0, 3.0][:n])
    calls = [
        (robot.inverse_dynamics, ("x", "v", "a")),
        (functools.partial(robot.inverse_dynamics, friction=False), ("x", "v", "a")),
        (robot.forward_dynamics, ("x", "v", "tau")),
        (functools.partial(robot.forward_dynamics, friction=False), ("x", "v", "tau")),
    ]
    for fn, names in calls:
        for k, arg in enumerate(names):
            for i in range(n):
                args = [good.copy(), good.copy(), good.copy()]
                args[k][i] = bad
                assert all(type(a) is np.ndarray and a.dtype == np.float64 for a in args)
                with pytest.raises(BadInput, match=rf"^{arg} must be finite"):
                    fn(*args)
    for fn, arg in ((robot.gravity, "x"), (robot.mass_matrix, "x"), (robot.friction, "v")):
        for i in range(n):
            x = good.copy()
            x[i] = bad
            with pytest.raises(BadInput, match=rf"^{arg} must be finite"):
                fn(x)
    # and the fast path gives the slow path's answer (a list takes the slow path)
    x, v, a = good, good * 2, good * 3
    for fn in (robot.inverse_dynamics, robot.forward_dynamics):
        np.testing.assert_array_equal(fn(x, v, a), fn(list(x), list(v), list(a)))
    for fn in (robot.gravity, robot.mass_matrix):
        np.testing.assert_array_equal(fn(x), fn(list(x)))


def test_float64_arrays_take_the_fast_path_and_others_the_checked_one(monkeypatch) -> None:
    """The fast path is taken, not merely correct: with float64 arrays of the right length no
    argument goes through ``_vec``'s checks (a test of NaN alone passes if the fast path is
    never taken); a list, float32, the wrong length or a mix does."""
    from puma_head import dynamics

    robot = Robot("puma761")
    x = np.radians([10.0, -30.0, 50.0, 5.0, 20.0, 0.0, 4.0, -3.0, 3.0])
    seen: list[str] = []
    real = dynamics._vec
    monkeypatch.setattr(dynamics, "_vec", lambda r, a, name: seen.append(name) or real(r, a, name))
    robot.gravity(x), robot.mass_matrix(x), robot.inverse_dynamics(x, x, x)
    robot.forward_dynamics(x, x, x)
    robot.inverse_dynamics(x, x, x, friction=False)
    assert seen == []
    slow = [
        (robot.gravity, (list(x),)),
        (robot.mass_matrix, (x.astype(np.float32),)),
        (robot.inverse_dynamics, (x, list(x), x)),
        (robot.inverse_dynamics, (x, x, x.astype(np.float32))),
        (robot.forward_dynamics, (list(x), x, x)),
    ]
    for fn, args in slow:
        seen.clear()
        fn(*args)
        assert seen, fn
    with pytest.raises(BadInput, match=r"^x must have shape \(9,\)"):
        robot.gravity(x[:6])


def test_finite_arguments_whose_torques_overflow_are_refused() -> None:
    """Rates of 1e200 rad/s are finite, their Coriolis torques are not: an error, not inf."""
    from puma_head.exceptions import BadInput

    robot = Robot("puma560", head=False)
    x = np.radians([10.0, -30.0, 50.0, 5.0, 20.0, 0.0])
    with pytest.raises(BadInput, match=r"^the result overflows \(not finite\) for finite x, v, a"):
        robot.inverse_dynamics(x, np.full(6, 1e200), np.zeros(6))


def test_a_result_is_not_overwritten_by_the_next_call() -> None:
    """Each result is the caller's: a second call (another state) leaves the first alone,
    whether Pinocchio returns new arrays or views of its Data."""
    robot = Robot("puma761")
    x1, x2 = np.full(9, 0.1), np.full(9, -0.4)
    v = np.full(9, 0.3)
    for fn, args1, args2 in (
        (robot.gravity, (x1,), (x2,)),
        (robot.mass_matrix, (x1,), (x2,)),
        (robot.inverse_dynamics, (x1, v, v), (x2, -v, v)),
        (robot.forward_dynamics, (x1, v, v), (x2, -v, v)),
        (robot.friction, (v,), (-v,)),
    ):
        first = fn(*args1)
        kept = first.copy()
        fn(*args2)
        np.testing.assert_array_equal(first, kept)


def test_the_compiled_friction_is_the_python_loop_to_the_bit(monkeypatch) -> None:
    """With numba the friction is one compiled loop; without, a Python loop: the same sums in
    the same order, so the same torques to the last bit, at rest, forward and back."""
    from puma_head import _kernels, dynamics

    pytest.importorskip("numba")  # the compiled friction is used once numba is imported
    if _kernels.friction() is None:
        pytest.skip("numba is turned off (PUMA_HEAD_NUMBA=0)")
    robot = Robot("puma761")
    rng = np.random.default_rng(5)
    v = rng.normal(0, 1, (50, 9))
    v[:, [0, 4, 7]] = 0.0  # joints at rest: no Coulomb term
    compiled = [robot.inverse_dynamics(np.zeros(9), w, w) for w in v]
    monkeypatch.setattr(dynamics._kernels, "friction", lambda: None)
    loop = [robot.inverse_dynamics(np.zeros(9), w, w) for w in v]
    np.testing.assert_array_equal(compiled, loop)


def test_the_motor_terms_are_read_only_as_documented() -> None:
    """``Motors.terms`` and the friction made from them once cannot be changed in place (a
    write would not reach the friction a shared Robot computes)."""
    r = Robot("puma560")
    for arr in [*r.motors.terms.values(), r.motors.friction_array]:
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0
    assert r.friction(np.ones(r.x_shape)).shape == r.x_shape


@pytest.mark.slow
def test_pybullet_warns_only_of_the_root_which_has_no_inertial() -> None:
    """PyBullet's loader, in its own process (it writes to the C stdout): one "No inertial
    data" warning per URDF, naming the fixed root, and nothing else, as the quick start says."""
    import subprocess
    import sys

    pytest.importorskip("pybullet")
    from puma_head.description import urdf_dir

    code = (
        "import pybullet as p, sys\np.connect(p.DIRECT)\np.loadURDF(sys.argv[1], useFixedBase=True)"
    )
    for urdf in sorted(urdf_dir().glob("*.urdf")):
        res = subprocess.run(
            [sys.executable, "-c", code, str(urdf)], capture_output=True, text=True, timeout=120
        )
        assert res.returncode == 0, res.stderr
        said = res.stdout  # PyBullet's warnings, on the C stdout (its stderr: its build time)
        root = "flange" if urdf.stem == "rochester_head" else "lab"
        assert said.count("b3Warning") == 2, (urdf.name, said)  # the message, then the link
        assert "No inertial data for link" in said, said
        assert said.splitlines()[-1] == root, (urdf.name, said)
