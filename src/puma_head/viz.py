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


#: What a still adds to its page: meshcat's "Open Controls" bar (dat.GUI's) hidden, and an
#: animation shown at its end, paused there: software-rendered in Chromium's virtual time,
#: an animation still playing sometimes never let the picture be taken (past 180 s where one
#: took 5), and the end is what a picture of it means
_STILL = """<style>.dg { display: none !important; }</style>
<script>
(function () {
  function end() {
    const a = viewer.animator;
    if (a && a.actions.length) { a.pause(); a.seek(1e9); return; }
    requestAnimationFrame(end);
  }
  requestAnimationFrame(end);
})();
</script>
"""


def screenshot(
    html: str | Path,
    png: str | Path,
    *,
    size: tuple[int, int] = (1100, 800),
    wait_ms: int = 8000,
    controls: bool = False,
) -> Path:
    """A picture of a page (e.g. :meth:`Viewer.save_html`'s) taken by headless Chromium.

    Args:
        html: the page, a self-contained file.
        png: the PNG to write.
        size: (width, height) [px] of the window.
        wait_ms: [ms] of virtual time the page gets to draw before the picture.
        controls: take the page as it is: meshcat's "Open Controls" bar, and an animation as
            it plays (a still hides the bar and shows an animation at its end).

    Returns:
        The PNG's path.

    Raises:
        PumaHeadError: no page at ``html``, no Chromium (Debian: ``apt-get install chromium``),
            or it wrote nothing.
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
        page = Path(html).resolve()
        if not page.is_file():
            raise PumaHeadError(f"no page to photograph at {html}")
        if not controls:  # a copy of the page with the bar hidden
            text = page.read_text(encoding="utf-8")
            page = Path(profile) / "still.html"
            end = text.rfind("</body>")
            page.write_text(text[:end] + _STILL + text[end:], encoding="utf-8")
        cmd = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader",
            "--disable-background-networking",  # a closed network: no background requests
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            f"--user-data-dir={Path(profile) / 'profile'}",
            f"--window-size={int(size[0])},{int(size[1])}",
            f"--virtual-time-budget={int(wait_ms)}",
            f"--screenshot={out.resolve()}",
            page.as_uri(),
        ]
        with _one_chromium():
            res = _run_chromium(cmd, timeout_s=180.0)
    if not out.exists():
        raise PumaHeadError(f"Chromium wrote no picture of {html}: {res.stderr[-500:]}")
    return out


@contextlib.contextmanager
def _one_chromium() -> Any:
    """One headless Chromium at a time on this machine (other processes wait their turn).

    Software-rendered pages with an animation, several at once, starve each other: two took
    10 and 30 s where one takes 5, and three ran past 180 s. A lock file serialises them.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield
        return
    with open(Path(tempfile.gettempdir()) / "puma-head-chromium.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _run_chromium(cmd: list[str], timeout_s: float) -> subprocess.CompletedProcess:
    """Run Chromium in its own process group, killed whole after ``timeout_s`` [s].

    Its renderer and GPU processes outlived the browser's own kill, and slowed the next run.
    """
    import os
    import signal

    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the group this call started, and only it
        out, err = proc.communicate()
        raise PumaHeadError(f"Chromium took more than {timeout_s:.0f} s: {err[-300:]}") from None
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


#: A saved page's labels and legend: each label is a LAB point [m] that the page projects
#: through the viewer's own three.js camera at every frame, so it stays on its point as the
#: view turns; and it turns the camera onto the target. LABELS, LEGEND and TARGET are filled
#: in as JSON.
_OVERLAY = """<style>
body { overflow: hidden; }
.ph-label { position: absolute; transform: translate(8px, -50%); pointer-events: none;
  font: 600 13px/1.25 sans-serif; padding: 1px 5px; border-radius: 3px; white-space: nowrap;
  background: rgba(255, 255, 255, 0.82); }
.ph-left { transform: translate(calc(-100% - 8px), -50%); }
.ph-legend { position: absolute; left: 12px; top: 12px; pointer-events: none;
  font: 13px/1.5 sans-serif; padding: 6px 10px; border-radius: 4px;
  background: rgba(255, 255, 255, 0.88); }
.ph-legend span { display: inline-block; width: 11px; height: 11px; margin-right: 6px;
  border-radius: 6px; vertical-align: -1px; }
</style>
<script>
(function () {
  const labels = LABELS, legend = LEGEND, target = TARGET;
  let aimed = false;
  const pane = document.getElementById("meshcat-pane");
  const divs = labels.map(function (l) {
    const d = document.createElement("div");
    d.className = l.left ? "ph-label ph-left" : "ph-label";
    d.textContent = l.text; d.style.color = l.color;
    document.body.appendChild(d);
    return d;
  });
  if (legend.length) {
    const box = document.createElement("div");
    box.className = "ph-legend";
    legend.forEach(function (e) {
      const row = document.createElement("div"), dot = document.createElement("span");
      dot.style.background = e.color; row.appendChild(dot);
      row.appendChild(document.createTextNode(e.text)); box.appendChild(row);
    });
    document.body.appendChild(box);
  }
  function place() {
    const cam = viewer.camera;
    // once meshcat has placed the camera (it starts at (3, 1, 0)), turn it onto the target
    if (!aimed && (cam.position.x !== 3 || cam.position.y !== 1 || cam.position.z !== 0)) {
      viewer.controls.target.set(target[0], target[1], target[2]);
      viewer.controls.update();
      viewer.set_dirty();
      aimed = true;
    }
    cam.updateMatrixWorld();
    const V = cam.matrixWorldInverse.elements, P = cam.projectionMatrix.elements;
    const w = pane.clientWidth, h = pane.clientHeight;
    labels.forEach(function (l, i) {
      const x = l.p[0], y = l.p[1], z = l.p[2];  // column-major 4 x 4s: view, then clip
      const a = V[0] * x + V[4] * y + V[8] * z + V[12];
      const b = V[1] * x + V[5] * y + V[9] * z + V[13];
      const c = V[2] * x + V[6] * y + V[10] * z + V[14];
      const d = V[3] * x + V[7] * y + V[11] * z + V[15];
      const X = P[0] * a + P[4] * b + P[8] * c + P[12] * d;
      const Y = P[1] * a + P[5] * b + P[9] * c + P[13] * d;
      const W = P[3] * a + P[7] * b + P[11] * c + P[15] * d;
      divs[i].style.display = W > 0 ? "" : "none";  // behind the camera: not shown
      divs[i].style.left = ((X / W + 1) / 2 * w) + "px";
      divs[i].style.top = ((1 - Y / W) / 2 * h) + "px";
    });
    requestAnimationFrame(place);
  }
  requestAnimationFrame(place);
})();
</script>
"""


def _metres(T: np.ndarray) -> np.ndarray:
    """A (4, 4) placement [mm] as meshcat takes it [m]."""
    out = np.array(T, dtype=float)
    out[:3, 3] /= 1000.0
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
        #: the saved page's labels, by key: (text, LAB point [m], CSS colour)
        self._labels: dict[str, tuple[str, np.ndarray, str, bool]] = {}
        self._legend: list[tuple[str, str]] = []
        self._target = np.zeros(3)  # [mm] what the saved page's camera looks at
        self._set_view()
        #: the last :meth:`animate`'s ``meshcat.animation.Animation``
        self.animation: Any = None

    def _set_view(self) -> None:
        # Look from the window side (LAB -Y, TR 259 Figure 1), from the right and above.
        self.look([500.0, 600.0, 500.0], [2700.0, -900.0, 1500.0])
        floor = np.eye(4)
        floor[2, 3] = -self.robot.config["physical"]["pedestal_height_mm"] / 1000.0
        self.viewer["/Grid"].set_transform(floor)
        self.viewer["/Background"].set_property("top_color", [0.93, 0.95, 0.98])
        self.viewer["/Background"].set_property("bottom_color", [0.62, 0.66, 0.72])

    def look(self, target: Any, eye: Any) -> None:
        """Put the camera at ``eye``, looking at ``target``.

        meshcat's orbit controls turn about the scene's origin, and its Python side has no way
        to move that: a live viewer looks from ``eye`` toward LAB's origin, and the saved page
        (:meth:`static_html`) turns its camera onto ``target`` as it opens.

        Args:
            target: (3,) [mm] in LAB.
            eye: (3,) [mm] in LAB.
        """
        target_mm = np.asarray(target, dtype=float).reshape(3)
        e = np.asarray(eye, dtype=float).reshape(3) / 1000.0
        if (
            not (np.isfinite(target_mm).all() and np.isfinite(e).all())
            or not (e * 1000.0 - target_mm).any()
        ):
            raise BadInput(f"look needs finite, distinct target and eye, got {target}, {eye}")
        self._target = target_mm
        self.viewer["/Cameras/default"].set_transform(np.eye(4))
        # meshcat's camera node "rotated" is Y-up: LAB's (x, y, z) is its (x, z, -y)
        self.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(e[0]), float(e[2]), float(-e[1])]
        )

    def frame(
        self, points: Any = None, *, direction: Any = (1.0, -1.6, 0.9), fill: float = 0.8
    ) -> None:
        """Aim the camera so that ``points`` fill the view, seen from ``direction``.

        Args:
            points: (N, 3) [mm] LAB points that must be in view; default every labelled one
                (what :meth:`show` and :meth:`animate` drew).
            direction: (3,) from the points' centre toward the camera, in LAB (the default is
                from the window side, the right and above).
            fill: the share of the view's height the points' bounding sphere takes.
        """
        if points is None:
            points = [label[1] * 1000.0 for label in self._labels.values()]
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if pts.shape[-1] != 3 or not len(pts) or not np.isfinite(pts).all():
            raise BadInput(f"frame needs finite (N, 3) points [mm], got shape {pts.shape}")
        d = np.asarray(direction, dtype=float).reshape(3)
        if not np.isfinite(d).all() or not d.any() or not 0.0 < fill <= 1.0:
            raise BadInput(f"frame needs a direction and 0 < fill <= 1, got {direction}, {fill}")
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
        radius = max(float(np.linalg.norm(pts - centre, axis=1).max()), 50.0)
        # meshcat's camera: a 75 deg vertical field of view
        distance = radius / math.sin(math.radians(75.0 / 2.0) * fill)
        self.look(centre, centre + d / np.linalg.norm(d) * distance)

    def label(
        self, key: str, text: str, point: Any, color: int = 0x203040, *, left: bool = False
    ) -> None:
        """Label a LAB point in the saved page (:meth:`static_html`).

        A key's label replaces the one it had.

        Args:
            key: the label's name, to replace or keep it.
            text: what it says.
            point: (3,) [mm] in LAB.
            color: 0xRRGGBB.
            left: put the text to the left of the point (default: to its right).
        """
        p = np.asarray(point, dtype=float).reshape(3)
        if not np.isfinite(p).all():
            raise BadInput(f"a label's point must be finite, got {point}")
        self._labels[key] = (str(text), p / 1000.0, f"#{int(color):06x}", bool(left))

    def legend(self, entries: Any) -> None:
        """A legend in the saved page's corner: ``[(text, 0xRRGGBB), ...]``; no units."""
        self._legend = [(str(t), f"#{int(c):06x}") for t, c in entries]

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
        self.label("lab", "LAB", P["lab"][:3, 3])
        # on a leader 250 mm back along FLANGE's z: at the flange itself the lenses' labels,
        # a few cm away, cover it
        F = P["flange"]
        off = F[:3, 3] - 250.0 * F[:3, 2]
        leader = np.column_stack([F[:3, 3], off]) / 1000.0
        self.viewer["leaders"]["flange"].set_object(
            mg.LineSegments(mg.PointsGeometry(leader), mg.LineBasicMaterial(color=0x203040))
        )
        self.label("flange", "FLANGE", off)
        for eye, color in (("left", 0x2060D0), ("right", 0xD04020)):
            lines = _frustum_lines(robot.camera_for(eye), P[f"cam_{eye}"], frustum_depth)
            self.viewer["frustums"][eye].set_object(
                mg.LineSegments(mg.PointsGeometry(lines), mg.LineBasicMaterial(color=color))
            )
            T = P[f"cam_{eye}"]
            left = eye == "left"  # the two eyes' labels on their own sides
            self.label(f"cam_{eye}", f"cam_{eye} (CamPos)", T[:3, 3], color, left=left)
            side = -0.4 if eye == "left" else 0.4  # each at an outer far corner of its own
            corner = np.array([side, side, 1.0]) * frustum_depth
            far = T[:3, :3] @ corner + T[:3, 3]
            self.label(f"frustum_{eye}", f"{eye} eye's view", far, color, left=left)
        if fixation is not None:
            f_mm = np.asarray(fixation, dtype=float).reshape(3)
            self.label("fixation", "fixation point", f_mm, 0x107040)
            self.label("gaze", "gaze rays", (P["cam_left"][:3, 3] + 3.0 * f_mm) / 4.0, 0x107040)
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
            self.label("points", "triangulated", pts[0] * 1000.0, 0x906000)

    def animate(
        self,
        path: Any,
        head: Any = (0.0, 0.0, 0.0),
        *,
        fps: float = 30.0,
        trace: bool = True,
        axes: float = 0.12,
        frustum_depth: float = 600.0,
        names: Any = None,
    ) -> int:
        """Play a :class:`~puma_head.motion.Trajectory` (or a list, in turn) as a meshcat animation.

        The animation is part of the scene, so :meth:`save_html` writes a page that plays it
        offline. The robot, FLANGE and the camera frames move; with ``trace`` the TOOL's path
        is drawn as a line, labelled at its start, its end and a third of the way along each
        motion with the motion's name and kind (joint-interpolated or straight); the labels of
        what moves (FLANGE, the cameras) are dropped, as they would stay behind.

        Args:
            path: the Trajectory (``t`` [s], ``q`` (M, 6) [rad]), or a list of them played one
                after another, e.g. ``rig.history``.
            head: (3,) [rad] the head angles, held during the motion.
            fps: [1/s] animation frames per second of motion time.
            trace: draw the TOOL origin's path.
            axes: [m] the length of the frame axes.
            frustum_depth: [mm] how far to draw the view frustums.
            names: one name a path for its label, e.g. VAL's ``["APPRO", "MOVES"]``; default
                the paths' numbers.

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
        nodes = [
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
                for g, node in enumerate(nodes):
                    frame[node].set_transform(vd.oMg[g].homogeneous)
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
        if names is None:
            names = [f"motion {k + 1}" for k in range(len(paths))]
        names = [str(n) for n in names]
        if len(names) != len(paths):
            raise BadInput(f"animate has {len(paths)} paths but {len(names)} names")
        # labels stay where they are put: those of what the animation moves would be wrong
        for key in [k for k in self._labels if k != "lab"]:
            del self._labels[key]
        if trace:
            q_all = np.concatenate([p.q for p in paths])
            every = [*q_all[:: max(1, len(q_all) // 400)], q_all[-1]]
            pts = np.array([robot.placement("tool", qk)[:3, 3] for qk in every]) / 1000.0
            self.viewer["path"].set_object(
                mg.Line(mg.PointsGeometry(pts.T), mg.LineBasicMaterial(color=0xD08000, linewidth=3))
            )
            first, last = robot.placement("tool", q_all[0]), robot.placement("tool", q_all[-1])
            back = np.linalg.norm(first[:3, 3] - last[:3, 3]) < 1.0  # [mm] a round trip
            ends = {"start": (first, 0x107040), "end": (last, 0xB02020)}
            for key, (at, color) in ends.items():
                self.viewer["path"][key].set_object(
                    mg.Sphere(0.02), mg.MeshLambertMaterial(color=color)
                )
                self.viewer["path"][key].set_transform(_metres(at))
                if not (back and key == "end"):
                    text = "start and end" if back else key
                    self.label(f"path:{key}", text, at[:3, 3], color, left=True)
            for k, (p, name) in enumerate(zip(paths, names)):
                # a third of the way along, on alternate sides: a motion back along another's
                # path (DEPARTS after MOVES) is labelled at another point
                at = robot.placement("tool", p.q[len(p.q) // 3])[:3, 3]
                kind = "straight" if p.kind == "straight" else "joint"
                self.label(f"motion:{k}", f"{k + 1} {name} ({kind})", at, 0x805000, left=k % 2 == 1)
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
        self.legend(
            [
                (
                    f"{name} ({int(n)} points)",
                    int.from_bytes((255 * palette[i]).astype(np.uint8).tobytes(), "big"),
                )
                for i, name, n in (
                    (3, "reachable and fixatable", (reach & fix).sum()),
                    (2, "reachable only", (reach & ~fix).sum()),
                    (1, "fixatable only", (~reach & fix).sum()),
                    (0, "neither", (~reach & ~fix).sum()),
                )
            ]
        )

    def static_html(self) -> str:
        """A self-contained HTML page of the current scene (it opens offline).

        Its labels and legend are drawn over it; no units (the scene is in metres).
        """
        page = str(self.viewer.static_html())
        import json

        # three.js is Y-up, and meshcat turns LAB's Z-up scene into it: LAB's (x, y, z) [m]
        # is (x, z, -y) in the coordinates of the camera's matrices
        labels = [
            {
                "text": t,
                "p": [round(float(v), 6) for v in (p[0], p[2], -p[1])],
                "color": c,
                "left": a,
            }
            for t, p, c, a in self._labels.values()
        ]
        legend = [{"text": t, "color": c} for t, c in self._legend]
        t = self._target / 1000.0  # three.js's coordinates, as the labels'
        overlay = (
            _OVERLAY.replace("LABELS", json.dumps(labels))
            .replace("LEGEND", json.dumps(legend))
            .replace("TARGET", json.dumps([float(t[0]), float(t[2]), float(-t[1])]))
        )
        end = page.rfind("</body>")
        return page[:end] + overlay + page[end:]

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
