"""Calibrating the head on its arm: simulated labs, recovered parameters, honest errors."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import puma_head as ph
from puma_head import calibration as cb
from puma_head.exceptions import BadInput, BehindCamera

SIGMA = 0.3  # [px]
TRUTH, _GRID = cb.example_lab()  # a head off the report by a few mm, 0.5 deg and ~1 %


def target() -> np.ndarray:
    return _GRID.copy()


@pytest.fixture(scope="module")
def poses():
    return cb.plan("puma761", target(), 30, seed=1)


@pytest.fixture(scope="module")
def obs(poses):
    return cb.simulate(TRUTH, poses, target(), SIGMA, seed=2)


@pytest.fixture(scope="module")
def cal(obs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        return cb.calibrate(obs)


def _truth(name: str) -> float:
    return TRUTH.get(name, cb.defaults(ph.Robot("puma761"))[name])


#: every lens term live (the example lab has k2 = p1 = p2 = 0, where a wrong p or k2 term of
#: the lens Jacobian hides: 2 for 6 in p2's d(xd)/d(xn) passed there)
LENS = {"k1": -0.21, "k2": 0.07, "p1": 0.0015, "p2": -0.002}


@pytest.mark.parametrize("lens", [False, True], ids=["example lab", "every lens term live"])
def test_the_jacobian_is_the_models_derivative(obs, lens: bool) -> None:
    robot = ph.Robot("puma761")
    sub = obs.subset(np.arange(0, len(obs), 7))
    m = cb._Model(sub, cb._flange_points(robot, sub))
    values = {**cb.defaults(robot), **TRUTH}
    if lens:
        values.update({f"{k}_{eye}": v for k, v in LENS.items() for eye in ("left", "right")})
    x = np.array([values[n] for n in cb.PARAMETERS])
    _, J = m.pixels_and_jacobian(x)
    for i, name in enumerate(cb.PARAMETERS):
        h = 1e-6 * max(1.0, abs(x[i]))
        e = np.zeros_like(x)
        e[i] = h
        fd = (m.pixels_and_jacobian(x + e, False)[0] - m.pixels_and_jacobian(x - e, False)[0]) / (
            2 * h
        )
        np.testing.assert_allclose(J[:, i], fd.ravel(), rtol=1e-5, atol=1e-6, err_msg=name)


def test_a_lab_off_the_report_is_recovered(cal, obs, poses) -> None:
    for name in cb.PARAMETERS:
        z = (cal.params[name] - _truth(name)) / cal.std[name]
        assert abs(z) < 4.0, (name, cal.params[name], _truth(name), cal.std[name])
    assert cal.rms_px == pytest.approx(SIGMA * np.sqrt(2), rel=0.1)  # |d pixel| ~ sigma sqrt 2
    assert cal.rms_before_px > 20 * cal.rms_px  # the report's constants: far off
    assert len(cal.outliers) == 0
    # held out: new noise, new target points between the old ones
    held = cb.simulate(TRUTH, poses, target() + [40.0, 40.0, 0.0], SIGMA, seed=9)
    robot = cal.robot()
    px = np.array(
        [
            robot.project(held.point[k], held.q[k], held.head[k], held.eye[k])
            for k in range(len(held))
        ]
    )
    per_coordinate = np.sqrt(np.mean((px - held.pixel) ** 2))
    assert per_coordinate <= 1.2 * SIGMA


@pytest.mark.slow
def test_the_std_is_the_scatter_over_repeats(poses) -> None:
    """50 seeded repeats: the predicted std against the scatter of the estimates.

    The sample std of 50 draws has a relative standard error of 1 / sqrt(98) = 10 %: so the
    median ratio over the parameters is held to 20 %, and each one to 45 % (4.5 standard
    errors), which a wrong covariance (a missing residual scale, a wrong dof) breaks.
    """
    few = poses[:12]
    estimates, stds = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        for seed in range(50):
            c = cb.calibrate(cb.simulate(TRUTH, few, target(), SIGMA, seed=100 + seed))
            estimates.append([c.params[n] for n in cb.PARAMETERS])
            stds.append([c.std[n] for n in cb.PARAMETERS])
    ratio = np.std(estimates, axis=0, ddof=1) / np.mean(stds, axis=0)
    assert abs(np.median(ratio) - 1.0) < 0.2, ratio
    assert np.all(np.abs(ratio - 1.0) < 0.45), dict(zip(cb.PARAMETERS, ratio.round(2)))


def test_fixed_parameters_stay_and_one_eye_leaves_the_other(obs) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        c = cb.calibrate(obs, fixed={"NECK_OFFSET": -150.0, "k2_left": 0.0, "k2_right": 0.0})
        left = cb.calibrate(obs, estimate=[f"{p}_left" for p in cb._EYE_PARAMS])
    assert c.params["NECK_OFFSET"] == -150.0 and c.std["NECK_OFFSET"] == 0.0
    assert "NECK_OFFSET" not in c.estimated
    report = cb.defaults(ph.Robot("puma761"))
    for p in cb._EYE_PARAMS:
        assert left.params[f"{p}_right"] == report[f"{p}_right"]
    assert left.params["f_left"] != report["f_left"]
    with pytest.raises(BadInput, match="unknown parameter"):
        cb.calibrate(obs, estimate=["focal"])


def test_calibration_bad_input(obs, poses) -> None:
    with pytest.raises(BadInput, match="obs must be an Observations"):
        cb.calibrate({"q": obs.q})
    with pytest.raises(BadInput, match="nothing to estimate"):
        cb.calibrate(obs, estimate=[])
    with pytest.raises(BadInput, match="nothing to estimate"):
        cb.calibrate(obs, estimate=["f_left"], fixed={"f_left": 980.0})
    # a point behind the camera that saw it (a wrong row): named, not fitted around; the
    # solver's clamped depth would otherwise wreck the whole fit (measured: 2500 evaluations)
    bad = obs.subset(np.arange(len(obs)))
    robot = ph.Robot("puma761")
    T = robot.placement(f"cam_{bad.eye[3]}", bad.q[3], bad.head[3])
    bad.point[3] = T[:3, 3] - 500.0 * T[:3, 2]
    with pytest.raises(BehindCamera, match=r"observation\(s\) 3: the point is behind") as e:
        cb.calibrate(bad)
    assert e.value.indices == [3]
    # a target no pose can see: 6 m behind the robot, or too far for any pose
    with pytest.raises(ph.exceptions.PumaHeadError, match="no target point is in view"):
        cb.simulate(TRUTH, poses[:3], target() + [0.0, -6000.0, 0.0])
    with pytest.raises(ph.exceptions.PumaHeadError, match="found only 0 poses that see"):
        cb.plan("puma761", target() + [0.0, 20000.0, 0.0], 2)


def test_degenerate_data_warns_naming_the_inseparable_parameters(poses) -> None:
    one = cb.simulate(TRUTH, poses[:1], target(), SIGMA, seed=3)  # one pose, one depth
    with pytest.warns(cb.CalibrationWarning, match=r"cannot separate these parameters") as w:
        cb.calibrate(one)
    text = str(w[0].message)
    assert "not constrained at all" in text or "~" in text
    assert "azimuth_left_zero" in text or "cx_left" in text  # the classic pair, named


def test_outliers_are_set_aside_and_reported(obs) -> None:
    bad = obs.subset(np.arange(len(obs)))
    rng = np.random.default_rng(5)
    rows = rng.choice(len(bad), 20, replace=False)
    bad.pixel[rows] += rng.choice([-1, 1], (20, 2)) * 40.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        c = cb.calibrate(bad)
    assert set(rows) <= set(c.outliers.tolist())
    assert len(c.outliers) <= 25
    for name in ("NECK_OFFSET", "f_left", "altitude_zero"):
        assert abs(c.params[name] - _truth(name)) < 4 * c.std[name]


def test_save_load_reproduces_the_calibrated_robot(cal, obs, tmp_path: Path) -> None:
    path = cal.save(tmp_path / "head.yaml")
    loaded = ph.Robot("puma761", head_config=path)
    direct = cal.robot(tmp_path / "again.yaml")
    for k in range(0, len(obs), 53):
        a = loaded.project(obs.point[k], obs.q[k], obs.head[k], obs.eye[k])
        b = direct.project(obs.point[k], obs.q[k], obs.head[k], obs.eye[k])
        np.testing.assert_array_equal(a, b)
    # aim returns readings: the calibrated robot centres a point with its own readings
    q = obs.q[0]
    T = loaded.placement("flange", q)
    p = T[:3, :3] @ np.array([60.0, -150.0, 1400.0]) + T[:3, 3]
    h = loaded.aim(p, q)
    for eye in ("left", "right"):
        c = loaded.camera_for(eye)
        np.testing.assert_allclose(
            loaded.project(p, q, h, eye), c.project([0.0, 0.0, 1.0]), atol=1e-6
        )
    np.testing.assert_allclose(loaded.head_zeros, [cal.params[n] for n in cb._ZEROS])


def test_simulated_pixels_are_inside_the_image_less_its_margin(poses) -> None:
    """simulate keeps the points at least 5 px inside the image (before noise); some are
    near that edge, so the bound is what decides."""
    from puma_head.description import head_config

    size = np.array(head_config()["camera"]["image_size_px"], dtype=float)
    clean = cb.simulate(TRUTH, poses, target(), 0.0, seed=2)
    assert np.all((clean.pixel > 5.0) & (clean.pixel < size - 5.0))
    assert clean.pixel.max() > size.max() - 10.0 and clean.pixel.min() < 10.0


def test_the_saved_head_projects_as_the_fitted_model(cal, obs, tmp_path: Path) -> None:
    """The YAML written, read back by Robot, against the fit's own model (observed minus
    residuals): every number the writer drops or renames shows here, not when one file is
    compared with itself."""
    robot = ph.Robot("puma761", head_config=cal.save(tmp_path / "head.yaml"))
    modelled = obs.pixel - cal.residuals
    for k in range(len(obs)):
        px = robot.project(obs.point[k], obs.q[k], obs.head[k], obs.eye[k])
        np.testing.assert_allclose(px, modelled[k], atol=1e-6, err_msg=f"row {k}")
    assert cal.params["AZ_OFFSET_left"] != cal.params["AZ_OFFSET_right"]  # per eye, really


def test_a_head_yaml_saved_again_to_the_same_path_is_read_again(cal, obs, tmp_path: Path) -> None:
    """The head-YAML caches key on the file's bytes: no stale head from an earlier save."""
    from puma_head import description

    path = cal.save(tmp_path / "head.yaml")
    k = 7
    calibrated = ph.Robot("puma761", head_config=path).project(
        obs.point[k], obs.q[k], obs.head[k], obs.eye[k]
    )
    path.write_bytes((description.urdf_dir() / "config" / "rochester_head.yaml").read_bytes())
    again = ph.Robot("puma761", head_config=path).project(
        obs.point[k], obs.q[k], obs.head[k], obs.eye[k]
    )
    nominal = ph.Robot("puma761").project(obs.point[k], obs.q[k], obs.head[k], obs.eye[k])
    np.testing.assert_array_equal(again, nominal)
    assert np.abs(calibrated - nominal).max() > 1.0  # [px] the two heads really differ
    path.write_text("head: 1\n", encoding="utf-8")
    with pytest.raises(BadInput, match="is not a head YAML"):
        ph.Robot("puma761", head_config=path)
    with pytest.raises(BadInput, match="head_config: cannot read .*missing.yaml"):
        ph.Robot("puma761", head_config=tmp_path / "missing.yaml")


