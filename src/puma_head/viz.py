"""Looking at the robot: plots (matplotlib) and the 3-D scene (meshcat, via Pinocchio).

Both need the ``[viz]`` extra: ``pip install -e '.[viz]'`` in a puma-head checkout
(``make demo`` does it).
"""

from __future__ import annotations

import contextlib
import io
import math
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import optional
from ._plots import pyplot
from .exceptions import BadInput, PumaHeadError
from .workspace import plot_table_map

__all__ = ["Scene", "Viewer", "plot_stereo_noise", "plot_table_map", "screenshot"]


def plot_stereo_noise(study: dict[str, Any], path: str | Path) -> Path:
    """Plot :func:`puma_head.stereo.noise_study` (depth and x error against distance) to a PNG.

    The axes are distance [m] against error [mm].

    Args:
        study: the mapping ``noise_study`` returns.
        path: the PNG to write.

    Returns:
        The path written.
    """
    plt = pyplot()
    d = np.asarray(study["distance"]) / 1000.0
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    ax1.plot(d, study["depth_std_mc"], "o", label=f"Monte Carlo, σ = {study['sigma']:g} px")
    ax1.plot(d, study["depth_std_cov"], "-", label="first-order covariance")
    ax1.plot(d, study["depth_per_px"], "s--", label="1 px error in left x̂ alone")
    ax1.plot([2.0], [20.0], "r*", ms=14, label="TR 259 §11: ~20 mm at 2 m")
    ax1.set_xlabel("distance [m]")
    ax1.set_ylabel("depth error [mm]")
    ax1.set_title(f"Depth error, baseline {study['baseline']:.1f} mm ({study['method']})")
    ax1.grid(True, alpha=0.3)
    ax1.legend()
    ax2.plot(d, study["x_err_1deg"], "o-", label="x error, 1° left azimuth error")
    ax2.plot(d, study["x_std_mc"], "^-", label=f"x std, σ = {study['sigma']:g} px")
    ax2.plot([2.0], [20.0], "r*", ms=14, label="TR 259 §11: ~20 mm in x for 1°")
    ax2.set_xlabel("distance [m]")
    ax2.set_ylabel("lateral error [mm]")
    ax2.set_title("Lateral (x) error")
    ax2.grid(True, alpha=0.3)
    ax2.legend()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def screenshot(
    html: str | Path, png: str | Path, *, size: tuple[int, int] = (1100, 800), wait_ms: int = 8000
) -> Path:
    """A picture of a page (e.g. :meth:`Viewer.save_html`'s) taken by headless Chromium.

    Args:
        html: the page, a self-contained file.
        png: the PNG to write.
        size: (width, height) [px] of the window.
        wait_ms: [ms] of virtual time the page gets to draw before the picture.

    Returns:
        The PNG's path.

    Raises:
        PumaHeadError: no Chromium (Debian: ``apt-get install chromium``), or it wrote nothing.
    """
    browser = next(
        (p for n in ("chromium", "chromium-browser", "google-chrome") if (p := shutil.which(n))),
        None,
    )
    if browser is None:
        raise PumaHeadError("a screenshot needs headless Chromium: apt-get install chromium")
    out = Path(png)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as profile:
        cmd = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader",
            "--disable-background-networking",  # this machine's network is closed
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            f"--user-data-dir={profile}",
            f"--window-size={int(size[0])},{int(size[1])}",
            f"--virtual-time-budget={int(wait_ms)}",
            f"--screenshot={out.resolve()}",
            Path(html).resolve().as_uri(),
        ]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if not out.exists():
        raise PumaHeadError(f"Chromium wrote no picture of {html}: {res.stderr[-500:]}")
    return out


def _frustum_lines(camera: Any, T_lab_cam: np.ndarray, depth: float) -> np.ndarray:
    """(3, 2K) [m] line-segment endpoints of a camera's view frustum out to ``depth`` [mm]."""
    w, h = camera.size
    corners = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
    rays = camera.rays(corners)
    far = rays / rays[:, 2:3] * depth
    far_lab = far @ T_lab_cam[:3, :3].T + T_lab_cam[:3, 3]
    apex = T_lab_cam[:3, 3]
    segs = []
    for i in range(4):
        segs += [apex, far_lab[i], far_lab[i], far_lab[(i + 1) % 4]]
    return np.array(segs).T / 1000.0


