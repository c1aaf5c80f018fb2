"""The Puma 560's published dynamics (Armstrong, Khatib & Burdick 1986, as Corke tabulates them
in roboticstoolbox's ``models.DH.Puma560``), carried into our URDF link frames.

``urdf/config/<arm>.yaml`` holds the result; ``tests/test_dynamics.py`` derives it again from
roboticstoolbox and compares, so every number there is traced to its source.
"""

from __future__ import annotations

import numpy as np

#: q_rtb = q + OFFSET (every joint sign +1): the map found in tests/test_ik.py.
OFFSET = np.radians([180.0, 180.0, 180.0, 0.0, 0.0, 180.0])
#: Link 1's published mass is 0 (joint torques cannot identify it). Ours: 13 kg on the J1 axis,
#: 120 mm below the shoulder, with the published 0.35 kg m^2 about J1 and 0.2 kg m^2 across
#: it (neither loads a joint: link 1 is the first link and its centre of mass is on J1).
LINK1 = {"mass": 13.0, "com": np.array([0.0, 0.0, -0.12]), "inertia": np.diag([0.2, 0.2, 0.35])}
#: Link 3's published moments (0.066, 0.086, 0.0125) break the triangle inequality
#: (0.066 + 0.0125 < 0.086), which MuJoCo and every physical body refuse; the least change that
#: mends it raises the moment about the forearm axis (DH z3) to 0.020 kg m^2.
LINK3_IZZ = 0.020


def scale_761(g761: dict[str, float], g560: dict[str, float]) -> list[float]:
    """Per-link length ratios of the 761 to the 560: link 2 by a2, link 4 by d4, else 1.

    ASSUMPTION (no 761 set is published): a link's mass scales with its length (same
    cross-section), its centre of mass keeps its place along the link (offsets from the DH
    frame scale by the ratio), and its inertia scales with mass x length^2. Motors and gears
    are the 560's.
    """
    return [1.0, g761["a2"] / g560["a2"], 1.0, g761["d4"] / g560["d4"], 1.0, 1.0]


def rtb_puma(geometry: dict[str, float], scale: list[float] | None = None):
    """roboticstoolbox's Puma560 with our link lengths [mm] and, optionally, scaled links."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    p = rtb.models.DH.Puma560()
    p.links[1].a = geometry["a2"] / 1000
    p.links[2].d, p.links[2].a = geometry["d3"] / 1000, geometry["a3"] / 1000
    p.links[3].d = geometry["d4"] / 1000
    p.base = SE3(0, 0, -p.links[0].d)
    p.tool = SE3(0, 0, geometry["flange"] / 1000)
    for i, L in enumerate(p.links):
        k = 1.0 if scale is None else scale[i]
        if i == 0:
            continue  # link 1's inertia about J1 is all that enters; set from LINK1 below
        inertia = np.array(L.I, dtype=float)
        if i == 2:
            inertia[2, 2] = LINK3_IZZ
        L.m, L.r, L.I = L.m * k, np.asarray(L.r) * k, inertia * k**3
    return p


def link_frames_in_ours(robot, p) -> list[np.ndarray]:
    """X_i = T_lab_ours_i^-1 T_lab_dh_i: each DH frame in our link frame (constant) [m]."""
    q = np.zeros(6)
    T = p.base.A.copy()
    out = []
    for i, L in enumerate(p.links):
        T = T @ L.A(q[i] + OFFSET[i]).A
        ours = robot.placement(f"link{i + 1}", q)
        ours[:3, 3] /= 1000
        out.append(np.linalg.inv(ours) @ T)
    return out


def derive(robot, scale: list[float] | None = None) -> dict[str, dict]:
    """Each link's mass [kg], centre of mass [mm] and inertia about it [kg m^2], in our frames."""
    p = rtb_puma(robot.geometry, scale)
    X = link_frames_in_ours(robot, p)
    links = {}
    for i, L in enumerate(p.links):
        R, t = X[i][:3, :3], X[i][:3, 3]
        if i == 0:
            m, com, inertia = LINK1["mass"], LINK1["com"], LINK1["inertia"]
        else:
            m, com, inertia = float(L.m), R @ np.asarray(L.r) + t, R @ np.asarray(L.I) @ R.T
        links[f"link{i + 1}"] = {"mass": m, "com": com * 1000, "inertia": inertia}
    return links
