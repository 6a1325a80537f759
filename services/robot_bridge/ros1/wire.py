"""ROS 1's wire format as zenoh-bridge-ros1 (zenoh-plugin-ros1) carries it, with no ROS
installed: the key of a bridged topic and ROS 1 serialised payloads, with the messages' MD5
sums, from ``rosbags`` (its Noetic definitions, plus Intera's vendored in ``intera_core_msgs/``).
Pure: strings and bytes, no zenoh.

* key: ``<hex of the ROS 1 type name>/<md5>/<bridge namespace>/<topic without leading />``,
  e.g. ``73656e736f725f6d7367732f4a6f696e745374617465/3066dcd7.../*/robot/joint_states``; the
  bridge's namespace is ``*`` unless it was started with ``BRIDGE_NAMESPACE``.
* payload: the message's ROS 1 serialisation (TCPROS without the 4-byte length).
"""

from __future__ import annotations

from functools import cache, lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

INTERA_MSGS = Path(__file__).with_name("intera_core_msgs")
JOINT_STATE = "sensor_msgs/msg/JointState"
BOOL = "std_msgs/msg/Bool"
FLOAT64 = "std_msgs/msg/Float64"
JOINT_COMMAND = "intera_core_msgs/msg/JointCommand"
ENDPOINT_STATE = "intera_core_msgs/msg/EndpointState"
ROBOT_STATE = "intera_core_msgs/msg/RobotAssemblyState"
POSITION_MODE = 1  # JointCommand.POSITION_MODE
DEFAULT_BRIDGE_NAMESPACE = "*"


@lru_cache(maxsize=1)
def store():
    """ROS 1 Noetic's definitions and Intera's."""
    ts = get_typestore(Stores.ROS1_NOETIC)
    types: dict = {}
    for msg in sorted(INTERA_MSGS.glob("*.msg")):
        types.update(get_types_from_msg(msg.read_text(), f"intera_core_msgs/msg/{msg.stem}"))
    ts.register(types)
    return ts


def ros1_name(msgtype: str) -> str:
    """``sensor_msgs/msg/JointState`` -> ``sensor_msgs/JointState`` (ROS 1's type name)."""
    package, _, name = msgtype.split("/")
    return f"{package}/{name}"


@cache
def md5(msgtype: str) -> str:
    """The MD5 sum ROS 1 gives the type (what a topic's publishers and subscribers agree on)."""
    return store().generate_msgdef(msgtype, ros_version=1)[1]


def data_key(topic: str, msgtype: str, bridge_namespace: str = DEFAULT_BRIDGE_NAMESPACE) -> str:
    """The zenoh key zenoh-bridge-ros1 carries ``topic`` on."""
    if not bridge_namespace or "/" in bridge_namespace:
        raise ValueError(f"a bridge namespace is one key chunk, not {bridge_namespace!r}")
    name = ros1_name(msgtype).encode().hex()
    return f"{name}/{md5(msgtype)}/{bridge_namespace}/{topic.strip('/')}"


def encode(msg: Any) -> bytes:
    """A rosbags message -> its ROS 1 serialisation."""
    return bytes(store().serialize_ros1(msg, msg.__msgtype__))


def decode(data: bytes, msgtype: str) -> Any:
    """ROS 1 bytes -> a rosbags message; ValueError (with what is wrong) if they are not one."""
    try:
        return store().deserialize_ros1(data, msgtype)
    except Exception as exc:  # rosbags raises several types on short, long or foreign bytes
        raise ValueError(f"not a ROS 1 {ros1_name(msgtype)}: {exc}") from exc


def _types():
    return store().types


def header(stamp_ns: int, frame_id: str = "", seq: int = 0):
    time = _types()["builtin_interfaces/msg/Time"](
        sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
    )
    return _types()["std_msgs/msg/Header"](seq=seq, stamp=time, frame_id=frame_id)


def stamp_ns_of(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def joint_command(names: list[str], positions_rad: list[float], *, stamp_ns: int):
    """``intera_core_msgs/JointCommand`` in position mode (radians)."""
    empty = np.zeros(0)
    return _types()[JOINT_COMMAND](
        header=header(stamp_ns),
        mode=POSITION_MODE,
        names=list(names),
        position=np.asarray(positions_rad, float),
        velocity=empty,
        acceleration=empty,
        effort=empty,
    )


def joint_state(
    names: list[str],
    positions_rad: list[float],
    velocities_rad_s: list[float],
    efforts_nm: list[float],
    *,
    stamp_ns: int,
):
    """``sensor_msgs/JointState`` (radians, rad/s, N m)."""
    return _types()[JOINT_STATE](
        header=header(stamp_ns),
        name=list(names),
        position=np.asarray(positions_rad, float),
        velocity=np.asarray(velocities_rad_s, float),
        effort=np.asarray(efforts_nm, float),
    )


def endpoint_state(position_m: list[float], orientation_xyzw: list[float], *, stamp_ns: int):
    """``intera_core_msgs/EndpointState``: the pose (m, quaternion) of the arm's endpoint in its
    base frame; twist and wrench zero."""
    t = _types()
    x, y, z, w = orientation_xyzw
    vec = t["geometry_msgs/msg/Vector3"]
    return t[ENDPOINT_STATE](
        header=header(stamp_ns, "base"),
        pose=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](
                x=position_m[0], y=position_m[1], z=position_m[2]
            ),
            orientation=t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
        ),
        twist=t["geometry_msgs/msg/Twist"](linear=vec(x=0, y=0, z=0), angular=vec(x=0, y=0, z=0)),
        wrench=t["geometry_msgs/msg/Wrench"](force=vec(x=0, y=0, z=0), torque=vec(x=0, y=0, z=0)),
        valid=True,
    )


def robot_state(*, enabled: bool, stopped: bool, error: bool = False, estop_source: int = 0):
    """``intera_core_msgs/RobotAssemblyState`` (``estop_source``: 0 none, 1 the user's button,
    2 unknown, 3 a joint fault, 4 the motor controller)."""
    return _types()[ROBOT_STATE](
        homed=True,
        ready=enabled and not stopped and not error,
        enabled=enabled,
        stopped=stopped,
        error=error,
        lowVoltage=False,
        estop_button=1 if stopped and estop_source == 1 else 0,
        estop_source=estop_source if stopped else 0,
    )


def boolean(value: bool):
    return _types()[BOOL](data=value)


def float64(value: float):
    return _types()[FLOAT64](data=float(value))