class Viewer:
    """A meshcat scene of the robot, built on Pinocchio's ``MeshcatVisualizer``.

    Its arguments are puma-head's: joints [rad], points [mm]; meshcat's own scene is in metres.
    It draws the arm and head visuals, the axes of LAB, FLANGE and both cameras, both view
    frustums (the 512x512 image corners at ``frustum_depth``), gaze rays to a fixation point,
    and triangulated points.

    Args:
        robot: the :class:`~puma_head.Robot` to draw.
        zmq_url: an existing meshcat server; default starts one on 127.0.0.1.
    """

    def __init__(self, robot: Any, *, zmq_url: str | None = None) -> None:
        meshcat = optional("meshcat", "viz", "the viewer")
        from pinocchio.visualize import MeshcatVisualizer

        self.robot = robot
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL; url() has it
            self.viewer = meshcat.Visualizer(zmq_url=zmq_url)
        self._pviz = MeshcatVisualizer(robot.model, robot.visual_model, robot.visual_model)
        self._pviz.initViewer(viewer=self.viewer)
        self._pviz.loadViewerModel(rootNodeName="puma_head")
        self._set_view()
        #: the last :meth:`animate`'s ``meshcat.animation.Animation``
        self.animation: Any = None

    def _set_view(self) -> None:
        # Look from the window side (LAB -Y, TR 259 Figure 1), from the right and above.
        # meshcat's camera node "rotated" is Y-up: its (x, y, z) is LAB's (x, -z, y).
        target = np.eye(4)
        target[:3, 3] = (0.5, 0.6, 0.5)
        self.viewer["/Cameras/default"].set_transform(target)
        self.viewer["/Cameras/default/rotated/<object>"].set_property("position", [2.2, 1.0, 1.5])
        floor = np.eye(4)
        floor[2, 3] = -self.robot.config["physical"]["pedestal_height_mm"] / 1000.0
        self.viewer["/Grid"].set_transform(floor)
        self.viewer["/Background"].set_property("top_color", [0.93, 0.95, 0.98])
        self.viewer["/Background"].set_property("bottom_color", [0.62, 0.66, 0.72])

    def url(self) -> str:
        """The viewer's address, e.g. ``http://127.0.0.1:7000/static/``."""
        return str(self.viewer.url())

    def show(
        self,
        q: Any,
        head: Any = (0.0, 0.0, 0.0),
        *,
        fixation: Any = None,
        points: Any = None,
        frustum_depth: float = 600.0,
        axes: float = 0.12,
    ) -> None:
        """Draw the robot at (q, head) with frames, frustums, gaze rays and points.

        Args:
            q: (6,) [rad] arm joints.
            head: (3,) [rad] (phi, theta_L, theta_R).
            fixation: (3,) [mm] a LAB point: gaze rays are drawn from both lenses to it.
            points: (N, 3) [mm] LAB points to mark, e.g. triangulated ones.
            frustum_depth: [mm] how far to draw the view frustums.
            axes: [m] the length of the frame axes.
        """
        import meshcat.geometry as mg

        robot = self.robot
        x = robot.config_vector(q, head)
        self._pviz.display(x)
        P = robot.placements(q, head)
        for name in ("lab", "flange", "cam_left", "cam_right"):
            T = P[name].copy()
            T[:3, 3] /= 1000.0
            node = self.viewer["frames"][name]
            node.set_object(mg.triad(axes))
            node.set_transform(T)
        for eye, color in (("left", 0x2060D0), ("right", 0xD04020)):
            lines = _frustum_lines(robot.camera_for(eye), P[f"cam_{eye}"], frustum_depth)
            self.viewer["frustums"][eye].set_object(
                mg.LineSegments(mg.PointsGeometry(lines), mg.LineBasicMaterial(color=color))
            )
        if fixation is not None:
            f = np.asarray(fixation, dtype=float) / 1000.0
            segs = np.array([P["cam_left"][:3, 3] / 1000.0, f, P["cam_right"][:3, 3] / 1000.0, f]).T
            self.viewer["gaze"].set_object(
                mg.LineSegments(mg.PointsGeometry(segs), mg.LineBasicMaterial(color=0x10A050))
            )
            self.viewer["fixation"].set_object(
                mg.Sphere(0.015), mg.MeshLambertMaterial(color=0x10A050)
            )
            Tf = np.eye(4)
            Tf[:3, 3] = f
            self.viewer["fixation"].set_transform(Tf)
        if points is not None:
            pts = np.atleast_2d(np.asarray(points, dtype=float)) / 1000.0
            amber = np.tile(np.array([[0.88], [0.63], [0.0]]), (1, len(pts)))
            self.viewer["points"].set_object(
                mg.PointsGeometry(pts.T, color=amber), mg.PointsMaterial(size=0.02)
            )

    def animate(
        self,
        path: Any,
        head: Any = (0.0, 0.0, 0.0),
        *,
        fps: float = 30.0,
        trace: bool = True,
        axes: float = 0.12,
        frustum_depth: float = 600.0,
    ) -> int:
        """Play a :class:`~puma_head.motion.Trajectory` (or a list, in turn) as a meshcat animation.

        The animation is part of the scene, so :meth:`save_html` writes a page that plays it
        offline. The robot, FLANGE and the camera frames move; with ``trace`` the TOOL's path
        is drawn as a line.

        Args:
            path: the Trajectory (``t`` [s], ``q`` (M, 6) [rad]), or a list of them played one
                after another, e.g. ``rig.history``.
            head: (3,) [rad] the head angles, held during the motion.
            fps: [1/s] animation frames per second of motion time.
            trace: draw the TOOL origin's path.
            axes: [m] the length of the frame axes.
            frustum_depth: [mm] how far to draw the view frustums.

        Returns:
            The number of animation frames; the meshcat ``Animation`` is kept in
            :attr:`animation`.
        """
        import meshcat.geometry as mg
        import pinocchio as pin
        from meshcat.animation import Animation

        from .motion import Trajectory

        paths = [path] if isinstance(path, Trajectory) else path
        if not isinstance(paths, (list, tuple)) or not paths:
            paths = [None]
        if not all(isinstance(p, Trajectory) for p in paths):
            raise BadInput(
                f"animate takes a motion.Trajectory or a list of them, got {type(path).__name__}"
            )
        rate = float(fps)
        if not (math.isfinite(rate) and 0.0 < rate <= 240.0):
            raise BadInput(f"fps must be in (0, 240], got {fps!r}")
        robot = self.robot
        self.show(paths[0].q[0], head, axes=axes)
        chunks = []
        for p in paths:  # each path at the frame rate, its last sample included
            times = np.arange(0.0, p.duration, 1.0 / rate)
            chunks.append(p.at(np.append(times, p.duration) if p.duration > 0 else np.zeros(1))[0])
        qs = np.concatenate(chunks)
        vm = robot.visual_model
        vd = pin.GeometryData(vm)
        data = robot.model.createData()
        names = [
            self._pviz.getViewerNodeName(o, pin.GeometryType.VISUAL) for o in vm.geometryObjects
        ]
        frames = {n: robot.model.getFrameId(n) for n in ("flange", "cam_left", "cam_right")}
        frames = {n: i for n, i in frames.items() if i < robot.model.nframes}
        anim = Animation(default_framerate=rate)
        for k, qk in enumerate(qs):  # one meshcat keyframe per animation frame
            x = robot.config_vector(qk, head)
            pin.forwardKinematics(robot.model, data, x)
            pin.updateFramePlacements(robot.model, data)
            pin.updateGeometryPlacements(robot.model, data, vm, vd)
            with anim.at_frame(self.viewer, k) as frame:
                for g, name in enumerate(names):
                    frame[name].set_transform(vd.oMg[g].homogeneous)
                for name, fid in frames.items():
                    frame["frames"][name].set_transform(data.oMf[fid].homogeneous)
        self.viewer.set_animation(anim, play=True, repetitions=1)
        self.animation = anim
        # the frustums ride on the camera frames, so they move with them
        self.viewer["frustums"].delete()
        self.viewer["gaze"].delete()
        for eye, color in (("left", 0x2060D0), ("right", 0xD04020)):
            lines = _frustum_lines(robot.camera_for(eye), np.eye(4), frustum_depth)
            self.viewer["frames"][f"cam_{eye}"]["frustum"].set_object(
                mg.LineSegments(mg.PointsGeometry(lines), mg.LineBasicMaterial(color=color))
            )
        if trace:
            q_all = np.concatenate([p.q for p in paths])
            every = [*q_all[:: max(1, len(q_all) // 400)], q_all[-1]]
            pts = np.array([robot.placement("tool", qk)[:3, 3] for qk in every]) / 1000.0
            self.viewer["path"].set_object(
                mg.Line(mg.PointsGeometry(pts.T), mg.LineBasicMaterial(color=0xD08000, linewidth=3))
            )
        return len(qs)

    def table_map(self, tmap: Any, *, size: float = 0.008) -> None:
        """Mark a :class:`~puma_head.workspace.TableMap`'s points in the scene.

        Green: reachable and fixatable; blue: reachable only; amber: fixatable only; grey:
        neither.

        Args:
            tmap: the map.
            size: [m] the point size.
        """
        import meshcat.geometry as mg

        pts = tmap.points() / 1000.0
        reach, fix = tmap.reachable.ravel(), tmap.fixatable.ravel()
        palette = np.array([[0.6, 0.6, 0.6], [0.9, 0.6, 0.0], [0.15, 0.35, 0.85], [0.1, 0.7, 0.2]])
        colors = palette[2 * reach.astype(int) + fix.astype(int)]
        self.viewer["table_map"].set_object(
            mg.PointsGeometry(pts.T, color=colors.T), mg.PointsMaterial(size=size)
        )

    def static_html(self) -> str:
        """A self-contained HTML page of the current scene (it opens offline)."""
        return str(self.viewer.static_html())

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to ``path``; returns the path."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(self.static_html(), encoding="utf-8")
        return out

    def close(self) -> None:
        """Stop the meshcat server this scene started."""
        window = getattr(self.viewer, "window", None)
        server = getattr(window, "server_proc", None)
        if server is not None:
            server.kill()
            server.wait()


class Scene(Viewer):
    """Deprecated: the meshcat viewer is :class:`Viewer` now; ``Scene`` goes in 0.3.

    The name clashed with :class:`puma_head.sim.Scene`, MuJoCo's. Takes :class:`Viewer`'s
    arguments (joints [rad], points [mm]) and warns at each construction with a
    ``DeprecationWarning``.
    """

    def __init__(self, robot: Any, *, zmq_url: str | None = None) -> None:
        warnings.warn(
            "puma_head.viz.Scene is deprecated and goes in 0.3: use puma_head.viz.Viewer",
            DeprecationWarning,
            stacklevel=2,
        )
        super().__init__(robot, zmq_url=zmq_url)
