"""MCAP files in the ROS 2 profile (``teleop record --profile ros2``): every channel carries CDR
messages with a ``ros2msg`` schema (the definitions of rosbags' offline Jazzy store), so
``ros2 bag info`` and ``ros2 bag play`` read the file. The traffic itself rides along as
``std_msgs/msg/UInt8MultiArray`` (its bytes as they came) on a ROS-legal topic made from the key,
with the key and zenoh encoding in the channel metadata: `teleop replay` publishes it again.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

from common.mcap_file import DERIVED, ZENOH_ENCODING, McapFile

PROFILE = "ros2"
RAW_TYPE = "std_msgs/msg/UInt8MultiArray"
ZENOH_KEY = "zenoh_key"  # channel metadata: the key of the traffic a raw channel carries


@lru_cache(maxsize=1)
def store():
    """The Jazzy message definitions (rosbags' built-in store)."""
    return get_typestore(Stores.ROS2_JAZZY)


def ros_topic(key: str) -> str:
    """A ROS 2 topic name for a zenoh key: ``/`` + the key, characters ROS names do not take
    written ``_``, a token that starts with a digit prefixed with ``_``."""
    tokens = [re.sub(r"[^A-Za-z0-9_]", "_", t) or "_" for t in key.strip("/").split("/")]
    return "/" + "/".join(f"_{t}" if t[0].isdigit() else t for t in tokens)


def raw_payload(cdr: bytes) -> bytes:
    """The traffic's bytes back out of a ``UInt8MultiArray`` message; ValueError if the bytes
    are not one."""
    try:
        return bytes(store().deserialize_cdr(cdr, RAW_TYPE).data)
    except Exception as exc:  # rosbags raises several kinds on truncated CDR
        raise ValueError(f"not a {RAW_TYPE} message: {exc}") from exc


@dataclass(frozen=True)
class Ros2Message:
    topic: str
    msgtype: str  # e.g. sensor_msgs/msg/JointState
    data: bytes  # CDR
    log_time_ns: int


class Ros2McapLog:
    """Writes :class:`Ros2Message` s and raw zenoh samples to an MCAP file, ROS 2 profile."""

    def __init__(self, path: str | Path, metadata: dict[str, str] | None = None) -> None:
        self._file = McapFile(path, PROFILE, metadata)
        self.path = self._file.path
        self._w = self._file.writer
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}  # by topic
        self._raw_channels: dict[str, int] = {}  # by zenoh key
        self._raw = store().types[RAW_TYPE]
        self._layout = store().types["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)

    def _schema(self, msgtype: str) -> int:
        if msgtype not in self._schemas:
            text, _ = store().generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = self._w.register_schema(msgtype, "ros2msg", text.encode())
        return self._schemas[msgtype]

    def _channel(self, topic: str, msgtype: str, metadata: dict[str, str]) -> int:
        if topic not in self._channels:
            sid = self._schema(msgtype)
            self._channels[topic] = self._w.register_channel(topic, "cdr", sid, metadata)
        return self._channels[topic]

    def _add(self, cid: int, log_time_ns: int, data: bytes) -> None:
        self._file.add(cid, log_time_ns, data, log_time_ns)

    def write_sample(self, key: str, encoding: str, payload: bytes, log_time_ns: int) -> None:
        cid = self._raw_channels.get(key)
        if cid is None:
            topic, n = ros_topic(key), 1
            while topic in self._channels:  # two keys that read the same as ROS names
                n += 1
                topic = f"{ros_topic(key)}_{n}"
            meta = {ZENOH_KEY: key, ZENOH_ENCODING: encoding}
            cid = self._raw_channels[key] = self._channel(topic, RAW_TYPE, meta)
        msg = self._raw(layout=self._layout, data=np.frombuffer(payload, np.uint8))
        self._add(cid, log_time_ns, bytes(store().serialize_cdr(msg, RAW_TYPE)))

    def write(self, m: Ros2Message, made_by: str) -> None:
        """A message made from the traffic, on a channel marked ``derived`` = ``made_by``."""
        self._add(self._channel(m.topic, m.msgtype, {DERIVED: made_by}), m.log_time_ns, m.data)

    def close(self) -> None:
        self._file.close()
