"""Gaze control, closed loop (issue 24's scenarios), at 30 Hz with a 2-frame delay, puma761,
and 0.3 px of seeded pixel noise."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from puma_head import Robot, control, motion
from puma_head.exceptions import BadInput

ROOT = Path(__file__).resolve().parent.parent

Q = np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0])


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot("puma761")


def ahead(robot: Robot, q: np.ndarray, local: tuple[float, float, float]) -> np.ndarray:
    """A LAB point given in FLANGE [mm] at joints q."""
    T = robot.placement("flange", q)
    return T[:3, :3] @ np.asarray(local) + T[:3, 3]


def sinusoid(robot: Robot):
    """±250 mm at 0.4 Hz, sideways, 1.6 m in front of the head."""
    centre = ahead(robot, Q, (40.0, -120.0, 1600.0))
    side = robot.placement("flange", Q)[:3, 0]
    return lambda t: centre + side * 250.0 * np.sin(2 * np.pi * 0.4 * t)


def test_the_recorded_error_is_the_true_retinal_error(robot: Robot) -> None:
    """Recomputed from the recorded q, head and target with Robot.project, apart from the loop."""
    rec = control.run(robot, control.GazeController(robot), sinusoid(robot), 2.0, q=Q,
                      noise_px=0.3, seed=1)  # fmt: skip
    assert rec.t.shape == (61,) and rec.error_px.shape == (61, 2, 2) and rec.head.shape == (61, 3)
    for k in range(0, len(rec.t), 7):
        readings = rec.head[k] - robot.head_zeros
        for e, eye in enumerate(("left", "right")):
            px = robot.project(rec.target[k], rec.q[k], readings, eye)
            centre = np.array(robot.camera_for(eye).center)
            np.testing.assert_allclose(rec.error_px[k, e], px - centre, atol=1e-9)
    # what it saw is two ticks late, and noisy: not the truth of its own tick
    seen = rec.seen[10:] - np.array([robot.camera_for(e).center for e in ("left", "right")])
    assert np.abs(seen - rec.error_px[8:-2]).max() < 3.0  # the truth two ticks back, plus noise
    assert np.abs(seen - rec.error_px[10:]).max() > 3.0


def test_pursuit_with_prediction_holds_a_sinusoid(robot: Robot) -> None:
    f = sinusoid(robot)
    on = control.run(robot, control.GazeController(robot), f, 6.0, q=Q, noise_px=0.3, seed=1)
    off = control.run(robot, control.GazeController(robot, predict=False), f, 6.0, q=Q,
                      noise_px=0.3, seed=1)  # fmt: skip
    assert on.rms_px(1.5) <= 3.0, on.rms_px(1.5)
    assert off.rms_px(1.5) >= 3.0 * on.rms_px(1.5), (on.rms_px(1.5), off.rms_px(1.5))


def test_the_delay_is_real(robot: Robot) -> None:
    """Without prediction the head lags the target by the loop's delays: the servo's 1/gain,
    half a tick of hold, and the frames of video delay. Taking the 2 frames away shortens
    the lag from 1/30 + 1/60 + 2/30 = 0.117 s to 0.050 s, and the error by that factor, 2.33:
    measured 2.3."""
    f = sinusoid(robot)
    c = control.GazeController(robot, predict=False, gain=30.0)
    late = control.run(robot, c, f, 6.0, q=Q, seed=1).rms_px(1.5)
    c0 = control.GazeController(robot, predict=False, delay_frames=0, gain=30.0)
    now = control.run(robot, c0, f, 6.0, q=Q, seed=1).rms_px(1.5)
    lag = lambda d: 1 / c.gain + 0.5 / c.rate_hz + d / c.rate_hz  # noqa: E731
    assert late / now == pytest.approx(lag(2) / lag(0), rel=0.1), (late, now)


def test_vor_holds_a_still_target_while_the_arm_moves(robot: Robot) -> None:
    """A VAL MOVE at SPEED 50 that turns the head at up to ~130 deg/s."""
    p = ahead(robot, Q, (40.0, -120.0, 1600.0))
    traj = motion.move(robot, Q, Q + np.radians([20, 6, -10, 15, 10, 20]), speed=50)
    kw = dict(arm=traj, noise_px=0.3, seed=2)
    on = control.run(robot, control.GazeController(robot), lambda t: p, traj.duration + 0.5, **kw)
    off = control.run(robot, control.GazeController(robot, vor=False), lambda t: p,
                      traj.duration + 0.5, **kw)  # fmt: skip
    rate = np.degrees(np.abs(np.diff(on.head, axis=0))).max() * 30
    assert rate > 90.0  # the head really had to move
    assert on.rms_px() <= 1.0, on.rms_px()
    assert off.rms_px() >= 5.0 * on.rms_px(), (on.rms_px(), off.rms_px())
    np.testing.assert_array_equal(on.q, off.q)  # the same arm path


def test_a_jump_is_a_saccade_and_settles(robot: Robot) -> None:
    p = ahead(robot, Q, (40.0, -120.0, 1600.0))
    eye = robot.placement("cam_left", Q, robot.aim(p, Q))[:3, 3]
    jump = robot.placement("flange", Q)[:3, 0] * np.tan(np.radians(12.0)) * np.linalg.norm(p - eye)
    rec = control.run(robot, control.GazeController(robot), lambda t: p if t < 1.0 else p + jump,
                      2.0, q=Q, noise_px=0.3, seed=3)  # fmt: skip
    sacc = rec.saccades()
    assert len(sacc) == 1 and 1.0 < sacc[0].t <= 1.0 + 3 / 30  # seen two frames late
    assert 8.0 < sacc[0].amplitude_deg < 16.0
    err = np.linalg.norm(rec.error_px, axis=-1).max(axis=1)
    assert err[rec.t < 1.0].max() < 3.0 and err[np.searchsorted(rec.t, 1.0)] > 40.0
    assert err[rec.t >= 1.25].max() <= 3.0, err[rec.t >= 1.25].max()


def test_an_approach_keeps_both_eyes_on_it(robot: Robot) -> None:
    """From 3 m to 0.9 m: vergence follows the depth."""
    T = robot.placement("flange", Q)
    start = T[:3, 3] + T[:3, 2] * 3000 - T[:3, 1] * 120
    end = T[:3, 3] + T[:3, 2] * 900 - T[:3, 1] * 120
    rec = control.run(robot, control.GazeController(robot),
                      lambda t: start + (end - start) * min(t / 4.0, 1.0), 5.0, q=Q,
                      noise_px=0.3, seed=4)  # fmt: skip
    assert rec.rms_px(0.5) <= 3.0
    for e in range(2):  # each eye, not only on average
        assert np.sqrt(np.mean(np.sum(rec.error_px[rec.t >= 0.5, e] ** 2, -1))) <= 3.0
    verge = rec.head[:, 1] - rec.head[:, 2]
    assert abs(verge[-1]) > 3 * abs(verge[0])  # the eyes turned in as it came


def test_a_target_beyond_the_head_is_an_event_not_a_silent_clip(robot: Robot) -> None:
    p = ahead(robot, Q, (0.0, -120.0, 1600.0))
    side = robot.placement("flange", Q)[:3, 0]
    rec = control.run(robot, control.GazeController(robot),
                      lambda t: p + side * 1500.0 * min(t, 1.0) * 2, 1.5, q=Q, seed=5)  # fmt: skip
    kinds = {e.kind for e in rec.events}
    assert "limit" in kinds, kinds
    lo, hi = robot.lower[6:], robot.upper[6:]
    assert np.all(rec.head >= lo - 1e-12) and np.all(rec.head <= hi + 1e-12)


def test_rms_and_the_plot(robot: Robot, tmp_path) -> None:
    rec = control.run(robot, control.GazeController(robot), sinusoid(robot), 1.0, q=Q, seed=1)
    e = rec.error_px[rec.t >= 0.5]
    assert rec.rms_px(0.5) == pytest.approx(np.sqrt(np.mean(np.sum(e * e, axis=-1))))
    with pytest.raises(BadInput, match="no tick at or after 5.0 s"):
        rec.rms_px(5.0)
    png = rec.plot(tmp_path / "new" / "folder" / "gaze.png")  # its folders are made
    assert png.stat().st_size > 10_000


def test_bad_arguments_are_refused(robot: Robot) -> None:
    c = control.GazeController(robot)
    with pytest.raises(BadInput, match="needs a Robot with the head"):
        control.GazeController(Robot("puma761", head=False))
    with pytest.raises(BadInput, match="delay_frames must be a whole number"):
        control.GazeController(robot, delay_frames=-1)
    with pytest.raises(BadInput, match="rate_hz, saccade_px"):
        control.GazeController(robot, rate_hz=0.0)
    with pytest.raises(BadInput, match="eyes must be one of"):
        control.run(robot, c, lambda t: np.zeros(3), 1.0, eyes="render?")
    with pytest.raises(BadInput, match="another Robot"):
        control.run(Robot("puma761"), c, lambda t: np.zeros(3), 1.0)
    with pytest.raises(BadInput, match="duration_s must be positive"):
        control.run(robot, c, lambda t: np.zeros(3), 0.0)
    with pytest.raises(BadInput, match="arm must be a motion.Trajectory"):
        control.run(robot, c, lambda t: np.zeros(3), 1.0, arm=np.zeros((5, 6)))


@pytest.mark.slow
def test_rendered_eyes_close_the_loop_as_the_model_does(robot: Robot) -> None:
    """eyes="render": MuJoCo renders both eyes, OpenCV finds the sphere, the head moves through
    MuJoCo's servos. What it finds is the model's pixel to detection noise, and pursuit holds.
    (3 s: rendering runs at ~0.13x real time on this CPU, so 90 frame pairs cost ~25 s.)

    Each bound is a documented claim, not one renderer's run: detection within 0.3 px of the
    model's pixel (as ``test_sim.py`` holds every rendered sphere), the RMS within 1 px of the
    model eyes' (docs/gaze.md), and a loop that the rendering perturbs no more than the 0.3 px
    of pixel noise the benchmark assumes for the camera. A per-tick bound is not one: the bank
    of filters weighs its predictors sharply, so even 0.1 px of white noise moves single ticks
    by 1.5-2.0 px. The rendered run's worst tick (1.61 px) is bit-identical under MuJoCo 4.1
    and 4.2, and under OpenCV 4.14 and 5.1: no renderer moved the pixel."""
    from puma_head import sim

    f = control.target(robot, Q, "sine")
    try:
        rec = control.run(robot, control.GazeController(robot), f, 3.0, q=Q, eyes="render")
    except sim.RenderUnavailable as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    centre = np.array([robot.camera_for(e).center for e in ("left", "right")])
    truth_then = rec.error_px[:-2] + centre  # what the eyes showed two ticks before
    found = rec.seen[2:]
    assert np.isfinite(found).all()
    assert np.abs(found - truth_then).max() < 0.3  # detection noise: the sphere's centroid
    assert rec.rms_px(1.5) <= 4.0, rec.rms_px(1.5)
    assert 0 < rec.realtime < 50
    # the head went through MuJoCo's servos: near its command, never exactly on it
    servo = np.abs(rec.head - rec.commanded)
    assert 0 < servo.max() < np.radians(0.1), np.degrees(servo.max(axis=0))
    model = control.run(robot, control.GazeController(robot), f, 3.0, q=Q)
    np.testing.assert_array_equal(model.head, model.commanded)
    # docs/gaze.md's goal: rendered eyes within 1 px of the model eyes' RMS, over every servo step
    assert rec.rms_servo_px(1.5) <= model.rms_servo_px(1.5) + 1.0

    def rms_apart(run: control.Recording) -> float:  # tick by tick, from the model eyes' run
        d = run.error_px - model.error_px
        return float(np.sqrt(np.mean(d[run.t >= 1.5] ** 2)))

    noisy = [
        control.run(robot, control.GazeController(robot), f, 3.0, q=Q, noise_px=0.3, seed=s)
        for s in range(3)
    ]
    assert rms_apart(rec) <= np.mean([rms_apart(r) for r in noisy]), rms_apart(rec)


@pytest.mark.slow
def test_track_renders_and_writes_a_gif(tmp_path) -> None:
    """``puma-head track --eyes render``: the recording, the plot and a GIF of both eyes."""
    import json

    from puma_head import sim

    from .test_cli import run  # a subprocess, or cli.main in process under make mutate

    try:
        sim.Scene(Robot("puma761")).close()
    except sim.RenderUnavailable as exc:  # pragma: no cover - depends on the machine
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    res = run("track", "--arm", "puma761", "--target", "jump", "--seconds", "1.5",
              "--eyes", "render", "--out", str(tmp_path), "--json")  # fmt: skip
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert len(out["saccades"]) == 1 and 0 < out["realtime"] < 50
    from PIL import Image

    gif = Image.open(tmp_path / "eyes.gif")
    assert 30 < gif.n_frames <= 46 and gif.size == (512, 256)  # PIL merges repeated frames
    total = 0
    for k in range(gif.n_frames):  # merged frames add their ticks' 33 ms, kept in 10 ms units
        gif.seek(k)
        total += gif.info["duration"]
    assert total == 46 * 30
    data = np.load(tmp_path / "recording.npz")
    assert data["error_px"].shape == (46, 2, 2) and data["events"][0][1] == "saccade"


def test_the_plot_draws_each_eyes_error_and_marks_each_saccade(
    robot: Robot, tmp_path, saved_figures: list
) -> None:
    """What the figure shows: |error| per eye against time, a dotted line at each saccade,
    on a symlog axis from 0, titled with the count (the figure is read, not its file size)."""
    p = ahead(robot, Q, (40.0, -120.0, 1600.0))
    jump = robot.placement("flange", Q)[:3, 0] * 300.0
    rec = control.run(robot, control.GazeController(robot), lambda t: p if t < 0.5 else p + jump,
                      1.2, q=Q, seed=3)  # fmt: skip
    figures = saved_figures
    rec.plot(tmp_path / "gaze.png")
    (ax,) = figures[0].axes
    for e, eye in enumerate(("left", "right")):
        (line,) = [x for x in ax.lines if x.get_label() == eye]
        np.testing.assert_array_equal(line.get_xdata(), rec.t)
        np.testing.assert_array_equal(line.get_ydata(), np.linalg.norm(rec.error_px[:, e], axis=-1))
    marks = [x for x in ax.lines if x.get_linestyle() == ":"]
    assert len(rec.saccades()) == 1
    assert [m.get_xdata()[0] for m in marks] == [s.t for s in rec.saccades()]
    assert ax.get_yscale() == "symlog" and ax.get_ylim()[0] == 0.0
    assert ax.get_xlabel() == "time [s]" and "1 saccade(s)" in ax.get_title()
    rec.plot(tmp_path / "named.png", title="mine")
    assert figures[1].axes[0].get_title() == "mine"


def test_a_recording_saves_every_array_and_each_event_as_a_text_row(robot: Robot, tmp_path) -> None:
    """``Recording.save``: the ``.npz`` holds each array as recorded (NaN where it was), and
    each event as (t [s], kind, amplitude [deg], detail) text, in order."""
    rec = control.run(robot, control.GazeController(robot), control.target(robot, Q, "jump"),
                      1.5, q=Q, noise_px=0.3, seed=2)  # fmt: skip
    assert rec.saccades()
    path = rec.save(tmp_path / "new" / "rec.npz")  # its folder is made
    assert path == tmp_path / "new" / "rec.npz"
    data = np.load(path)
    for name in ("t", "q", "head", "target", "error_px", "seen"):
        np.testing.assert_array_equal(data[name], getattr(rec, name), err_msg=name)
    assert float(data["rate_hz"]) == rec.rate_hz == 30.0
    rows = data["events"]
    assert rows.shape == (len(rec.events), 4)
    for row, ev in zip(rows, rec.events):
        assert float(row[0]) == pytest.approx(ev.t, abs=1e-6)
        assert (row[1], row[3]) == (ev.kind, ev.detail)
        assert float(row[2]) == pytest.approx(ev.amplitude_deg, abs=1e-4)
    quiet = control.Recording(rec.t[:2], rec.q[:2], rec.head[:2], rec.target[:2],
                              rec.error_px[:2], rec.seen[:2])  # fmt: skip
    assert np.load(quiet.save(tmp_path / "quiet.npz"))["events"].shape == (0, 4)


def test_a_gif_has_a_frame_a_tick_at_the_vision_rate_or_the_fps_asked(
    robot: Robot, tmp_path
) -> None:
    """``Recording.gif``: each kept frame in order, one tick long (or ``1000 / fps`` ms)."""
    from PIL import Image

    colours = [(200, 30, 30), (30, 200, 30), (30, 30, 200)]
    frames = [np.full((256, 512, 3), c, dtype=np.uint8) for c in colours]
    z = np.zeros((3, 2, 2))
    rec = control.Recording(np.arange(3) / 25.0, np.zeros((3, 6)), np.zeros((3, 3)),
                            np.zeros((3, 3)), z, z, rate_hz=25.0, frames=frames)  # fmt: skip
    for fps, ms in ((None, 40), (10.0, 100)):
        gif = Image.open(rec.gif(tmp_path / "sub" / f"eyes_{fps}.gif", fps=fps))
        assert gif.n_frames == 3 and gif.size == (512, 256)
        for k, c in enumerate(colours):
            gif.seek(k)
            assert gif.info["duration"] == ms
            np.testing.assert_allclose(np.asarray(gif.convert("RGB"))[128, 256], c, atol=8)
    empty = control.Recording(rec.t, rec.q, rec.head, rec.target, z, z)
    with pytest.raises(BadInput, match='no frames: run with eyes="render" and keep_frames=True'):
        empty.gif(tmp_path / "none.gif")


def test_the_scenarios_are_the_documented_motions_in_front_of_the_head(robot: Robot) -> None:
    """``target``: a sine of ±250 mm sideways at 0.4 Hz 1.6 m away; a 12 deg jump at 1 s; an
    approach from 3 m to 0.9 m in 4 s; each ahead of the head (aimed, it turns < 5 deg)."""
    T = robot.placement("flange", Q)
    side, ahead_z, o = T[:3, 0], T[:3, 2], T[:3, 3]
    sine, jump, approach = (control.target(robot, Q, k) for k in control.TARGETS)
    c = sine(0.0)
    assert (c - o) @ ahead_z == pytest.approx(1600.0)
    np.testing.assert_allclose(sine(0.625) - c, 250.0 * side, atol=1e-9)  # a quarter period
    np.testing.assert_allclose(sine(2.5), c, atol=1e-9)
    np.testing.assert_array_equal(jump(0.999), c)
    eye = robot.placement("cam_left", Q, robot.aim(c, Q))[:3, 3]
    a, b = c - eye, jump(1.0) - eye
    assert np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))) == pytest.approx(
        12.0, abs=0.2
    )
    assert (approach(0.0) - o) @ ahead_z == pytest.approx(3000.0)
    assert (approach(2.0) - o) @ ahead_z == pytest.approx(1950.0)
    np.testing.assert_array_equal(approach(4.0), approach(9.0))
    assert (approach(4.0) - o) @ ahead_z == pytest.approx(900.0)
    for p in (c, approach(0.0)):  # (0.9 m away the eyes converge by 10 deg)
        assert np.degrees(np.abs(robot.aim(p, Q))).max() < 5.0
    with pytest.raises(BadInput, match="kind must be one of"):
        control.target(robot, Q, "circle")


@pytest.mark.parametrize("accel", [False, True])
def test_the_process_noise_is_the_continuous_white_noise_integral(accel: bool) -> None:
    """Each model's Q is the integral of e^(As) B q B^T e^(A^T s) over a tick (Van Loan's
    matrix exponential, an independent computation): white acceleration into a constant
    velocity, or white jerk into a constant acceleration; and F is e^(A dt) where it moves."""
    from scipy.linalg import expm

    E3, Z = np.eye(3), np.zeros((3, 3))
    if accel:
        A, B = np.block([[Z, E3, Z], [Z, Z, E3], [Z, Z, Z]]), np.vstack([Z, Z, E3])
    else:
        A, B = np.block([[Z, E3, Z], [Z, Z, Z], [Z, Z, Z]]), np.vstack([Z, E3, Z])
    noise, dt = 7.0, 1.0 / 30.0
    M = np.zeros((18, 18))
    M[:9, :9], M[:9, 9:], M[9:, 9:] = -A, B @ B.T * noise**2, A.T
    E = expm(M * dt)
    model = control.KalmanModel(accel, noise)
    np.testing.assert_allclose(model.Q(dt), E[9:, 9:].T @ E[:9, 9:], rtol=1e-9, atol=1e-15)
    if accel:  # (the constant-velocity model also zeroes the acceleration it does not model)
        np.testing.assert_allclose(model.F(dt), expm(A * dt), atol=1e-15)


def test_the_banks_estimate_is_the_mixtures_mean_and_covariance() -> None:
    """The bank's output: the mean and covariance of its filters' Gaussians mixed by their
    weights, against 400 000 samples of that mixture."""
    rng = np.random.default_rng(3)
    tracker = control.Tracker([50.0, 5000.0])
    tracker.xs = rng.normal(0.0, 3.0, (2, 9))
    L = rng.normal(size=(2, 9, 9))
    tracker.Ps = L @ L.transpose(0, 2, 1) / 9.0
    tracker.w = np.array([0.3, 0.7])
    tracker._finish(1.5)
    n = 400_000
    pick = rng.random(n) < 0.3
    samples = np.where(
        pick[:, None],
        rng.multivariate_normal(tracker.xs[0], tracker.Ps[0], n),
        rng.multivariate_normal(tracker.xs[1], tracker.Ps[1], n),
    )
    assert tracker.t == 1.5
    np.testing.assert_allclose(tracker.x, samples.mean(axis=0), atol=0.03)
    np.testing.assert_allclose(tracker.P, np.cov(samples.T), atol=0.1)


def test_one_eye_keeps_the_point_on_its_ray_and_says_so(robot: Robot) -> None:
    """When one eye loses the target the other's ray still measures it: the point on that ray
    nearest the prediction, known to sigma / f across the ray and to the prior along it; the
    estimate stays on the target, and a "one eye" event says so."""
    c = control.GazeController(robot)
    c.reset()
    p = ahead(robot, Q, (40.0, -120.0, 1600.0))
    h = robot.aim(p, Q)
    both = np.array([robot.project(p, Q, h, e) for e in ("left", "right")])
    left_only = np.vstack([both[0], [np.nan, np.nan]])
    n = 60
    for k in range(n):  # 2 s at 30 Hz, a still target; the right eye loses it after 1 s
        seen = None if k < c.delay_frames else (both if k < 30 else left_only)
        c.step(k, k / c.rate_hz, Q, np.zeros(6), h, seen)
    kinds = [e.kind for e in c.events]
    assert "one eye" in kinds and "lost" not in kinds, kinds
    assert np.linalg.norm(c.estimate - p) < 1.0  # [mm]
    z, R = c._measure(n - 1 - c.delay_frames, left_only)
    o, d = robot.rays(both[0], Q, h, "left")
    o, d = o.reshape(3), d.reshape(3)
    np.testing.assert_allclose(np.cross(z - o, d), 0.0, atol=1e-9)  # on the left ray
    across = np.cross(d, [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    sigma = c.pixel_sigma / robot.camera_for("left").f * np.linalg.norm(z - o)
    assert across @ R @ across == pytest.approx(sigma**2, rel=1e-9)
    assert d @ R @ d == pytest.approx(np.trace(c.filter.P[:3, :3]), rel=1e-9)


def test_a_calibrated_heads_limits_are_on_its_readings(tmp_path) -> None:
    """The controller commands readings: its limits are the true limits less the encoder
    zeros, at each end (a calibrated head's zeros are not 0)."""
    from .test_one_robot import two_eyed_head

    robot = Robot("puma761", head_config=two_eyed_head(tmp_path))
    assert np.abs(robot.head_zeros).min() > 0
    c = control.GazeController(robot)
    np.testing.assert_array_equal(c.lower, robot.lower[6:] - robot.head_zeros)
    np.testing.assert_array_equal(c.upper, robot.upper[6:] - robot.head_zeros)


# ------------------------------------------------------------------------- the benchmark's motions
def test_the_scenarios_are_named_finite_and_seeded(robot) -> None:
    sc = control.scenarios(robot)
    assert len(sc) >= 16 and all(s.name == k for k, s in sc.items())
    for s in sc.values():
        pts = np.array([s.target(t) for t in np.linspace(0.0, s.seconds, 200)])
        assert pts.shape == (200, 3) and np.isfinite(pts).all(), s.name
        assert s.description and s.seconds > 0
    again, other = control.scenarios(robot), control.scenarios(robot, seed=1)
    t = np.linspace(0, 10, 50)
    a = np.array([sc["random"].target(x) for x in t])
    np.testing.assert_array_equal(a, np.array([again["random"].target(x) for x in t]))
    assert np.abs(a - np.array([other["random"].target(x) for x in t])).max() > 10.0
    assert sc["sine_x_0.5_during_move"].arm is not None and sc["sine_x_0.5"].arm is None


@pytest.mark.parametrize(
    ("axis", "k", "amp"), [("x", 0, 250.0), ("y", 1, 90.0), ("depth", 2, 300.0)]
)
@pytest.mark.parametrize("hz", [0.2, 0.5, 1.0])
def test_each_sinusoid_moves_along_its_own_flange_axis_at_its_frequency(
    robot, axis: str, k: int, amp: float, hz: float
) -> None:
    s = control.scenarios(robot)[f"sine_{axis}_{hz:g}"]
    T = robot.placement("flange", np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]))
    t = np.arange(0.0, 20.0, 0.01)  # a whole number of periods of each
    d = (np.array([s.target(x) for x in t]) - s.target(0.0)) @ T[:3, :3]  # in FLANGE axes
    assert np.abs(np.delete(d, k, axis=1)).max() < 1e-9  # nothing off its axis
    assert np.abs(d[:, k]).max() == pytest.approx(amp, rel=1e-3)
    spectrum = np.abs(np.fft.rfft(d[:, k]))
    assert np.fft.rfftfreq(len(t), 0.01)[np.argmax(spectrum)] == pytest.approx(hz)
    assert s.band_hz == hz


