"""What `teleop record --profile ros2` makes of a rig's messages: standard ROS 2 messages (CDR),
so ``ros2 bag play`` publishes them to RViz, PlotJuggler or a ROS 2 node. Topics (``R`` the rig,
ROS-legal):

* ``/R/joint_states`` (``sensor_msgs/JointState``, rad, rad/s, N m) from the robot state;
* ``/R/joint_command`` (``sensor_msgs/JointState``, rad) from each hand command;
* ``/R/wrist_pose``, ``/R/object_pose`` (``geometry_msgs/PoseStamped``, m, frame ``world``) from
  the task state, ``/R/arm_target`` from a command's arm pose, ``/R/tracker`` from the tracker;
* ``/R/psi`` (``geometry_msgs/Vector3Stamped``: x alpha, y sigma, z epsilon);
* ``/R/emg`` (``std_msgs/Float32MultiArray``, samples x channels of each frame).

Stamps are the time each message was received (ns), as in the rest of the file.
"""

from __future__ import annotations

import numpy as np

from common.keys import split_key
from common.mcap_ros2 import Ros2Message, ros_topic
from common.messages import EmgFrame, HandCommand, Message, RobotState, SubspacePoint, TrackerPose
from services.robot_bridge.ros2.wire import (
    JOINT_STATE,
    POSE_STAMPED,
    encode,
    header,
    joint_state,
    pose_stamped,
    store,
)

VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"
FLOAT32_ARRAY = "std_msgs/msg/Float32MultiArray"
WORLD = "world"


def _msg(topic: str, msgtype: str, msg, t_ns: int) -> Ros2Message:
    return Ros2Message(topic, msgtype, encode(msg), t_ns)


def _pose(topic: str, position_m, xyzw, t_ns: int) -> Ros2Message:
    msg = pose_stamped(list(position_m), xyzw and list(xyzw), frame_id=WORLD, stamp_ns=t_ns)
    return _msg(topic, POSE_STAMPED, msg, t_ns)


def ros2_messages(key: str, msg: Message, t_ns: int) -> list[Ros2Message]:
    """The ROS 2 messages made from one of ours received at ``t_ns`` on ``key``."""
    where = split_key(key)
    if where is None:
        return []
    root = ros_topic(where[0])
    types = store().types
    if isinstance(msg, RobotState):
        js = joint_state(
            msg.joint_names,
            msg.positions_rad,
            msg.velocities_rad_s,
            msg.efforts_nm,
            stamp_ns=t_ns,
        )
        out = [_msg(f"{root}/joint_states", JOINT_STATE, js, t_ns)]
        task = msg.task
        if task is not None and task.wrist_position_m is not None:
            out.append(_pose(f"{root}/wrist_pose", task.wrist_position_m, None, t_ns))
        if task is not None and task.object_position_m is not None:
            out.append(_pose(f"{root}/object_pose", task.object_position_m, None, t_ns))
        return out
    if isinstance(msg, HandCommand):
        js = joint_state(msg.joint_names, msg.positions_rad, stamp_ns=t_ns)
        out = [_msg(f"{root}/joint_command", JOINT_STATE, js, t_ns)]
        if msg.arm_position_m is not None:
            out.append(
                _pose(f"{root}/arm_target", msg.arm_position_m, msg.arm_orientation_xyzw, t_ns)
            )
        return out
    if isinstance(msg, TrackerPose):
        return [_pose(f"{root}/tracker", msg.position_m, msg.orientation_xyzw, t_ns)]
    if isinstance(msg, SubspacePoint):
        alpha, sigma, epsilon = msg.psi
        v = types[VECTOR3_STAMPED](
            header=header(t_ns),
            vector=types["geometry_msgs/msg/Vector3"](x=alpha, y=sigma, z=epsilon),
        )
        return [_msg(f"{root}/psi", VECTOR3_STAMPED, v, t_ns)]
    if isinstance(msg, EmgFrame):
        dim = types["std_msgs/msg/MultiArrayDimension"]
        n, c = len(msg.samples), msg.channels
        layout = types["std_msgs/msg/MultiArrayLayout"](
            dim=[
                dim(label="samples", size=n, stride=n * c),
                dim(label="channels", size=c, stride=c),
            ],
            data_offset=0,
        )
        data = np.asarray(msg.samples, np.float32).ravel()
        return [
            _msg(f"{root}/emg", FLOAT32_ARRAY, types[FLOAT32_ARRAY](layout=layout, data=data), t_ns)
        ]
    return []