def test_observations_round_trip_through_csv(obs, tmp_path: Path) -> None:
    f = tmp_path / "obs.csv"
    obs.to_csv(f)
    back = cb.Observations.from_csv(f)
    for name in ("q", "head", "point", "pixel"):
        np.testing.assert_array_equal(getattr(back, name), getattr(obs, name))
    assert back.eye.tolist() == obs.eye.tolist()
    f.write_text("1,2,3\n", encoding="utf-8")
    with pytest.raises(BadInput, match=r"obs.csv:1: 3 fields, expected 15"):
        cb.Observations.from_csv(f)
    f.write_text(",".join(["1"] * 9 + ["left"] + ["x"] * 5) + "\n", encoding="utf-8")
    with pytest.raises(BadInput, match=r"obs.csv:1: not a row of numbers"):
        cb.Observations.from_csv(f)
    f.write_text(",".join(cb.Observations._COLUMNS) + "\n\n", encoding="utf-8")
    with pytest.raises(BadInput, match=r"obs.csv: no observations"):
        cb.Observations.from_csv(f)
    with pytest.raises(BadInput, match="eye must be 'left' or 'right'"):
        cb.Observations(obs.q[:1], obs.head[:1], ["middle"], obs.point[:1], obs.pixel[:1])
    with pytest.raises(BadInput, match="must all have N rows"):
        cb.Observations(obs.q[:2], obs.head[:1], ["left"], obs.point[:1], obs.pixel[:1])
    one = (obs.q[:1], obs.head[:1], ["left"], obs.point[:1], obs.pixel[:1])
    for i, name in enumerate(("q", "head", None, "point", "pixel")):
        if name is None:
            continue
        row = list(one)
        row[i] = row[i][0]  # one observation without its row axis: refused, by name
        with pytest.raises(BadInput, match=rf"^{name} must"):
            cb.Observations(*row)
    # a spreadsheet's CSV starts with a byte-order mark: read as if it had none
    obs.to_csv(f)
    f.write_bytes(b"\xef\xbb\xbf" + f.read_bytes())
    bom = cb.Observations.from_csv(f)
    np.testing.assert_array_equal(bom.pixel, obs.pixel)
    assert bom.eye.tolist() == obs.eye.tolist()


