"""The robot in Drake: a finalized ``MultibodyPlant`` from the committed description.

Drake (``pip install drake``, or the ``[drake]`` extra) reads the URDF as every other tool does,
with two differences that this module settles once:

- **Strict parsing.** Drake's ``MultibodyPlant`` has no joint (Coulomb) friction, and its
  strict parser refuses a URDF joint that gives one, and a ROS ``mechanicalReduction`` other
  than 1. The Drake flavour of a description is the URDF with each ``<dynamics friction=...>``
  attribute and ``<mechanicalReduction>`` removed and everything else kept: the
  viscous damping (which Drake models), and the transmissions with ``drake:rotor_inertia`` and
  ``drake:gear_ratio``, from which Drake adds each motor's reflected inertia Jm G^2 to the
  mass matrix, as ``Robot.mass_matrix`` does (its
  armature). Coulomb friction stays ours: :meth:`~puma_head.model.Robot.friction`.
- **The weld.** The URDF's root link ``lab`` is free in Drake until welded to the world; LAB
  is the world here, as in puma_head and ``puma_head.sim``.

Drake's positions are the URDF's joints in Drake's order: :attr:`DrakeRobot.q_index` maps
ours (j1 ... j6, then altitude, azimuth_left, azimuth_right) onto them. Lengths in Drake are
SI (metres), as the URDF's.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import description
from .collision import model_name
from .description import ARM_JOINTS
from .exceptions import BadInput, MissingExtra
from .head import HEAD_JOINTS

__all__ = ["MODELS", "DrakeRobot", "drake_plant", "drake_urdf"]

#: The descriptions Drake can load: each committed URDF's stem.
MODELS = ("puma560_head", "puma761_head", "puma560", "puma761", "rochester_head")


def drake_urdf(model: str = "puma761_head") -> str:
    """The Drake flavour of a committed URDF (SI): the text without joint friction attributes.

    Args:
        model: ``"puma560_head"``, ``"puma761_head"``, ``"puma560"``, ``"puma761"`` or
            ``"rochester_head"`` (no units).
    """
    if model not in MODELS:
        raise BadInput(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    arm = None if model == "rochester_head" else model.removesuffix("_head")
    text = description.urdf_string(arm, model.endswith("_head"))
    text = re.sub(r'\s+friction="[^"]*"', "", text)
    # Drake takes the gear ratio from drake:gear_ratio and refuses ROS's other than 1
    return re.sub(r"\s*<mechanicalReduction>[^<]*</mechanicalReduction>", "", text)


@dataclass
class DrakeRobot:
    """A finalized Drake plant of the robot, in a diagram with its scene graph.

    Attributes:
        plant: the ``MultibodyPlant`` (SI), with ``lab`` welded to the world.
        scene_graph: its ``SceneGraph`` (collision geometry: contacts, distances).
        diagram: the built ``Diagram`` of the two.
        model: the plant's model instance of the robot.
        joints: our joint names, in our order (j1 ... j6, then the head's).
        q_index: (n,) Drake's position index of each of our joints, in our order.
    """

    plant: Any
    scene_graph: Any
    diagram: Any
    model: Any
    joints: tuple[str, ...]
    q_index: np.ndarray

    def to_drake(self, x: Any) -> np.ndarray:
        """Our configuration (n,) [rad] as Drake's position vector (n,) [rad]."""
        x = np.asarray(x, dtype=float)
        out = np.zeros(self.plant.num_positions())
        out[self.q_index] = x
        return out

    def from_drake(self, xd: Any) -> np.ndarray:
        """Drake's position (or velocity, or generalized force) vector (n,) in our order."""
        return np.asarray(xd, dtype=float)[self.q_index]

    def matrix_from_drake(self, M: Any) -> np.ndarray:
        """A Drake (n, n) joint-space matrix (e.g. the mass matrix [kg m^2]) in our order."""
        return np.asarray(M)[np.ix_(self.q_index, self.q_index)]

    def context(self, x: Any, v: Any = None) -> Any:
        """The plant's context at our configuration ``x`` (n,) [rad] and rates ``v`` [rad/s]."""
        ctx = self.plant.CreateDefaultContext()
        self.plant.SetPositions(ctx, self.to_drake(x))
        if v is not None:
            self.plant.SetVelocities(ctx, self.to_drake(v))
        return ctx


def drake_plant(model: str = "puma761_head", *, time_step: float = 0.0) -> DrakeRobot:
    """The robot as a finalized Drake ``MultibodyPlant``, parsed strictly, ``lab`` welded.

    Args:
        model: a committed URDF's stem (:func:`drake_urdf`).
        time_step: [s] 0 for a continuous plant (Drake's integrators), else a discrete one.

    Raises:
        MissingExtra: pydrake is not installed (``pip install drake``).
    """
    try:
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.systems.framework import DiagramBuilder
    except ImportError:
        raise MissingExtra("drake_plant", "pydrake", "drake") from None
    text = drake_urdf(model)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=float(time_step))
    parser = Parser(plant)
    parser.SetStrictParsing()
    (instance,) = parser.AddModelsFromString(text, "urdf")
    root = "flange" if model == "rochester_head" else "lab"
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(root, instance))
    plant.Finalize()
    diagram = builder.Build()
    arm = () if model == model_name(None) else tuple(ARM_JOINTS)
    joints = arm + (tuple(HEAD_JOINTS) if model.endswith("_head") else ())
    index = np.array([plant.GetJointByName(j, instance).position_start() for j in joints])
    return DrakeRobot(plant, scene_graph, diagram, instance, joints, index)
