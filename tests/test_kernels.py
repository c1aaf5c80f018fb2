"""The compiled (numba) batch kernels agree with the numpy reference paths."""

from __future__ import annotations

import numpy as np
import pytest

from puma_head import _kernels, loc_from_matrix, matrix_from_loc
from puma_head.camera import Camera
from puma_head.exceptions import BadInput, BehindCamera, NotRigid, ParallelRays
from puma_head.head import aim_in_flange, campos_from_angles
from puma_head.stereo import triangulate

pytest.importorskip("numba")


@pytest.fixture(autouse=True, params=["serial", "parallel"])
def twin(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Every test runs on each kernel's serial twin and on its parallel one."""
    n = 10**12 if request.param == "serial" else 0
    for name in _kernels.PARALLEL_MIN:  # the one table the kernels read (_kernels.jit's)
        monkeypatch.setitem(_kernels.PARALLEL_MIN, name, n)
    return str(request.param)


def test_the_twin_fixture_reaches_the_kernels_choice(twin: str) -> None:
    """Each kernel picks its twin from jit's table: a fixture that rebound the package's
    name for it (and not the table) ran every test on the serial twin alone."""
    from puma_head._kernels import jit

    serial, parallel = jit.twins_of("matrix_from_loc")
    assert jit.compiled("matrix_from_loc", 1) is (parallel if twin == "parallel" else serial)


def both(monkeypatch: pytest.MonkeyPatch, fn):
    monkeypatch.setattr(_kernels, "enabled", lambda n: False)
    ref = fn()
    monkeypatch.setattr(_kernels, "enabled", lambda n: True)
    fast = fn()
    return ref, fast


def test_matrix_and_loc_kernels(monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator) -> None:
    locs = np.column_stack([rng.uniform(-2000, 2000, (3000, 3)), rng.uniform(-180, 180, (3000, 3))])
    locs[:10, 4] = 90.0  # the singularity
    locs[10:20, 4] = -90.0
    ref, fast = both(monkeypatch, lambda: matrix_from_loc(locs.reshape(30, 100, 6)))
    assert fast.shape == (30, 100, 4, 4)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)
    ref, fast = both(monkeypatch, lambda: loc_from_matrix(ref))
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-9)


def test_loc_kernel_reports_non_rigid(monkeypatch: pytest.MonkeyPatch) -> None:
    M = np.tile(np.eye(4), (5, 1, 1))
    M[3, 0, 1] = 0.3
    monkeypatch.setattr(_kernels, "enabled", lambda n: True)
    with pytest.raises(NotRigid, match=r"not orthonormal, max\|R\^T R - I\| = 0\.3"):
        loc_from_matrix(M)
    M[3, 0, 1] = 0.0
    M[2] = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(NotRigid, match=r"reflection or scaled, \|det R - 1\| = 2"):
        loc_from_matrix(M)


def test_project_kernel(monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator) -> None:
    cam = Camera()
    pts = np.column_stack([rng.uniform(-500, 500, (1000, 2)), rng.uniform(100, 4000, 1000)])
    ref, fast = both(monkeypatch, lambda: cam.project(pts))
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-9)
    pts[7, 2] = -3.0
    ref, fast = both(monkeypatch, lambda: cam.project(pts, return_mask=True))
    np.testing.assert_array_equal(fast[1], ref[1])
    assert np.isnan(fast[0][7]).all()
    with pytest.raises(BehindCamera, match="index 7"):
        cam.project(pts)


