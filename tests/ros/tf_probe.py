"""Publish JointStates to robot_state_publisher and read back every frame's TF (ROS 1).

Run with Debian's Python (rospy, tf2_ros), by tests/test_ros.py, with ROS_MASTER_URI set. Reads
{"names": [joint names], "states": [[rad, ...], ...], "frames": [...], "root": "lab"} on
stdin; prints one JSON list: per state, {frame: [x, y, z, qx, qy, qz, qw]} in metres.
"""

import json
import sys
import time

import rospy
import tf2_ros
from sensor_msgs.msg import JointState


def main() -> None:
    req = json.load(sys.stdin)
    rospy.init_node("puma_head_tf_probe", anonymous=True, disable_signals=True)
    buf = tf2_ros.Buffer(rospy.Duration(60))
    tf2_ros.TransformListener(buf)
    pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
    deadline = time.monotonic() + 30
    while pub.get_num_connections() == 0:  # robot_state_publisher has subscribed
        if time.monotonic() > deadline:
            sys.exit("robot_state_publisher never subscribed to /joint_states")
        time.sleep(0.05)
    t0 = rospy.Time.now()
    out = []
    for k, x in enumerate(req["states"]):
        msg = JointState()
        msg.header.stamp = t0 + rospy.Duration(k + 1)  # a second apart: none is skipped
        msg.name, msg.position = req["names"], x
        for _ in range(400):
            pub.publish(msg)
            stamp = msg.header.stamp
            if all(
                buf.can_transform(req["root"], f, stamp, rospy.Duration(0.05))
                for f in req["frames"]
            ):
                break
        else:
            sys.exit(f"no TF at state {k}")
        frames = {}
        for f in req["frames"]:
            t = buf.lookup_transform(req["root"], f, msg.header.stamp).transform
            frames[f] = [
                t.translation.x,
                t.translation.y,
                t.translation.z,
                t.rotation.x,
                t.rotation.y,
                t.rotation.z,
                t.rotation.w,
            ]
        out.append(frames)
    print("RESULT" + json.dumps(out))


if __name__ == "__main__":
    main()