def test_the_random_motion_is_band_limited_to_1_hz_at_its_rms(robot) -> None:
    s = control.scenarios(robot)["random"]
    T = robot.placement("flange", np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]))
    t = np.arange(0.0, 40.0, 0.01)  # two periods of its slowest component (0.05 Hz)
    centre = T[:3, 3] + T[:3, 2] * 1600.0 + T[:3, 0] * 40.0 - T[:3, 1] * 120.0
    d = (np.array([s.target(x) for x in t]) - centre) @ T[:3, :3]
    np.testing.assert_allclose(np.sqrt((d**2).mean(axis=0)), [150.0, 60.0, 150.0], rtol=1e-6)
    power = np.abs(np.fft.rfft(d, axis=0)) ** 2
    freq = np.fft.rfftfreq(len(t), 0.01)
    assert power[freq > 1.01].sum() < 1e-9 * power.sum()


def test_a_scenario_runs_through_the_loop(robot) -> None:
    s = control.scenarios(robot)["sine_x_0.5_during_move"]
    q0 = np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0])
    rec = control.run(robot, control.GazeController(robot), s.target, 2.0, q=q0, arm=s.arm,
                      noise_px=0.3, seed=1)  # fmt: skip
    assert np.isfinite(rec.rms_px(1.0)) and rec.rms_px(1.0) < 20.0
    assert np.abs(rec.q[-1] - q0).max() > np.radians(5)  # the arm moved during it


