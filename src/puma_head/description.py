"""Where the robot description lives, and its generation with xacro (no ROS).

The xacro sources and their YAML parameters are in the repository's ``urdf/`` folder; the
wheel carries a copy as ``puma_head/urdf``. Python reads the same YAML files as xacro, so each
constant has a single source.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import yaml

from ._checks import choice

__all__ = ["ARMS", "arm_config", "head_config", "urdf_dir", "urdf_string"]

#: The arm presets, each a ``urdf/config/<arm>.yaml``.
ARMS = ("puma560", "puma761")


@functools.cache
def urdf_dir() -> Path:
    """The folder holding the xacro sources and ``config/``: the wheel's copy, else the repo's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "urdf", here.parent.parent / "urdf"):
        if (candidate / "puma_head.urdf.xacro").is_file():
            return candidate
    raise FileNotFoundError(f"puma_head's urdf/ folder is missing (looked beside {here})")


@functools.cache
def _load_yaml(name: str) -> dict[str, Any]:
    with open(urdf_dir() / "config" / f"{name}.yaml", encoding="utf-8") as f:
        return dict(yaml.safe_load(f))


def arm_config(arm: str) -> dict[str, Any]:
    """The parsed ``urdf/config/<arm>.yaml`` (mm, degrees). Do not mutate it."""
    return _load_yaml(choice(arm, "arm", ARMS))


def head_config() -> dict[str, Any]:
    """The parsed ``urdf/config/rochester_head.yaml`` (mm, degrees). Do not mutate it."""
    return _load_yaml("rochester_head")


@functools.cache
def urdf_string(arm: str | None = "puma560") -> str:
    """The URDF (SI) of an arm preset with the head, or of the head alone for ``arm=None``.

    Runs xacro in-process on the package's own sources, once per preset and process.
    """
    import xacro

    if arm is None:
        doc = xacro.process_file(str(urdf_dir() / "rochester_head.urdf.xacro"))
    else:
        choice(arm, "arm", ARMS)
        doc = xacro.process_file(str(urdf_dir() / "puma_head.urdf.xacro"), mappings={"arm": arm})
    # xacro's banner names the source by its absolute path; keep generated files machine-free.
    return str(doc.toprettyxml(indent="  ")).replace(str(urdf_dir()) + "/", "urdf/")
