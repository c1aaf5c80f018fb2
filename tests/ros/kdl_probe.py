"""Forward kinematics with KDL (PyKDL), from a URDF parsed here as kdl_parser parses it.

Run with Debian's Python (PyKDL) by tests/test_ros.py. robot_state_publisher computes with
KDL; this builds the same KDL tree without ROS. Reads {"urdf": path, "root": "lab", "frames":
[...], "states": [{joint: rad}, ...]} on stdin; prints per state {frame: 4x4 row-major} [m].
"""

import json
import sys
import xml.etree.ElementTree as ET

import PyKDL as kdl


def origin(e):
    o = e.find("origin")
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    return kdl.Frame(kdl.Rotation.RPY(*rpy), kdl.Vector(*xyz))


def tree(urdf, root):
    t = kdl.Tree(root)
    joints = {j.find("child").get("link"): j for j in urdf.findall("joint")}
    todo = [root]
    while todo:
        parent = todo.pop()
        for child, j in joints.items():
            if j.find("parent").get("link") != parent:
                continue
            F = origin(j)
            if j.get("type") in ("revolute", "continuous"):
                axis = kdl.Vector(*[float(v) for v in j.find("axis").get("xyz").split()])
                joint = kdl.Joint(j.get("name"), F.p, F.M * axis, kdl.Joint.RotAxis)
            else:
                joint = kdl.Joint(j.get("name"), kdl.Joint.Fixed)
            t.addSegment(kdl.Segment(child, joint, F), parent)
            todo.append(child)
    return t


def main():
    req = json.load(sys.stdin)
    t = tree(ET.parse(req["urdf"]).getroot(), req["root"])
    out = []
    for state in req["states"]:
        frames = {}
        for f in req["frames"]:
            chain = t.getChain(req["root"], f)
            q = kdl.JntArray(chain.getNrOfJoints())
            k = 0
            for i in range(chain.getNrOfSegments()):
                jnt = chain.getSegment(i).getJoint()
                if jnt.getType() != kdl.Joint.Fixed:
                    q[k] = state[jnt.getName()]
                    k += 1
            F = kdl.Frame()
            kdl.ChainFkSolverPos_recursive(chain).JntToCart(q, F)
            frames[f] = [[F.M[r, c] for c in range(3)] + [F.p[r]] for r in range(3)]
        out.append(frames)
    print("RESULT" + json.dumps(out))


if __name__ == "__main__":
    main()