def test_the_servo_rate_error_ends_each_tick_where_the_next_tick_starts(robot) -> None:
    """Recording.servo_error_px is the retinal error at the end of each servo step: its last
    step of a tick is the next tick's error_px (the same state), and there are servo_hz/rate_hz
    steps a tick."""
    s = control.scenarios(robot)["lissajous"]
    rec = s.run(robot, noise_px=0.3, seed=1)
    sub = round(200.0 / 30.0)
    assert rec.servo_t.shape == (len(rec.t) * sub,) and rec.servo_error_px.shape[1:] == (2, 2)
    np.testing.assert_allclose(rec.servo_t[sub - 1 :: sub][:-1], rec.t[1:], atol=1e-12)
    np.testing.assert_allclose(rec.servo_error_px[sub - 1 :: sub][:-1], rec.error_px[1:],
                               atol=1e-9)  # fmt: skip
    assert rec.rms_servo_px(1.5) != pytest.approx(rec.rms_px(1.5), rel=1e-3)
    with pytest.raises(BadInput, match="no servo step at or after 99"):
        rec.rms_servo_px(99.0)


def test_the_limit_grows_with_the_motions_speed_and_bounds_the_controller(robot) -> None:
    """limit_px: the best predictor for one motion alone. Faster sinusoids are harder; and
    the controller, tuned for none of them, is never below it."""
    sc = control.scenarios(robot)
    limits = [control.limit_px(sc[f"sine_x_{hz}"], robot)[0] for hz in ("0.2", "0.5", "1")]
    assert 0.3 < limits[0] < limits[1] < limits[2], limits
    got = control.limit_px(sc["sine_y_0.5"], robot)
    assert isinstance(got, control.Limit) and (got.px, got.jerk_mm_s3) == tuple(got)
    lim, jerk = got
    assert 100.0 < jerk < 1e6
    # the jerk it names is the one that gives its px: asked for that jerk alone, the same px
    assert control.limit_px(sc["sine_y_0.5"], robot, jerks_mm_s3=[jerk]).px == pytest.approx(lim)
    ours = sc["sine_y_0.5"].run(robot, control.GazeController(robot, pixel_sigma=0.3),
                                noise_px=0.3, seed=1).rms_servo_px(1.5)  # fmt: skip
    assert lim < ours
    # tuned for another motion, the same filter does worse on this one
    other = control.limit_px(sc["sine_y_0.5"], robot, jerks_mm_s3=[30_000.0])[0]
    assert other > 1.2 * lim