def test_the_cli_calibrates_and_the_urdf_takes_the_head(obs, tmp_path: Path) -> None:
    from .test_cli import run  # a subprocess, or cli.main in process under make mutate

    csv_path = tmp_path / "obs.csv"
    obs.to_csv(csv_path)
    out = tmp_path / "head.yaml"
    res = run("calibrate", str(csv_path), "--arm", "puma761", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "NECK_OFFSET" in res.stdout and "RMS" in res.stdout and out.is_file()
    urdf = run("urdf", "--arm", "puma761", "--head-config", str(out))
    assert urdf.returncode == 0, urdf.stderr
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf.stdout)
    data = model.createData()
    robot = ph.Robot("puma761", head_config=out)
    x = np.zeros(model.nq)
    pin.framesForwardKinematics(model, data, x)
    M = data.oMf[model.getFrameId("cam_right")].homogeneous
    M[:3, 3] *= 1000
    np.testing.assert_allclose(
        M, robot.placement("cam_right", np.zeros(6), -robot.head_zeros), atol=1e-9
    )


def _with_outliers(obs, rng: np.random.Generator, big: int, medium: int):
    """A copy with ``big`` rows 40 px off and ``medium`` rows 3 px off on each axis."""
    bad = obs.subset(np.arange(len(obs)))
    rows = rng.choice(len(bad), big + medium, replace=False)
    size = np.r_[np.full(big, 40.0), np.full(medium, 3.0)][:, None]
    bad.pixel[rows] += rng.choice([-1, 1], (big + medium, 2)) * size
    return bad, rows[:big], rows[big:]


