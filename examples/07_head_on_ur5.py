"""Mount the Rochester head on another arm: example-robot-data's UR5.

The head's URDF (urdf/rochester_head.urdf, rooted at `flange`) is appended to the UR5 at its
`tool0` frame with Pinocchio's appendModel; the head's aiming math works on any arm.
The head expects TR 259's FLANGE axes (X right, Y down, Z along the view), which are T6's
turned by Rx(-90) (§3.3). The UR's `tool0` is T6-like (Z out of the flange), so the head goes
on at tool0 . Rx(-90), the same origin the xacro macro takes as <origin rpy="-pi/2 0 0"/>.

Run: python examples/07_head_on_ur5.py
"""

import importlib.metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

from puma_head.description import urdf_string
from puma_head.head import aim_in_flange

#: FLANGE in a T6-like tool0: Rx(-90), TR 259's FLANGE_TOOL (0, 0, 0, -180, 0, -90).
FLANGE_ON_TOOL0 = pin.SE3(pin.utils.rotate("x", -np.pi / 2), np.zeros(3))


def ur5_urdf() -> Path:
    for f in importlib.metadata.files("example-robot-data") or []:
        if str(f).endswith("ur_description/urdf/ur5_robot.urdf"):
            return Path(str(f.locate()))
    raise FileNotFoundError("example-robot-data's ur5_robot.urdf is not installed")


def ur5_with_head() -> pin.Model:
    """example-robot-data's UR5 with the Rochester head on its tool0."""
    ur5 = pin.buildModelFromUrdf(str(ur5_urdf()))
    head = pin.buildModelFromXML(urdf_string(None))
    return pin.appendModel(ur5, head, ur5.getFrameId("tool0"), FLANGE_ON_TOOL0)


def main() -> None:
    ur5 = pin.buildModelFromUrdf(str(ur5_urdf()))
    head = pin.buildModelFromXML(urdf_string(None))
    tool0 = ur5.getFrameId("tool0")
    # FLANGE = tool0 . Rx(-90): the head sits on the UR5 as it sits on the Puma
    model = pin.appendModel(ur5, head, tool0, FLANGE_ON_TOOL0)
    data = model.createData()
    print(f"UR5 + Rochester head: {model.nq} joints: {list(model.names)[1:]}")
    q = pin.neutral(model)
    q[:6] = np.radians([0, -90, 90, -90, -90, 0])
    pin.framesForwardKinematics(model, data, q)
    for name in ("flange", "cam_left", "cam_right"):
        M = data.oMf[model.getFrameId(name)]
        print(
            f"{name:>9}: origin {np.round(M.translation * 1000, 2).tolist()} mm, "
            f"optic axis {np.round(M.rotation[:, 2], 4).tolist()}"
        )
    # aim the head at a point 1 m in front of the flange, and check both cameras centre it
    F = data.oMf[model.getFrameId("flange")]
    point = F.translation * 1000 + F.rotation @ np.array([50.0, -100.0, 1000.0])
    p_flange = F.rotation.T @ (point - F.translation * 1000)
    phi, th_l, th_r = aim_in_flange(p_flange)
    for name, v in (("altitude", phi), ("azimuth_left", th_l), ("azimuth_right", th_r)):
        q[model.joints[model.getJointId(name)].idx_q] = v
    pin.framesForwardKinematics(model, data, q)
    for eye in ("cam_left", "cam_right"):
        M = data.oMf[model.getFrameId(eye)]
        p_c = M.rotation.T @ (point / 1000 - M.translation)
        print(f"{eye}: the point is on the optic axis to {np.hypot(*p_c[:2]) * 1000:.2e} mm")


if __name__ == "__main__":
    main()
