"""Gaze control, closed loop: the head holds a moving target in both eyes, with video's delay.

TR 259 §1 names what the head Jacobians are for: "at what rate to move the cameras to
compensate continuously for continuous head motion and vice-versa". :class:`GazeController`
closes that loop the way the Rochester head did (Brown 1990; Coombs & Brown 1993):

- **Vision at video rate, late.** Every tick (``rate_hz``) it is handed the target's pixels in
  both eyes as they were ``delay_frames`` ticks ago. It triangulates them with the head and
  arm as they were then (it keeps its own record of the state it commanded), or takes the one
  eye's ray where the other has lost the target.
- **Estimation.** A bank of Kalman filters on the target's LAB position (a steady one and
  constant-acceleration ones from a slow to a fast jerk), fed the triangulated points with
  their covariance (depth is far less certain than bearing), predicts across the delay. Each
  filter is weighted by how well it has lately predicted the frames at the controller's
  horizon: one tuning for every motion, which follows the motion at hand (docs/gaze.md, whose
  benchmark measures it against the best predictor for each motion, :func:`limit_px`).
- **Pursuit and vergence.** The head is steered at the aim (TR 259 §10) of the predicted
  point, both azimuths at once, so vergence follows depth. With ``predict=False`` it steers at
  the delayed measurement instead: the comparison.
- **Saccades.** When the target is further than ``saccade_px`` from either eye's centre, the
  head jumps at its velocity limits to where the target will be when the jump ends.
- **VOR.** At the servo rate (``servo_hz``), the arm's joint rates are fed forward through
  the head Jacobians (:func:`puma_head.gaze.gaze_rates`), so that a still target stays still
  while the arm moves; ``vor=False`` leaves it to vision.

The head obeys its joint and velocity limits from the description; a target the head cannot
reach is an event in the recording (``"limit"``), never a silent clip.

One concept a module: :mod:`~puma_head.control.tracker` (the filter bank),
:mod:`~puma_head.control.controller` (:class:`GazeController`),
:mod:`~puma_head.control.loop` (:func:`run` and its :class:`Recording`),
:mod:`~puma_head.control.scenarios` (the benchmark's motions),
:mod:`~puma_head.control.limit` (:func:`limit_px`, the benchmark's anchor),
:mod:`~puma_head.control.eyes` (both eyes' pixels and rays at one state, in floats),
:mod:`~puma_head.control.video` (:class:`Video`: frames dropped, delays that jitter) and
:mod:`~puma_head.control.servo` (:class:`HeadServo`: the head on its inertia).
"""

from __future__ import annotations

from .controller import Event, GazeController
from .limit import Limit, limit_px
from .loop import Recording, run
from .scenarios import MOVES, SCENARIOS, TARGETS, Scenario, scenarios, target
from .servo import HeadServo
from .tracker import KalmanModel, Tracker
from .video import Video

__all__ = [
    "MOVES",
    "SCENARIOS",
    "TARGETS",
    "Event",
    "GazeController",
    "HeadServo",
    "KalmanModel",
    "Limit",
    "Recording",
    "Scenario",
    "Tracker",
    "Video",
    "limit_px",
    "run",
    "scenarios",
    "target",
]
