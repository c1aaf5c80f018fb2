"""puma-head: the Rochester Robotics Lab's Puma arm and two-camera head (TR 259), in Pinocchio.

Lengths are in millimetres and angles in radians, except the VAL records :class:`Loc` and
:class:`JntAng` (mm and degrees). The URDF and the Pinocchio model are SI. See
``docs/conventions.md``.
"""

from .calibration import calibrate
from .camera import Camera
from .description import load, yourdfpy_model
from .drake import drake_plant
from .exceptions import PumaHeadError
from .model import Robot, base_from_val
from .records import (
    FLANGE_TOOL,
    NULLTOOL,
    JntAng,
    Loc,
    flange_from_loc,
    loc_from_matrix,
    matrix_from_loc,
)
from .rig import Rig
from .stereo import triangulate, triangulate_views


def __getattr__(name: str) -> str:
    """``__version__``, read from the package metadata on first use, not at import.

    importlib.metadata costs ~20 ms to import; ``import puma_head`` does not pay it.
    """
    if name != "__version__":
        raise AttributeError(f"module 'puma_head' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("puma-head")
    except PackageNotFoundError:  # a source tree that was never installed
        value = "0+unknown"
    globals()["__version__"] = value
    return value


__all__ = [
    "FLANGE_TOOL",
    "NULLTOOL",
    "Camera",
    "JntAng",
    "Loc",
    "PumaHeadError",
    "Rig",
    "Robot",
    "base_from_val",
    "calibrate",
    "drake_plant",
    "flange_from_loc",
    "load",
    "loc_from_matrix",
    "matrix_from_loc",
    "triangulate",
    "triangulate_views",
    "yourdfpy_model",
]
