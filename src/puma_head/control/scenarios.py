"""The gaze benchmark's target motions: named, seeded, laid out in front of the head.

Target points in mm of LAB, times in s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import as_array, choice
from ..model import Robot
from ..motion import Trajectory
from .controller import GazeController
from .loop import Recording, run

__all__ = [
    "MOVES",
    "SCENARIOS",
    "TARGETS",
    "Scenario",
    "scenarios",
    "target",
]


TARGETS = ("sine", "jump", "approach")


def target(robot: Robot, q: Any, kind: str) -> Callable[[float], np.ndarray]:
    """A moving target (time [s] to a LAB point [mm]), placed in front of the head at ``q``.

    Args:
        robot: the robot.
        q: (6,) [rad] the arm joints the scenario is laid out from.
        kind: ``"sine"``: ±250 mm sideways at 0.4 Hz, 1.6 m away; ``"jump"``: still, then a
            12 deg step sideways at 1 s; ``"approach"``: from 3 m to 0.9 m in 4 s.
    """
    kind = choice(kind, "kind", TARGETS)
    T = robot.placement("flange", q)
    x, y, z, o = T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3]
    centre = o + z * 1600.0 + x * 40.0 - y * 120.0
    if kind == "sine":
        return lambda t: centre + x * 250.0 * math.sin(2 * math.pi * 0.4 * t)
    if kind == "jump":
        eye = robot.placement("cam_left", q, robot.aim(centre, q))[:3, 3]
        step = x * math.tan(math.radians(12.0)) * float(np.linalg.norm(centre - eye))
        return lambda t: centre if t < 1.0 else centre + step
    start, end = o + z * 3000.0 - y * 120.0, o + z * 900.0 - y * 120.0
    return lambda t: start + (end - start) * min(t / 4.0, 1.0)


@dataclass(frozen=True)
class Scenario:
    """One target motion of the gaze benchmark, laid out in front of the head.

    Attributes:
        name: e.g. ``"sine_x_0.5"`` (FLANGE x, sideways, at 0.5 Hz).
        target: time [s] to the target's LAB point (3,) [mm].
        seconds: [s] how long to run it.
        band_hz: [Hz] the motion's highest frequency, or None (ramps, steps).
        description: what it is, in words.
        arm: the arm's VAL MOVE during it (a :class:`~puma_head.motion.Trajectory`), or None.
        q: (6,) [rad] the arm's joints it is laid out from (held, unless ``arm``).
        arm_start_s: [s] when the arm starts its MOVE (it holds at the MOVE's start until then).
        visible: time [s] to two bools (left, right eye sees it), or None (always both): an
            occluder, for :func:`run`'s ``visible``.
        reappear_s: [s] the times the target comes back into view or into the head's range,
            from which reacquisition is timed.
    """

    name: str
    target: Callable[[float], np.ndarray]
    seconds: float
    band_hz: float | None
    description: str
    arm: Trajectory | None = None
    q: np.ndarray = field(default_factory=lambda: np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]))
    visible: Callable[[float], Any] | None = None
    reappear_s: tuple[float, ...] = ()
    arm_start_s: float = 0.0

    @property
    def moving_s(self) -> tuple[float, float] | None:
        """[s] (start, end) of the arm's MOVE within the run, or None without one."""
        if self.arm is None:
            return None
        return self.arm_start_s, self.arm_start_s + self.arm.duration

    def run(
        self, robot: Robot, controller: GazeController | None = None, **kwargs: Any
    ) -> Recording:
        """:func:`run` this motion: its duration, pose, arm and occluder.

        ``controller`` defaults to a :class:`GazeController` with its defaults; ``kwargs`` go
        to :func:`run` (``eyes``, ``noise_px``, ``seed``, ...).
        """
        controller = controller if controller is not None else GazeController(robot)
        kwargs.setdefault("q", self.q)
        return run(robot, controller, self.target, self.seconds, arm=self.arm,
                   arm_start_s=self.arm_start_s, visible=self.visible, **kwargs)  # fmt: skip


#: (axis name, FLANGE axis index, amplitude [mm]) of the sinusoids: sideways, vertical, depth
_SINE_AXES = (("x", 0, 250.0), ("y", 1, 90.0), ("depth", 2, 300.0))
#: [Hz] the sinusoids' frequencies
_SINE_HZ = (0.2, 0.5, 1.0)
#: The motions that :func:`scenarios` also gives during an arm MOVE.
_BASE = (
    *(f"sine_{name}_{hz:g}" for name, _, _ in _SINE_AXES for hz in _SINE_HZ),
    "lissajous", "lissajous_depth", "random", "ramp", "stop_and_go", "pendulum", "circle",
    "approach_recede",
)  # fmt: skip
#: [deg] the arm's two MOVEs during the motions, from the scenarios' pose, at SPEED 50 from
#: 2 s: the shoulder and elbow (``_during_move``), and with them the wrist rolling
#: (``_during_wrist_move``: the VOR test's, J4 +15, J5 +10, J6 +20)
MOVES = {
    "move": (15.0, -5.0, 5.0, 0.0, 0.0, 0.0),
    "wrist_move": (20.0, 6.0, -10.0, 15.0, 10.0, 20.0),
}
#: The names of :func:`scenarios`, in order (``puma-head track --target NAME``).
SCENARIOS = (
    *_BASE,
    *(f"{n}_during_{m}" for m in MOVES for n in _BASE),
    "occlusion",
    "leave_range",
)


def scenarios(robot: Robot | None = None, q: Any = None, *, seed: int = 0) -> dict[str, Scenario]:
    """The named, seeded target motions of the gaze benchmark, in front of the head at ``q``.

    All are FLANGE-relative about a centre 1.6 m ahead of the head (as :func:`target`'s):
    sinusoids at 0.2, 0.5 and 1.0 Hz along FLANGE x (±250 mm), y (±90 mm) and depth (±300 mm);
    two Lissajous figures; band-limited random motion (20 sinusoids from 0.05 to 1 Hz, random
    phases from ``seed``); a constant-velocity ramp; stop-and-go; a pendulum; a circle about the
    centre; approach and recession; each of those again as ``<name>_during_move``, while the
    arm makes a VAL MOVE at SPEED 50 from 2 s (pursuit and the VOR at once), and as
    ``<name>_during_wrist_move``, while a MOVE also rolls the wrist (:data:`MOVES`); a sinusoid with
    one eye, then both, occluded (``occlusion``); and a target that swings out of the head's
    range and back (``leave_range``).

    Args:
        robot: the robot (with the head); default the lab's, ``Robot("puma761")``.
        q: (6,) [rad] the arm joints the scenarios are laid out from (default a pose that
            looks at the table: 10, -35, 75, 0, 35, 0 deg).
        seed: the random motion's seed.

    Returns:
        {name: :class:`Scenario`}, in a fixed order.
    """
    from .. import motion

    robot = robot if robot is not None else Robot("puma761")
    q0 = np.radians([10.0, -35.0, 75.0, 0.0, 35.0, 0.0]) if q is None else as_array(q, "q", (6,))
    T = robot.placement("flange", q0)
    axes, o = T[:3, :3].T, T[:3, 3]  # rows: FLANGE x, y, z in LAB
    centre = o + axes[2] * 1600.0 + axes[0] * 40.0 - axes[1] * 120.0
    out: dict[str, Scenario] = {}

    def add(name: str, f: Callable[[float], np.ndarray], seconds: float, band: float | None,
            what: str, arm: Trajectory | None = None, **more: Any) -> None:  # fmt: skip
        out[name] = Scenario(name, f, seconds, band, what, arm, q0.copy(), **more)

    _periodic(add, centre, axes)
    _random(add, centre, axes, seed)
    _steps_and_swings(add, centre, axes, o)
    bases = list(out.values())  # each motion also while the arm makes a VAL MOVE, from 2 s
    words = {"move": "a VAL MOVE", "wrist_move": "a VAL MOVE that rolls the wrist"}
    for m, deg in MOVES.items():
        move = motion.move(robot, q0, q0 + np.radians(deg), speed=50.0)
        for base in bases:
            add(f"{base.name}_during_{m}", base.target, base.seconds, base.band_hz,
                f"{base.description}, while the arm makes {words[m]} at SPEED 50 from 2 s",
                move, arm_start_s=2.0)  # fmt: skip
    _lost_and_found(add, centre, axes, o)
    return out


#: ``add(name, target, seconds, band_hz, description, arm=None, **more)``: a scenario's maker.
_Add = Callable[..., None]


def _along(centre: np.ndarray, axes: np.ndarray, k: int, amp: float,
           hz: float) -> Callable[[float], np.ndarray]:  # fmt: skip
    """A sinusoid of ``amp`` [mm] at ``hz`` [Hz] along FLANGE axis ``k`` about ``centre``."""
    return lambda t: centre + axes[k] * amp * math.sin(2 * math.pi * hz * t)


def _periodic(add: _Add, centre: np.ndarray, axes: np.ndarray) -> None:
    """The sinusoids along each FLANGE axis [mm, Hz], and the two Lissajous figures."""
    for name, k, amp in _SINE_AXES:
        for hz in _SINE_HZ:
            add(f"sine_{name}_{hz:g}", _along(centre, axes, k, amp, hz), max(6.0, 3.0 / hz), hz,
                f"±{amp:g} mm along FLANGE {name} at {hz:g} Hz")  # fmt: skip
    add("lissajous", lambda t: centre + axes[0] * 260.0 * math.sin(2 * math.pi * 0.4 * t)
        + axes[1] * 90.0 * math.sin(2 * math.pi * 0.8 * t), 6.0, 0.8,
        "x 260 mm at 0.4 Hz with y 90 mm at 0.8 Hz")  # fmt: skip
    add("lissajous_depth", lambda t: centre + axes[0] * 200.0 * math.sin(2 * math.pi * 0.3 * t)
        + axes[2] * 250.0 * math.sin(2 * math.pi * 0.5 * t + 0.7), 8.0, 0.5,
        "x 200 mm at 0.3 Hz with depth 250 mm at 0.5 Hz")  # fmt: skip


def _random(add: _Add, centre: np.ndarray, axes: np.ndarray, seed: int) -> None:
    """Band-limited random motion: 20 sinusoids, 0.05-1 Hz, random phases from ``seed``."""
    rng = np.random.default_rng(seed)
    freq = np.linspace(0.05, 1.0, 20)  # [Hz]
    phase = rng.uniform(0.0, 2 * math.pi, (3, freq.size))
    shape = 1.0 / np.sqrt(1.0 + freq / 0.3)  # more of the slow than of the fast
    rms = np.array([150.0, 60.0, 150.0])  # [mm] along FLANGE x, y, depth
    gain = rms[:, None] * shape[None, :] / math.sqrt(float((shape**2).sum()) / 2.0)

    def random_motion(t: float) -> np.ndarray:
        d = (gain * np.sin(2 * math.pi * freq[None, :] * t + phase)).sum(axis=1)
        return centre + axes.T @ d

    add(
        "random",
        random_motion,
        10.0,
        1.0,
        f"band-limited random (seed {seed}): 20 sinusoids, 0.05-1 Hz, RMS 150, 60, 150 mm",
    )


def _steps_and_swings(add: _Add, centre: np.ndarray, axes: np.ndarray, o: np.ndarray) -> None:
    """A ramp, stop-and-go, a pendulum, a circle, and approach and recession [mm, s]."""
    add("ramp", lambda t: centre + axes[0] * (-300.0 + 200.0 * min(max(t - 0.5, 0.0), 3.0)),
        4.5, None, "sideways at a constant 200 mm/s for 3 s, from -300 mm")  # fmt: skip

    def stop_and_go(t: float) -> np.ndarray:
        k, r = divmod(t, 1.0)  # 0.5 s moving 150 mm (a cosine step), 0.5 s still, 4 times
        step = 0.5 * (1 - math.cos(math.pi * min(r / 0.5, 1.0)))
        return centre + axes[0] * (-300.0 + 150.0 * (k + step if k < 4 else 4.0))

    add("stop_and_go", stop_and_go, 5.0, None, "150 mm sideways in 0.5 s, then 0.5 s still, x4")
    w = math.sqrt(9810.0 / 500.0)  # [rad/s] a 500 mm pendulum, 25 deg, hung above the centre
    swing = math.radians(25.0)

    def pendulum(t: float) -> np.ndarray:
        a = swing * math.cos(w * t)
        return centre + 500.0 * (axes[0] * math.sin(a) + axes[1] * (math.cos(a) - 0.7))

    add(
        "pendulum",
        pendulum,
        6.0,
        w / math.pi,
        "a 500 mm pendulum swinging 25 deg (0.7 Hz; its height at twice that)",
    )
    add("circle", lambda t: centre + 300.0 * (axes[0] * math.cos(2 * math.pi * 0.25 * t)
        + axes[2] * math.sin(2 * math.pi * 0.25 * t)), 8.0, 0.25,
        "a 300 mm circle about the centre, in the horizontal plane, at 0.25 rev/s")  # fmt: skip
    near, far = o + axes[2] * 900.0 - axes[1] * 120.0, o + axes[2] * 3000.0 - axes[1] * 120.0
    add("approach_recede", lambda t: far + (near - far) * 0.5 * (1 - math.cos(2 * math.pi * t / 6)),
        6.0, 1 / 6, "from 3 m to 0.9 m and back, in 6 s (a cosine)")  # fmt: skip


def _lost_and_found(add: _Add, centre: np.ndarray, axes: np.ndarray, o: np.ndarray) -> None:
    """A sinusoid with one eye, then both, occluded; a target that leaves the head's range."""

    def occluder(t: float) -> tuple[bool, bool]:
        return (not 2.0 <= t < 2.3 and not 3.5 <= t < 3.8), not 3.5 <= t < 3.8

    add(
        "occlusion",
        _along(centre, axes, 0, 250.0, 0.5),
        6.0,
        0.5,
        "the 0.5 Hz sideways sinusoid; the left eye loses it for 0.3 s at 2 s, both at 3.5 s",
        visible=occluder,
        reappear_s=(2.3, 3.8),
    )
    # a target that swings about the head out past its 60 deg azimuth limit, and back
    pivot = o - axes[1] * 120.0
    reach = math.radians(85.0)

    def swing_out(t: float) -> np.ndarray:
        u = min(max((t - 0.5) / 2.0, 0.0), 1.0) if t < 3.0 else max(1.0 - (t - 3.0) / 2.0, 0.0)
        a = reach * 0.5 * (1.0 - math.cos(math.pi * u))
        return pivot + 1600.0 * (axes[0] * math.sin(a) + axes[2] * math.cos(a))

    back = 3.0 + 2.0 * math.acos(1.0 - 2.0 * math.radians(60.0) / reach) / math.pi
    add(
        "leave_range",
        swing_out,
        7.0,
        None,
        "1.6 m from the head, swung sideways to 85 deg (the eyes turn to 60) and back",
        reappear_s=(back,),
    )