def test_the_covariance_and_outliers_are_their_textbook_definitions(obs) -> None:
    """Outliers: |d pixel| > OUTLIER_FACTOR x the *median* |d pixel| (the 3 px rows are caught by
    the median and would pass a mean: the test checks that it tells them apart). Covariance:
    s^2 (J^T J)^-1 over the inliers only, s^2 = r.r / (2 n_inliers - parameters), worked out
    here from the model's Jacobian at the solution, independently of calibrate's scaling."""
    bad, big, medium = _with_outliers(obs, np.random.default_rng(7), 20, 10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        c = cb.calibrate(bad)
    robot = ph.Robot("puma761")
    x = np.array([c.params[n] for n in cb.PARAMETERS])
    px, J = cb._Model(bad, cb._flange_points(robot, bad)).pixels_and_jacobian(x, True, False)
    r = px - bad.pixel
    d = np.hypot(r[:, 0], r[:, 1])
    by_median = np.flatnonzero(d > cb.OUTLIER_FACTOR * np.median(d))
    by_mean = np.flatnonzero(d > cb.OUTLIER_FACTOR * np.mean(d))
    assert set(by_median) != set(by_mean)  # the data tell the two rules apart
    assert set(big) | set(medium) <= set(c.outliers.tolist())
    np.testing.assert_array_equal(c.outliers, by_median)
    np.testing.assert_allclose(c.residuals, -r, atol=1e-9)
    inlier = np.repeat(d <= cb.OUTLIER_FACTOR * np.median(d), 2)
    cols = [cb.PARAMETERS.index(n) for n in c.estimated]
    Ji, ri = J[inlier][:, cols], r.ravel()[inlier]
    s2 = ri @ ri / (len(ri) - len(cols))
    cov = s2 * np.linalg.inv(Ji.T @ Ji)
    np.testing.assert_allclose(c.cov, cov, rtol=1e-6, atol=0)
    for i, n in enumerate(c.estimated):
        assert c.std[n] == pytest.approx(np.sqrt(cov[i, i]), rel=1e-6)
    assert c.rms_px == pytest.approx(
        np.sqrt(np.mean(d[d <= cb.OUTLIER_FACTOR * np.median(d)] ** 2))
    )


@pytest.mark.parametrize("rho", [0.9995, -0.9995])
def test_the_inseparable_warning_sees_correlations_of_either_sign(rho: float) -> None:
    cov = np.array([[4.0, 2.0 * rho], [2.0 * rho, 1.0]])  # std 2 and 1, correlation rho
    with pytest.warns(cb.CalibrationWarning, match=r"correlated above 0\.999: a ~ b"):
        cb._warn_if_inseparable(("a", "b"), np.eye(2), cov)
    with warnings.catch_warnings():
        warnings.simplefilter("error", cb.CalibrationWarning)
        cb._warn_if_inseparable(("a", "b"), np.eye(2), cov * [[1, 0.998], [0.998, 1]])


def test_the_std_is_the_scatter_over_repeats_with_outliers_present(poses) -> None:
    """A Monte Carlo of the whole fit, outliers present (5 % of rows 40 px off, 2 % 3 px
    off, fresh each repeat): the reported std against the scatter of 40 fits of a small
    problem (the rest held at the truth, the intrinsics and a zero estimated). The sample
    std of 40 draws has a relative standard error of 11 %: the median ratio is held to
    (0.75, 1.1), each one to 40 %. A robust fit that keeps its outliers (each still pulls it by
    ~f_scale) scattered 1.24-1.57x its std here (median 1.34), and fails."""
    few = poses[:10]
    est = ["f_left", "f_right", "cx_left", "cy_left", "cx_right", "cy_right", "altitude_zero"]
    held = {n: _truth(n) for n in cb.PARAMETERS if n not in est}  # the rest right, as known
    estimates, stds = [], []
    rng = np.random.default_rng(11)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cb.CalibrationWarning)
        for seed in range(40):
            clean = cb.simulate(TRUTH, few, target(), SIGMA, seed=300 + seed)
            n = len(clean)
            bad, _, _ = _with_outliers(clean, rng, n // 20, n // 50)
            c = cb.calibrate(bad, estimate=est, fixed=held)
            estimates.append([c.params[k] for k in est])
            stds.append([c.std[k] for k in est])
    ratio = np.std(estimates, axis=0, ddof=1) / np.mean(stds, axis=0)
    assert 0.75 < np.median(ratio) < 1.1, dict(zip(est, ratio.round(2)))
    assert np.all(np.abs(ratio - 1.0) < 0.4), dict(zip(est, ratio.round(2)))


def test_every_planned_pose_is_what_plan_promises() -> None:
    """``plan``'s poses, 200 of them: in limits (head included, as true angles), free of
    self-collision, the target's centre 0.6-3 m from FLANGE, and each head reading within
    8 deg of fixating it; the same seed gives the same poses."""
    robot = ph.Robot("puma761")
    centre = target().mean(axis=0)
    out = cb.plan("puma761", target(), 200, seed=3)
    assert len(out) == 200
    for q, h in out:
        robot.check_limits(q, h)
        assert not robot.in_collision(q, h)
        assert 600.0 < np.linalg.norm(centre - robot.placement("flange", q)[:3, 3]) < 3000.0
        assert np.abs(h - robot.aim(centre, q)).max() <= np.radians(8.0) + 1e-12
    again = cb.plan("puma761", target(), 200, seed=3)
    np.testing.assert_array_equal(np.array([np.r_[q, h] for q, h in again]),
                                  np.array([np.r_[q, h] for q, h in out]))  # fmt: skip


@pytest.mark.slow
def test_the_cli_simulates_the_same_lab_every_time(tmp_path: Path) -> None:
    """``calibrate --simulate``: the example lab's 30 seeded poses, written (its folder made)
    as the Python API writes them, then fitted: the same file on every run and machine."""
    from .test_cli import run

    csv_path = tmp_path / "new" / "obs.csv"
    res = run("calibrate", str(csv_path), "--simulate", "--arm", "puma761", "--json")
    assert res.returncode == 0, res.stderr
    truth, grid = cb.example_lab()
    cb.simulate(truth, cb.plan("puma761", grid, 30, seed=1), grid, 0.3, arm="puma761").to_csv(
        tmp_path / "api.csv"
    )
    assert csv_path.read_text() == (tmp_path / "api.csv").read_text()
    out = json.loads(res.stdout)
    assert out["written"] is None and out["rms_px"] < 0.5 < out["rms_before_px"]
    # --fix NAME=VALUE holds a parameter at the value given
    res = run("calibrate", str(csv_path), "--arm", "puma761", "--fix", "f_left=990", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["params"]["f_left"] == 990.0 != out["params"]["f_left"]


def test_a_save_is_0644_and_a_folder_it_cannot_write_is_named_not_its_temporary_file(
    cal, tmp_path: Path
) -> None:
    import os
    import stat

    old = os.umask(0o022)
    try:
        path = cal.save(tmp_path / "head.yaml")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644  # mkstemp's own is 0600
    assert [p.name for p in tmp_path.iterdir()] == ["head.yaml"]  # no temporary file left
    with pytest.raises(BadInput, match=r"cannot write .*head\.yaml: .*nosuch does not exist$"):
        cal.save(tmp_path / "nosuch" / "head.yaml")
    (tmp_path / "afile").write_text("x")
    with pytest.raises(BadInput, match=r"afile is not a folder$"):
        cal.save(tmp_path / "afile" / "head.yaml")
