"""ROS 2's wire format over zenoh, with no ROS installed: the key expressions, liveliness tokens
and per-message attachment of ``rmw_zenoh`` (the ROS 2 middleware on zenoh), the plain keys of
``zenoh-bridge-ros2dds``, and CDR payloads with type hashes from ``rosbags`` (its offline Jazzy
message definitions). Pure: strings and bytes, no zenoh. Facts in docs/architecture.md.

* data key, rmw_zenoh: ``<domain>/<topic without leading />/<dds type>/<type hash>``, e.g.
  ``0/joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_a13e...``; bridge: ``<topic>``.
* liveliness: ``@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<NN|MP|MS>/<enclave>/<namespace>/
  <node>[/<topic>/<type>/<hash>/<qos>]``, ``/`` inside a name written ``%``, ``%`` for empty.
* attachment of every put: sequence number (int64 LE), source timestamp (ns, int64 LE), the
  publisher's 16-byte GID with its length (zenoh's serialiser: one byte, 16).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Literal

import numpy as np
from rosbags.typesys import Stores, get_typestore

Mode = Literal["rmw_zenoh", "bridge"]
ADMIN_SPACE = "@ros2_lv"
DEFAULT_QOS = "::,10:,:,:,,"  # reliable, volatile, keep last 10 (rmw_zenoh's encoding)
JOINT_STATE = "sensor_msgs/msg/JointState"
JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
GID_BYTES = 16


@lru_cache(maxsize=1)
def store():
    """The Jazzy message definitions (rosbags' built-in store)."""
    return get_typestore(Stores.ROS2_JAZZY)


def dds_type(msgtype: str) -> str:
    """``sensor_msgs/msg/JointState`` -> ``sensor_msgs::msg::dds_::JointState_``."""
    package, kind, name = msgtype.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def type_hash(msgtype: str) -> str:
    """The RIHS01 type hash ROS 2 (Jazzy on) puts in keys, e.g. ``RIHS01_a13e...``."""
    return store().hash_rihs01(msgtype)


def mangle(name: str) -> str:
    """A name inside one key chunk: ``/`` becomes ``%``; empty becomes ``%``."""
    return name.replace("/", "%") or "%"


def strip_slashes(topic: str) -> str:
    return topic.strip("/")


def data_key(topic: str, msgtype: str, *, domain: int = 0, mode: Mode = "rmw_zenoh") -> str:
    if mode == "bridge":
        return strip_slashes(topic)
    return f"{domain}/{strip_slashes(topic)}/{dds_type(msgtype)}/{type_hash(msgtype)}"


@dataclass(frozen=True)
class NodeName:
    """A ROS 2 node as rmw_zenoh names it: its session's zid and its id in that session."""

    name: str
    zid: str
    node_id: int
    namespace: str = "/"
    domain: int = 0

    def _head(self, entity_id: int, kind: str) -> str:
        ns = "%" if self.namespace in ("", "/") else mangle(self.namespace)
        return (f"{ADMIN_SPACE}/{self.domain}/{self.zid}/{self.node_id}/{entity_id}/{kind}/%/"
                f"{ns}/{mangle(self.name)}")  # fmt: skip

    def token(self) -> str:
        """The node's own liveliness token (entity NN)."""
        return self._head(self.node_id, "NN")

    def endpoint_token(
        self, entity_id: int, kind: Literal["MP", "MS"], topic: str, msgtype: str,
        qos: str = DEFAULT_QOS,
    ) -> str:  # fmt: skip
        """A publisher's (MP) or subscription's (MS) token."""
        return (f"{self._head(entity_id, kind)}/{mangle(topic)}/{mangle(dds_type(msgtype))}/"
                f"{type_hash(msgtype)}/{qos}")  # fmt: skip


def parse_token(key: str) -> dict[str, str] | None:
    """The fields of an rmw_zenoh liveliness token (None if the key is not one)."""
    parts = key.split("/")
    if len(parts) < 9 or parts[0] != ADMIN_SPACE:
        return None
    fields = dict(zip(("domain", "zid", "node_id", "entity_id", "kind", "enclave",
                       "namespace", "node"), parts[1:9], strict=False))  # fmt: skip
    if len(parts) >= 13:
        fields.update(topic=parts[9].replace("%", "/"), type=parts[10], hash=parts[11],
                      qos=parts[12])  # fmt: skip
    return fields


_ATTACHMENT = struct.Struct("<qqB16s")


def attachment(seq: int, stamp_ns: int, gid: bytes) -> bytes:
    """What rmw_zenoh attaches to each put (33 bytes)."""
    if len(gid) != GID_BYTES:
        raise ValueError(f"a GID has {GID_BYTES} bytes, not {len(gid)}")
    return _ATTACHMENT.pack(seq, stamp_ns, GID_BYTES, gid)


def parse_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence number, source timestamp ns, GID); ValueError if it is not one."""
    if len(data) != _ATTACHMENT.size:
        raise ValueError(f"an rmw_zenoh attachment has {_ATTACHMENT.size} bytes, not {len(data)}")
    seq, stamp, n, gid = _ATTACHMENT.unpack(data)
    if n != GID_BYTES:
        raise ValueError(f"attachment GID length {n}, not {GID_BYTES}")
    return seq, stamp, gid


# -- messages -------------------------------------------------------------------------------


def encode(msg: Any) -> bytes:
    """A rosbags message -> CDR bytes (little endian, with the 4-byte encapsulation header)."""
    return bytes(store().serialize_cdr(msg, msg.__msgtype__))


def decode(data: bytes, msgtype: str) -> Any:
    """CDR bytes -> a rosbags message; ValueError (with what is wrong) if they are not one."""
    try:
        return store().deserialize_cdr(data, msgtype)
    except Exception as exc:  # rosbags raises several types on truncated or foreign bytes
        raise ValueError(f"not a CDR {msgtype}: {exc}") from exc


def _types():
    return store().types


def stamp(stamp_ns: int):
    return _types()["builtin_interfaces/msg/Time"](
        sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
    )


def header(stamp_ns: int, frame_id: str = ""):
    return _types()["std_msgs/msg/Header"](stamp=stamp(stamp_ns), frame_id=frame_id)


def joint_state(
    names: list[str],
    positions_rad: list[float],
    velocities_rad_s: list[float] | None = None,
    efforts_nm: list[float] | None = None,
    *,
    stamp_ns: int,
    frame_id: str = "",
):
    """``sensor_msgs/JointState`` (radians, rad/s, N m)."""
    empty = np.zeros(0)
    return _types()[JOINT_STATE](
        header=header(stamp_ns, frame_id),
        name=list(names),
        position=np.asarray(positions_rad, float),
        velocity=empty if velocities_rad_s is None else np.asarray(velocities_rad_s, float),
        effort=empty if efforts_nm is None else np.asarray(efforts_nm, float),
    )


def joint_trajectory(
    names: list[str], positions_rad: list[float], time_from_start_s: float, *, stamp_ns: int
):
    """A one-point ``trajectory_msgs/JointTrajectory``: reach ``positions_rad`` in
    ``time_from_start_s`` (what a ros2_control joint trajectory controller takes)."""
    t = _types()
    ns = round(time_from_start_s * 1e9)
    point = t["trajectory_msgs/msg/JointTrajectoryPoint"](
        positions=np.asarray(positions_rad, float),
        velocities=np.zeros(0),
        accelerations=np.zeros(0),
        effort=np.zeros(0),
        time_from_start=t["builtin_interfaces/msg/Duration"](
            sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
        ),
    )
    return t[JOINT_TRAJECTORY](header=header(stamp_ns), joint_names=list(names), points=[point])


def pose_stamped(
    position_m: list[float], orientation_xyzw: list[float] | None, *, frame_id: str, stamp_ns: int
):
    """``geometry_msgs/PoseStamped`` (m; identity orientation when none is given)."""
    t = _types()
    x, y, z, w = orientation_xyzw or (0.0, 0.0, 0.0, 1.0)
    pose = t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](x=position_m[0], y=position_m[1], z=position_m[2]),
        orientation=t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
    )
    return t[POSE_STAMPED](header=header(stamp_ns, frame_id), pose=pose)


def stamp_ns_of(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