@pytest.mark.parametrize("name", ["sine_y_0.5", "lissajous", "random", "circle"])
def test_one_controller_is_within_the_goal_of_each_motions_limit(robot, name: str) -> None:
    """Issue 35's goal, on four band-limited motions up to 1 Hz: the RMS retinal error over
    every servo step after 1.5 s, model eyes, at most 1.4 x the limit + 0.3 px, with one
    controller (the defaults, told the true pixel noise)."""
    s = control.scenarios(robot)[name]
    lim = control.limit_px(s, robot)[0]
    ours = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3,
                 seed=1).rms_servo_px(1.5)  # fmt: skip
    assert ours <= 1.4 * lim + 0.3, (ours, lim)


@pytest.mark.parametrize("name", ["sine_x_0.5", "lissajous", "sine_depth_1"])
def test_pursuit_during_a_move_is_within_the_goal_of_pursuit_alone(robot, name: str) -> None:
    """Issue 35's goal for pursuit and the VOR at once: the motion while the arm makes a VAL
    MOVE, over the MOVE, at most 1.4 x the limit of the same pursuit with the arm still, over
    the same span, + 0.5 px."""
    sc = control.scenarios(robot)
    s = sc[f"{name}_during_move"]
    a, b = s.moving_s
    assert s.target is sc[name].target and 1.5 <= a < b < s.seconds
    alone = control.limit_px(sc[name], robot, after_s=a, until_s=b)[0]
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1)
    moving = (rec.t > a) & (rec.t < b)
    assert np.all(np.abs(rec.q[moving] - rec.q[0]).max(axis=1) > 0)  # the arm moves then
    np.testing.assert_array_equal(
        rec.q[rec.t <= a], np.broadcast_to(s.arm.q[0], (int((rec.t <= a).sum()), 6))
    )
    assert rec.rms_servo_px(a, b) <= 1.4 * alone + 0.5, (rec.rms_servo_px(a, b), alone)