@pytest.mark.parametrize("method", ["pinv", "midpoint"])
def test_triangulate_kernel(
    method: str, monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator
) -> None:
    cam = Camera()
    a = aim_in_flange([69.85, -149.2, 1500.0])
    CL, CR = campos_from_angles(a[0], a[1], "left"), campos_from_angles(a[0], a[2], "right")
    P = np.column_stack([rng.uniform(-300, 300, (2000, 2)), rng.uniform(500, 4000, 2000)])
    pl = cam.project((P - CL[:3, 3]) @ CL[:3, :3]) + rng.normal(0, 0.5, (2000, 2))
    pr = cam.project((P - CR[:3, 3]) @ CR[:3, :3]) + rng.normal(0, 0.5, (2000, 2))
    ref, fast = both(monkeypatch, lambda: triangulate(pl, pr, CL, CR, method=method))
    np.testing.assert_allclose(fast, ref, rtol=1e-9, atol=1e-7)
    # degenerate rows: flagged the same way on both paths
    pl2, pr2 = pl.copy(), pr.copy()
    C0 = campos_from_angles(0.0, 0.0, "left")
    C1 = campos_from_angles(0.0, 0.0, "right")
    pr2[5] = pl2[5]
    ref, fast = both(
        monkeypatch, lambda: triangulate(pl2, pr2, C0, C1, method=method, on_degenerate="nan")
    )
    np.testing.assert_array_equal(fast[1], ref[1])
    assert not fast[1][5]
    monkeypatch.setattr(_kernels, "enabled", lambda n: True)
    with pytest.raises(ParallelRays, match="pair index 5"):
        triangulate(pl2, pr2, C0, C1, method=method)


@pytest.mark.parametrize("method", ["pinv", "midpoint"])
def test_the_triangulate_kernel_finds_nan_and_inf_itself(
    method: str, monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator
) -> None:
    """The compiled path leaves numpy's finite check to the kernel's own count: a NaN or inf
    anywhere is still refused, naming the array and the first bad entry."""
    from puma_head import stereo

    cam = Camera()
    a = aim_in_flange([69.85, -149.2, 1500.0])
    CL, CR = campos_from_angles(a[0], a[1], "left"), campos_from_angles(a[0], a[2], "right")
    P = np.column_stack([rng.uniform(-300, 300, (3000, 2)), rng.uniform(500, 4000, 3000)])
    pl = cam.project((P - CL[:3, 3]) @ CL[:3, :3])
    pr = cam.project((P - CR[:3, 3]) @ CR[:3, :3])
    monkeypatch.setattr(_kernels, "enabled", lambda n: True)
    seen = []
    real = stereo.check_finite
    monkeypatch.setattr(stereo, "check_finite", lambda x, name: seen.append(name) or real(x, name))
    triangulate(pl, pr, CL, CR, method=method)
    assert seen == []  # clean pairs: the kernel's count alone
    bad_l, bad_r = pl.copy(), pr.copy()
    bad_l[2700, 1] = np.nan
    with pytest.raises(BadInput, match=r"px_left must be finite, got nan at index \(2700, 1\)"):
        triangulate(bad_l, pr, CL, CR, method=method)
    bad_r[4, 0] = -np.inf
    with pytest.raises(BadInput, match=r"px_right must be finite, got -inf at index \(4, 0\)"):
        triangulate(pl, bad_r, CL, CR, method=method, on_degenerate="nan")
    T_lr = np.linalg.inv(CL) @ CR
    counted = _kernels.triangulate(bad_l, bad_r, cam, CL, T_lr, np.linalg.inv(T_lr), 0.0, True)
    assert counted[3] == 2