def test_the_arm_start_and_the_windows_refuse_what_cannot_be(robot) -> None:
    s = control.scenarios(robot)["sine_x_0.5_during_move"]
    with pytest.raises(BadInput, match=r"arm_start_s must be a time >= 0 \[s\]"):
        control.run(robot, control.GazeController(robot), s.target, 1.0, arm=s.arm,
                    arm_start_s=-1.0)  # fmt: skip
    with pytest.raises(BadInput, match="no tick between 3 s and 2 s"):
        control.limit_px(s, robot, after_s=3.0, until_s=2.0)


def _reacquired_by(rec, t0: float, px: float = 8.0) -> float:
    """[s] the first servo step at or after t0 from which the error stays under px for 0.2 s."""
    e = np.linalg.norm(rec.servo_error_px, axis=-1).max(axis=1)
    steps = np.flatnonzero(rec.servo_t >= t0)
    for i in steps:
        window = (rec.servo_t >= rec.servo_t[i]) & (rec.servo_t < rec.servo_t[i] + 0.2)
        if np.all(e[window] < px):
            return float(rec.servo_t[i])
    return np.inf


def test_an_occluded_target_is_reacquired_within_a_third_of_a_second(robot) -> None:
    """One eye loses it for 0.3 s, then both: the events say so, and within 0.3 s of each
    reappearance the error is under 8 px for 0.2 s (pursuit of this motion alone peaks at
    about 6), with no saccade that makes it worse."""
    s = control.scenarios(robot)["occlusion"]
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1)
    kinds = [(round(e.t, 2), e.kind) for e in rec.events]
    assert (2.07, "one eye") in kinds and (3.57, "lost") in kinds, kinds
    assert [k for _, k in kinds].count("found") == 2
    e = np.linalg.norm(rec.servo_error_px, axis=-1).max(axis=1)
    for t0 in s.reappear_s:
        assert _reacquired_by(rec, t0) <= t0 + 0.3, (t0, _reacquired_by(rec, t0))
        for sac in rec.saccades():
            if t0 <= sac.t <= t0 + 0.3:  # a saccade then must close the gap, not widen it
                before = e[np.searchsorted(rec.servo_t, sac.t) - 1]
                after = e[np.searchsorted(rec.servo_t, sac.t + 0.1)]
                assert after < before, (sac, before, after)


def test_a_target_that_leaves_the_range_is_a_limit_event_and_pursuit_resumes(robot) -> None:
    """Swung out past the eyes' 60 deg and back: "limit" events while it is out of reach,
    and within 0.3 s of its return into reach the error is under 8 px for 0.2 s; the eyes
    do not lose it again."""
    s = control.scenarios(robot)["leave_range"]
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1)
    (back,) = s.reappear_s
    limits = [e.t for e in rec.events if e.kind == "limit"]
    assert limits and min(limits) < back - 1.0
    assert _reacquired_by(rec, back) <= back + 0.3
    assert not [e for e in rec.events if e.t > back and e.kind in ("lost", "one eye")]


def test_every_scenario_is_named_in_scenarios_and_track_runs_one(robot, tmp_path) -> None:
    import json

    from .test_cli import run

    assert tuple(control.scenarios(robot)) == control.SCENARIOS
    res = run("track", "--target", "circle", "--seconds", "2", "--json", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["rms_px"] < 5.0 and (tmp_path / "error.png").exists()


def test_limit_px_refuses_a_jerk_that_is_not_positive(robot) -> None:
    s = control.scenarios(robot)["ramp"]
    with pytest.raises(BadInput, match=r"jerks_mm_s3 must be positive numbers \[mm/s\^3\]"):
        control.limit_px(s, robot, jerks_mm_s3=[100.0, -1.0])


def _gaze_table(path) -> str:
    text = path.read_text(encoding="utf-8")
    return text[text.index("<!-- gaze-table -->") : text.index("<!-- /gaze-table -->")]


def test_the_docs_table_is_the_benchmarks_and_its_limits_are_limit_px(robot) -> None:
    """docs/gaze.md and benchmarks/RESULTS.md carry the same table, a row for every motion, and
    its limit column is what limit_px gives (seeded): the table is from a run of this code."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    docs = _gaze_table(root / "docs" / "gaze.md")
    assert docs == _gaze_table(root / "benchmarks" / "RESULTS.md")
    rows = {r.split("|")[1].strip().strip("`"): r.split("|") for r in docs.splitlines()[3:]}
    assert tuple(rows) == control.SCENARIOS
    sc = control.scenarios(robot)
    for name in ("ramp", "sine_y_0.5"):
        assert float(rows[name][2]) == round(control.limit_px(sc[name], robot)[0], 2), name
    assert all("met" in rows[n][5] for n in control.SCENARIOS[:-2]), "a goal is missed"
    # with imperfect video: every band-limited motion, and it alone, has its row, all met
    video = [n for n in control.SCENARIOS if rows[n][11].strip()]
    assert video == [n for n, s in sc.items() if s.band_hz is not None and not s.reappear_s]
    assert len(video) == 45 and all(rows[n][11].strip().startswith("met") for n in video)


def test_a_single_filter_of_a_given_jerk_is_one_filter_and_worse_mistuned(robot) -> None:
    """GazeController(jerk_mm_s3=J): one constant-acceleration filter of that jerk, no bank.
    Tuned far too low for the 1 Hz vertical sinusoid it lags, where the bank does not."""
    s = control.scenarios(robot)["sine_y_1"]
    assert s.moving_s is None  # no arm MOVE in the plain motions
    one = control.GazeController(robot, pixel_sigma=0.3, jerk_mm_s3=30.0)
    slow = s.run(robot, one, noise_px=0.3, seed=1).rms_servo_px(1.5)
    assert len(one.filter.models) == 1 and one.filter.models[0].accel
    assert one.filter.models[0].noise == 30.0
    bank = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1)
    assert slow > 1.5 * bank.rms_servo_px(1.5), (slow, bank.rms_servo_px(1.5))


#: Rows of docs/gaze.md's table recomputed here, chosen so that each of the benchmark's
#: parameters matters to one: the bank's weighting (every "ours"), the limit's jerk grid
#: (sine_x_1's best jerk is near its top), a motion's shape (stop_and_go's steps), each MOVE
#: (a row during each, measured over it) and the video (sine_y_1's last columns: drops, jitter
#: and the head's inertia).
TABLE_ROWS = (
    "sine_x_1",
    "stop_and_go",
    "sine_y_0.2_during_move",
    "sine_depth_1_during_wrist_move",
    "sine_depth_0.5",
)
VIDEO_ROWS = ("sine_y_1",)


def _bench():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "gaze_limit", ROOT / "benchmarks" / "gaze_limit.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def _row(name: str) -> list[str]:
    import re

    text = (ROOT / "docs" / "gaze.md").read_text(encoding="utf-8")
    m = re.search(rf"^\| `{re.escape(name)}` \|(.*)\|$", text, re.M)
    assert m, f"docs/gaze.md has no row for {name}"
    return [c.strip() for c in m.group(1).split("|")]


@pytest.mark.slow
def test_the_docs_table_is_what_the_benchmark_computes_to_its_printed_digits() -> None:
    """Hand mutants (the bank's weighting power 4 for 8, the limit's jerk grid cut at 8.2e3,
    a fifth step in stop_and_go) passed the whole suite while the docs' table went wrong."""
    bench = _bench()
    robot = Robot("puma761")
    motions = control.scenarios(robot)
    for name in TABLE_ROWS:
        cells = _row(name)
        limit, ours, _, _ = bench.measure(robot, motions[name])
        assert (f"{limit:.2f}", f"{ours:.2f}") == (cells[0], cells[1]), name
    for name in VIDEO_ROWS:  # the video's limit and ours: the last four columns' first two
        cells = _row(name)
        limit, ours, _, _ = bench.measure(robot, motions[name], bench.VIDEO)
        assert (f"{limit:.2f}", f"{ours:.2f}") == (cells[-4], cells[-3]), name


class _Steered(control.GazeController):
    """The controller, its believed target logged; steered at ``truth`` instead, if given."""

    def __init__(self, robot, truth=None, **kwargs) -> None:
        super().__init__(robot, **kwargs)
        self.truth, self.believed = truth, []

    def _target(self, t: float) -> np.ndarray:
        p = super()._target(t)
        self.believed.append((t, p))
        return p if self.truth is None else np.asarray(self.truth(t), dtype=float)


def test_the_wrist_move_turns_the_baseline_and_a_depth_error_costs_the_near_eye(robot) -> None:
    """docs/gaze.md's account of the 22 px spike, figure by figure."""
    sc = control.scenarios(robot)
    s = sc["sine_depth_1_during_wrist_move"]
    a, b = s.moving_s
    rec = s.run(robot, c := _Steered(robot, pixel_sigma=0.3), noise_px=0.3, seed=1)
    ours = rec.rms_servo_px(a, b)
    during = (rec.servo_t >= a) & (rec.servo_t < b)
    right = np.linalg.norm(rec.servo_error_px[during, 1], axis=-1)
    assert round(float(right.max())) == 22
    assert 2.6 <= rec.servo_t[during][np.argmax(right)] <= 2.75
    still = control.limit_px(sc["sine_depth_1"], robot, after_s=a, until_s=b)[0]
    moving = control.limit_px(s, robot, after_s=a, until_s=b)[0]
    assert (f"{ours:.2f}", f"{still:.2f}", f"{moving:.2f}") == ("5.24", "2.97", "4.49")
    assert f"{ours / moving:.2f}" == "1.17"
    # the control is exact: steered at the truth, the same run is within a pixel
    exact = s.run(robot, _Steered(robot, s.target, pixel_sigma=0.3), noise_px=0.3, seed=1)
    assert f"{exact.rms_servo_px(a, b):.2f}" == "0.84"

    def errors(steered, rec_) -> tuple[float, float]:  # [mm] RMS along and across the view
        along, across = [], []
        for t, p in steered.believed:
            if a <= t <= b - 0.01:
                i = min(np.searchsorted(rec_.servo_t, t), rec_.servo_t.size - 1)
                eye = robot.placement("cam_left", rec_.servo_q[i],
                                      rec_.servo_head[i] - robot.head_zeros)[:3, 3]  # fmt: skip
                true = np.asarray(s.target(t), dtype=float)
                v = (true - eye) / np.linalg.norm(true - eye)
                d = p - true
                along.append(d @ v)
                across.append(np.linalg.norm(d - (d @ v) * v))
        return float(np.sqrt(np.mean(np.square(along)))), float(np.sqrt(np.mean(np.square(across))))

    alone = dataclasses.replace(s, arm=None)
    c_still = _Steered(robot, pixel_sigma=0.3)
    rec_still = alone.run(robot, c_still, noise_px=0.3, seed=1)
    (al, ac), (al0, ac0) = errors(c, rec), errors(c_still, rec_still)
    assert (round(al), f"{ac:.1f}", round(al0), f"{ac0:.1f}") == (45, "3.4", 52, "3.8")
    # the view turns: the baseline off square to the line of sight, and the near eye's pan
    depth = robot.placement("flange", s.q)[:3, 2]  # the motion's axis, fixed in LAB
    p = np.asarray(s.target(2.65), dtype=float)

    def view(q: np.ndarray) -> tuple[float, np.ndarray, float]:
        h = robot.aim(p, q)
        left, right_ = (robot.placement(f"cam_{e}", q, h)[:3, 3] for e in ("left", "right"))
        base = (right_ - left) / np.linalg.norm(right_ - left)
        sight = p - 0.5 * (left + right_)
        off = np.degrees(np.arcsin(abs(base @ sight) / np.linalg.norm(sight)))
        pan = (robot.aim(p + depth, q) - robot.aim(p - depth, q))[2] / 2.0  # [rad/mm]
        return float(off), np.degrees(h), float(np.degrees(pan) * 100.0)

    off, h, pan = view(s.arm.at(np.array([2.65 - a]))[0][0])
    assert (round(off), round(view(s.arm.q[-1])[0]), round(view(s.q)[0])) == (21, 21, 1)
    assert (round(h[1]), round(h[2])) == (25, 15)
    pan0 = view(s.q)[2]
    assert (f"{pan:.2f}", f"{pan0:.2f}", f"{pan / pan0:.1f}") == ("1.23", "0.35", "3.5")


def test_a_frame_far_off_centre_but_where_expected_does_not_restart_the_filter(robot) -> None:
    """A fast sinusoid whose frames arrive one to three ticks late: the head lags, frames land
    40 px off centre, but each is where the bank expected it. A restart there (the filter at
    zero velocity on a target at 1.6 m/s) brought a train of 24 saccades."""
    s = control.scenarios(robot)["sine_x_1_during_wrist_move"]
    v = control.Video(delay_frames=(1, 3), seed=1)
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1,
                video=v)  # fmt: skip
    assert len(rec.saccades()) <= 6, [round(e.t, 2) for e in rec.saccades()]
    a, b = s.moving_s
    lim = control.limit_px(s, robot, after_s=a, until_s=b, video=v)[0]
    assert rec.rms_servo_px(a, b) <= 1.4 * lim + 0.5


def test_a_saccade_ends_when_its_command_arrives_not_when_a_lagging_head_does(robot) -> None:
    """With the head on its inertia (its motors saturate in a saccade), the saccade's command
    stops at the jump's aim. Driven by the readings instead, the command ran on while the head
    caught up, and the 1 Hz sinusoid during the MOVE ended some 300 px off."""
    s = control.scenarios(robot)["sine_x_1_during_move"]
    v = control.Video(head_inertia=True)
    rec = s.run(robot, control.GazeController(robot, pixel_sigma=0.3), noise_px=0.3, seed=1,
                video=v)  # fmt: skip
    assert rec.saccades()
    assert np.degrees(np.abs(rec.head - rec.commanded)).max() < 10.0  # [deg]
    a, b = s.moving_s
    lim = control.limit_px(s, robot, after_s=a, until_s=b, video=v)[0]
    assert rec.rms_servo_px(a, b) <= 1.4 * lim + 0.5