def test_kernels_are_used_only_for_big_batches(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PUMA_HEAD_NUMBA", raising=False)
    _kernels.have_numba.cache_clear()
    assert not _kernels.enabled(10)
    assert _kernels.enabled(_kernels.MIN_BATCH)
    monkeypatch.setenv("PUMA_HEAD_NUMBA", "0")
    _kernels.have_numba.cache_clear()
    assert not _kernels.enabled(10**7)
    _kernels.have_numba.cache_clear()


def test_the_twin_is_chosen_by_the_batch_and_gives_the_same_bits(
    monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator
) -> None:
    """Below its PARALLEL_MIN a kernel's serial twin runs, from it up the parallel one; both compute
    each row with the same operations, so they agree to the bit."""
    monkeypatch.setitem(_kernels.PARALLEL_MIN, "matrix_from_loc", 250_000)
    serial, parallel = _kernels.twins_of("matrix_from_loc")
    assert serial is not parallel
    assert _kernels.compiled("matrix_from_loc", 249_999) is serial
    assert _kernels.compiled("matrix_from_loc", 250_000) is parallel
    locs = np.column_stack([rng.uniform(-2000, 2000, (5000, 3)), rng.uniform(-180, 180, (5000, 3))])
    out_s, out_p = np.empty((5000, 4, 4)), np.empty((5000, 4, 4))
    serial(locs, out_s)
    parallel(locs, out_p)
    np.testing.assert_array_equal(out_s, out_p)


def test_the_ik_kernels_atan2_is_libms_to_2_ulp_with_its_quadrants_and_zeros(
    rng: np.random.Generator,
) -> None:
    """IK's compiled atan2 (Cephes' atan, branch-free so that it runs 4 wide) is np.arctan2
    within 2 ulp over every octant and 80 decades of |y / x|, and libm's exactly at the signed
    zeros, the axes and infinities; NaN gives NaN."""
    import sys

    ik_kernels = sys.modules["puma_head._kernels.ik"]  # the family (its ``ik`` is the batch call)
    ik_kernels._prepare()  # compiles it
    atan2 = ik_kernels._ATAN2
    n = 200_000
    y = rng.normal(size=n) * np.exp(rng.uniform(-40, 40, n))
    x = rng.normal(size=n) * np.exp(rng.uniform(-40, 40, n))
    # and the octant edges, |y| = |x| and either one tiny, where the reductions switch
    y[:1000], x[:1000] = x[1000:2000] * rng.choice([-1.0, 1.0], 1000), x[1000:2000]
    got = np.array([atan2(a, b) for a, b in zip(y.tolist(), x.tolist(), strict=True)])
    want = np.arctan2(y, x)
    ulps = np.abs(got - want) / np.spacing(np.abs(want))
    assert ulps.max() <= 2.0, (ulps.max(), y[ulps.argmax()], x[ulps.argmax()])
    edges = [0.0, -0.0, 1.0, -1.0, 5e-324, -5e-324, 1e300, -1e300, np.inf, -np.inf]
    for a in edges:
        for b in edges:
            if np.isinf(a) and np.isinf(b):
                continue  # +-inf / +-inf: NaN here (libm: an odd multiple of pi / 4); never IK's
            g, w = atan2(a, b), np.arctan2(a, b)
            assert abs(g - w) <= 2 * np.spacing(abs(w)) and np.signbit(g) == np.signbit(w), (a, b)
            if a == 0.0 or b == 0.0 or np.isinf(a) or np.isinf(b):
                assert g == w, (a, b, g, w)
    assert np.isnan(atan2(np.nan, 1.0)) and np.isnan(atan2(1.0, np.nan))
    assert np.isnan(atan2(np.nan, 0.0)) and np.isnan(atan2(0.0, np.nan))


@pytest.mark.slow
def test_the_first_compile_of_an_install_is_announced_once(twin: str, tmp_path) -> None:
    """A cold on-disk cache: one line on stderr before numba compiles, naming the cache; a warm
    one (the next process): silence, and no compile. Each twin has its own cache entry."""
    import os
    import subprocess
    import sys

    n = 20_000 if twin == "serial" else 250_000  # below and at matrix_from_loc's PARALLEL_MIN
    code = (
        "import numpy as np, puma_head as ph\n"
        f"v = np.zeros(({n}, 6)); v[:, 4] = -90.0\n"
        "ph.matrix_from_loc(v); ph.matrix_from_loc(v)\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "PUMA_HEAD_NUMBA": "1"}

    def stderr() -> str:
        res = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
        )
        assert res.returncode == 0, res.stderr
        return res.stderr

    cold = stderr()
    assert cold.count("puma-head: compiling the numba kernels") == 1, cold
    assert "for matrix_from_loc, once for this install" in cold and str(tmp_path) in cold
    assert any(tmp_path.rglob("*.nbi"))  # it was cached where it said
    assert "compiling" not in stderr()


def test_the_bank_kernel_is_the_trackers_numpy_step(rng: np.random.Generator) -> None:
    """control.Tracker's compiled frame (scores, weights, the K Kalman updates) against its
    numpy path over 300 frames of a moving point seen along a turning line of sight: the same
    states, covariances, scores and weights to rounding, and a tick that skips a frame."""
    import numba  # noqa: F401  (the bank's kernel is used once numba is loaded)

    from puma_head import control

    compiled = control.Tracker(tick_s=1 / 30)
    plain = control.Tracker(tick_s=1 / 30, compiled=False)
    assert compiled._kernel is _kernels.bank() is not None and plain._kernel is None
    for k in range(300):
        if k % 37 == 5:
            continue  # a dropped frame: a step of two ticks, its own F and Q
        t = k / 30
        z = np.array([150 * np.sin(2 * t), 60 * np.cos(3 * t), 1600 + 300 * np.sin(t)])
        z += rng.normal(0.0, 0.5, 3)
        u = np.array([np.sin(0.01 * k), 0.1, 1.0])
        u /= np.linalg.norm(u)
        R = 0.4 * np.eye(3) + 900.0 * np.outer(u, u)
        compiled.update(t, z, R)
        plain.update(t, z, R)
        np.testing.assert_allclose(compiled.xs, plain.xs, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(compiled.Ps, plain.Ps, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(compiled.score, plain.score, rtol=1e-9)
        np.testing.assert_allclose(compiled.w, plain.w, rtol=1e-7, atol=1e-15)
    assert compiled.scored == plain.scored > 250
    assert 0.05 < compiled.w.max() < 1.0  # the weights chose, and are not one filter's alone


def test_the_path_kernels_are_their_numpy_mirrors(rng: np.random.Generator) -> None:
    """Conservative advancement's travel and bisection, compiled, against collision's numpy
    path: the same travel to rounding and the same next sample, over random monotone paths and
    distances (an off-by-one in either bisection, or a travel that skipped a joint, differs)."""
    import numba  # noqa: F401  (the path kernels are used once numba is loaded)

    from puma_head import collision

    travel_k, next_k = _kernels.path_travel(), _kernels.first_unproved()
    assert travel_k is not None and next_k is not None
    checked = 0
    for _ in range(200):
        M, n, pairs = int(rng.integers(2, 400)), 9, int(rng.integers(1, 60))
        X = np.cumsum(rng.normal(0.0, 0.01, (M, n)), axis=0)
        W = rng.uniform(0.0, 1.0, (pairs, n)) * (rng.uniform(size=(pairs, n)) < 0.7)
        want = np.empty((M, n))
        collision.path_travel(X, want)
        got = np.empty((M, n))
        travel_k(X, got)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)
        closing = want @ W.T
        for _ in range(5):
            k = int(rng.integers(0, M))
            dist = rng.uniform(1e-4, 0.05, pairs) * rng.choice([0.01, 1.0, 100.0])
            j = next_k(want, W, dist, collision.PATH_MARGIN_M, k)
            assert j == collision.first_unproved(closing, dist, collision.PATH_MARGIN_M, k)
            room = closing[k] + dist - collision.PATH_MARGIN_M
            assert (closing[k + 1 : j] < room).all()  # what it proves free is free
            assert j == M or not (closing[j] < room).all()  # and it stops at the first not
            checked += k + 1 < j < M
    assert checked > 100  # most bisections ended inside the path, not at its ends


def test_the_profile_kernel_is_motions_numpy_timing_to_the_bit(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A time-scaling's s, ds/dt and d2s/dt2, compiled, are numpy's own bits: on the 1 kHz
    samples, at the knots (appended out of order, as MOVES asks for them), before 0 and past
    the end (exactly 1, at rest)."""
    import numba  # noqa: F401

    from puma_head import motion

    assert _kernels.profile_samples() is not None
    for _ in range(100):
        V, A, J = rng.uniform(0.2, 5.0, 3)
        prof = motion._unit_profile(V, A, J)
        end = prof[0][-1]
        t = np.concatenate(
            [np.arange(0.0, end, 1e-3), prof[0], rng.uniform(-0.1, end + 0.1, 40), [end]]
        )
        got = motion._timing(prof, t)
        with monkeypatch.context() as m:
            m.setattr(_kernels, "profile_samples", lambda: None)
            want = motion._timing(prof, t)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
        assert got[0][-1] == 1.0 and got[1][-1] == got[2][-1] == 0.0
        assert 0.0 < got[0][len(t) // 3] < 1.0


def _random_line(robot, rng: np.random.Generator):
    """A straight line of up to 80 mm a side from joints near a seeded pose: (q0, T1, its
    branch)."""
    from puma_head import straight

    q0 = np.radians([10, -150, 160, 20, 40, 30]) + rng.uniform(-0.2, 0.2, 6)
    T0 = robot.placement("tool", q0)
    T1 = T0.copy()
    T1[:3, 3] += rng.uniform(-80, 80, 3)
    return q0, T1, straight.Branch(robot, straight.Line(T0, T1), q0)


def test_the_line_ik_kernel_solves_the_poses_line_poses_gives(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A straight line's IK made and solved pose by pose in one pass, compiled, against
    Line.poses then the branch kernel, and then numpy's ik.branches: the same angles to
    rounding and the same existence, for the branch followed and for all eight at once, on
    lines that turn as well as travel (a term summed with the wrong sine, or a branch's
    index off by one, differs)."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head import straight

    assert _kernels.branch_line() is not None
    robot = ph.Robot("puma560")
    exists_somewhere = 0
    for _ in range(20):
        q0 = np.radians([10, -150, 160, 20, 40, 30]) + rng.uniform(-0.3, 0.3, 6)
        T0 = robot.placement("tool", q0)
        T1 = T0.copy()
        T1[:3, :3] = T0[:3, :3] @ ph.matrix_from_loc((0, 0, 0, *rng.uniform(-30, 30, 3)))[:3, :3]
        T1[:3, 3] += rng.uniform(-300, 300, 3)  # far enough that some poses leave the reach
        branch = straight.Branch(robot, straight.Line(T0, T1), q0)
        s = np.concatenate([rng.uniform(0, 1, 300), [0.0, 1.0]])
        got = branch._solve(s), branch._raw(s)
        for off in (["branch_line"], ["branch_line", "branch"]):
            with monkeypatch.context() as m:
                for name in off:
                    m.setattr(_kernels, name, lambda: None)
                want = branch._solve(s), branch._raw(s)
            for g, w in zip((*got[0], *got[1]), (*want[0], *want[1])):
                if g.dtype == bool:
                    np.testing.assert_array_equal(g, w)
                else:
                    np.testing.assert_allclose(g, w, rtol=0, atol=1e-9)
        exists_somewhere += bool(got[1][1].any()) and not got[1][1].all()
    assert exists_somewhere > 5  # some poses on a line had branches that others lacked


def test_the_grid_ratios_kernel_is_moves_numpy_prescale_to_the_bit(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """MOVES' first speed bound, from the grid's derivatives interpolated at each sample,
    compiled, against numpy's: the same two ratios, bit for bit, on straight lines of the
    Puma (at the grid's points, between them and at s = 1)."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head import motion

    assert _kernels.grid_ratios() is not None
    robot = ph.Robot("puma560")
    vmax, amax, _ = motion.limits(robot, 70.0)
    for _ in range(20):
        *_, branch = _random_line(robot, rng)
        d1 = np.gradient(branch.q, branch.step, axis=0, edge_order=2)
        d2 = np.gradient(d1, branch.step, axis=0, edge_order=2)
        s = np.concatenate([np.sort(rng.uniform(0, 1, 700)), branch.s[::50], [1.0]])
        sd, sdd = rng.uniform(0, 2, len(s)), rng.uniform(-5, 5, len(s))
        got = motion._grid_ratios(branch, s, sd, sdd, d1, d2, vmax, amax)
        with monkeypatch.context() as m:
            m.setattr(_kernels, "grid_ratios", lambda: None)
            want = motion._grid_ratios(branch, s, sd, sdd, d1, d2, vmax, amax)
        assert got == want and min(got) > 0.0


def test_the_grid_kernels_are_a_straight_paths_numpy_to_the_bit(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A straight path's grid unwrapped, checked and differentiated, compiled, against numpy:
    the same unwrapped branch, dq/ds, d2q/ds2 and bounds, bit for bit; and on grids with a
    point missing, a jump or a joint past its limit placed at random, the same first point
    that fails (a check off by one point, or one that read the tolerance the wrong way,
    differs)."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head import ik, motion, straight
    from puma_head.exceptions import Unreachable

    assert _kernels.unwrap() is not None and _kernels.grid_checks() is not None
    robot = ph.Robot("puma560")
    for _ in range(10):
        q0, T1, branch = _random_line(robot, rng)
        got = motion._grid(robot, T1, branch)
        with monkeypatch.context() as m:
            m.setattr(_kernels, "unwrap", lambda: None)
            m.setattr(_kernels, "grid_checks", lambda: None)
            plain = straight.Branch(robot, branch.line, q0)
            want = motion._grid(robot, T1, plain)
        np.testing.assert_array_equal(branch.q, plain.q)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
    refused = 0
    for _ in range(12):  # lines long enough to leave the reach or the limits: the same refusal
        q0 = np.radians([10, -150, 160, 20, 40, 30]) + rng.uniform(-0.2, 0.2, 6)
        T1 = robot.placement("tool", q0)
        T1[:3, 3] += rng.uniform(-900, 900, 3)
        answers = []
        for off in ([], ["unwrap", "grid_checks"]):
            with monkeypatch.context() as m:
                for name in off:
                    m.setattr(_kernels, name, lambda: None)
                try:
                    answers.append(motion.moves(robot, q0, T1).q)
                except Unreachable as exc:
                    answers.append((str(exc), exc.fraction))
        if isinstance(answers[0], tuple):
            assert answers[0] == answers[1]
            refused += 1
        else:
            np.testing.assert_array_equal(answers[0], answers[1])
    assert 3 <= refused <= 11, refused
    kernel = _kernels.grid_checks()
    lo, hi, tol = robot.lower[:6], robot.upper[:6], ik.LIMIT_TOL
    kinds = set()
    for _ in range(300):
        n = int(rng.integers(3, 60))
        q = np.cumsum(rng.uniform(-0.05, 0.05, (n, 6)), axis=0) * 0.2
        exists = np.ones(n, dtype=bool)
        kind, i, j = int(rng.integers(0, 4)), int(rng.integers(1, n)), int(rng.integers(0, 6))
        if kind == 1:
            exists[i] = False
        elif kind == 2:
            q[i:, j] += motion.JUMP_RAD * rng.choice([1.0001, 0.9999]) * rng.choice([-1, 1])
        elif kind == 3:
            past = rng.choice([-1.5, -0.5, 0.5, 1.5]) * tol  # inside, within the tolerance, out
            edge = hi[j] + past if rng.uniform() < 0.5 else lo[j] - past
            q[:, j] += edge - q[i, j]  # point i near a limit
        steps = np.abs(np.diff(q, axis=0)) > motion.JUMP_RAD
        outside = ((q < lo - tol) | (q > hi + tol)).any(axis=1)
        bad = ~exists | np.concatenate([[False], steps.any(axis=1)]) | outside
        d1, d2, m = np.empty((n, 6)), np.empty((n, 6)), np.empty((2, 6))
        first = kernel(q, exists, lo, hi, tol, motion.JUMP_RAD, 0.01, d1, d2, m)
        assert first == (int(np.argmax(bad)) if bad.any() else -1)
        kinds.add((kind, first >= 0))
    assert {(0, False), (1, True), (2, True), (2, False), (3, True), (3, False)} <= kinds


def test_the_joint_line_kernel_is_a_joint_moves_numpy_to_the_bit(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A joint move's samples (MOVE, DRIVE, APPRO, DEPART), compiled, are numpy's bits: q on
    the line and exactly the goal from s = 1, qd and qdd; and at() between the samples."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head import motion

    assert _kernels.joint_line() is not None
    robot = ph.Robot("puma560")
    lo, hi = robot.lower[:6] * 0.8, robot.upper[:6] * 0.8
    for _ in range(30):
        q0, q1 = rng.uniform(lo, hi), rng.uniform(lo, hi)
        speed = float(rng.uniform(5, 100))
        got = motion.move(robot, q0, q1, speed=speed)
        t = np.sort(rng.uniform(0, got.duration, 50))
        with monkeypatch.context() as m:
            m.setattr(_kernels, "joint_line", lambda: None)
            m.setattr(_kernels, "profile_samples", lambda: None)
            want = motion.move(robot, q0, q1, speed=speed)
            want_at = want.at(t)
        for g, w in zip((got.q, got.qd, got.qdd), (want.q, want.qd, want.qdd)):
            np.testing.assert_array_equal(g, w)
        for g, w in zip(got.at(t), want_at):
            np.testing.assert_array_equal(g, w)
        np.testing.assert_array_equal(got.q[-1], q1)


def test_the_branch_samples_kernel_is_a_straight_paths_numpy_to_the_bit(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A MOVES' timed samples (unwrapped onto the grid, clipped into the limits, qd and qdd
    from the differences), compiled, are numpy's bits, MOVES' whole trajectory too; a sample
    past a limit gives None, and MOVES then refuses as numpy does."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head import motion, straight
    from puma_head.exceptions import Unreachable

    assert _kernels.branch_samples() is not None
    robot = ph.Robot("puma560")
    for _ in range(12):
        q0, T1, branch = _random_line(robot, rng)
        s = np.concatenate([np.sort(rng.uniform(0, 1, 500)), [0.0, 1.0, 1e-6]])
        sd, sdd = rng.uniform(0, 2, len(s)), rng.uniform(-5, 5, len(s))
        got = branch.timed(s, sd, sdd)
        q_s, d1, d2 = branch.with_derivatives(s)
        want = (
            motion._within_limits(robot, T1, s, q_s),
            d1 * sd[:, None],
            d1 * sdd[:, None] + d2 * (sd * sd)[:, None],
        )
        assert got is not None
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
        fast = motion.moves(robot, q0, T1, speed=70.0)
        with monkeypatch.context() as m:
            m.setattr(_kernels, "branch_samples", lambda: None)
            plain = motion.moves(robot, q0, T1, speed=70.0)
        for g, w in zip(
            (fast.t, fast.q, fast.qd, fast.qdd), (plain.t, plain.q, plain.qd, plain.qdd)
        ):
            np.testing.assert_array_equal(g, w)
    # J1 turned 6 deg on its way: its upper limit just past the start leaves the line outside
    q0 = np.radians([10, -150, 160, 20, 40, 30])
    T0 = robot.placement("tool", q0)
    T1 = robot.placement("tool", q0 + np.radians([6, 0, 0, 0, 0, 0]))
    branch = straight.Branch(robot, straight.Line(T0, T1), q0)
    monkeypatch.setattr(robot, "upper", robot.upper.copy())
    robot.upper[0] = q0[0] + np.radians(3)
    s = np.linspace(0, 1, 50)
    assert branch.timed(s, np.ones(50), np.zeros(50)) is None
    with pytest.raises(Unreachable, match="J1 leaves its limits"):
        motion._within_limits(robot, T1, s, branch.with_derivatives(s)[0])


def test_warming_compiles_what_a_rigs_motions_call_and_nothing_is_left_to_compile() -> None:
    """A real-time link warms the per-call kernels before it streams: each example call has
    the types its callers pass, so after the warm a joint MOVE, a MOVE to a Loc with a TOOL, a
    MOVES, DRIVE and their self-collision checks compile nothing more (one signature each),
    and a first motion's plan holds the interpreter no longer than a later one's."""
    import numba  # noqa: F401

    import puma_head as ph
    from puma_head._kernels import jit

    jit.clear_per_call()  # fresh compilations: what earlier tests called them with is gone
    jit.warm_per_call()
    warmed = {k.fn.__name__: k for k in jit.PER_CALL if k.example is not None}
    assert {"branch_kernel", "branch_samples_kernel", "first_unproved_kernel", "travel_kernel",
            "joint_line_kernel", "profile_samples_kernel", "grid_ratios_kernel",
            "ik_one_kernel", "capsule_advance_kernel", "branch_line_kernel",
            "unwrap_kernel", "grid_checks_kernel"} <= set(warmed)  # fmt: skip
    assert all(k.warmed and len(k.kernel.signatures) == 1 for k in warmed.values())
    for k in jit.PER_CALL:  # jit.OPTIONS under each one's own: threads run them at once, exactly
        opts = k.kernel.targetoptions
        assert opts["nogil"] and not opts.get("fastmath", False), (k.fn.__name__, opts)
    rig = ph.Rig("puma560")
    rig.set_tool(ph.Loc(0, 0, 120, 0, 0, 0))
    rig.move(ph.JntAng(10, -40, 170, 0, 50, 0))
    loc = rig.loc
    rig.move(ph.Loc(loc.x + 30, loc.y - 20, loc.z, loc.o, loc.a, loc.t), path="straight")
    rig.move(ph.Loc(loc.x, loc.y + 40, loc.z - 10, loc.o, loc.a, loc.t))
    rig.drive(3, -10.0)
    grown = {n: k.kernel.signatures for n, k in warmed.items() if len(k.kernel.signatures) != 1}
    assert not grown, grown
