"""ROS 2's wire over zenoh: CDR against bytes derived by hand from the message definitions,
type hashes and keys against published constants, the attachment against zenoh's own
serialiser."""

import struct

import numpy as np
import pytest
from zenoh.ext import Int64, z_serialize

from services.robot_bridge.ros2 import wire

# rmw_zenoh's docs/design.md example; the Jazzy hash of sensor_msgs/msg/JointState
JOINT_STATE_HASH = "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"


def test_type_hash_and_data_keys():
    assert wire.type_hash(wire.JOINT_STATE) == JOINT_STATE_HASH
    assert wire.dds_type(wire.JOINT_STATE) == "sensor_msgs::msg::dds_::JointState_"
    assert wire.data_key("/joint_states", wire.JOINT_STATE) == (
        f"0/joint_states/sensor_msgs::msg::dds_::JointState_/{JOINT_STATE_HASH}"
    )
    key = wire.data_key("/arm/joint_trajectory_controller/joint_trajectory",
                        wire.JOINT_TRAJECTORY, domain=3)  # fmt: skip
    assert key.startswith("3/arm/joint_trajectory_controller/joint_trajectory/"
                          "trajectory_msgs::msg::dds_::JointTrajectory_/RIHS01_")  # fmt: skip
    # zenoh-bridge-ros2dds: the topic name is the key
    assert wire.data_key("/joint_states", wire.JOINT_STATE, mode="bridge") == "joint_states"


def test_liveliness_tokens():
    node = wire.NodeName("teleop_bridge", "a1b2c3", 0)
    assert node.token() == "@ros2_lv/0/a1b2c3/0/0/NN/%/%/teleop_bridge"
    pub = node.endpoint_token(5, "MP", "/joint_states", wire.JOINT_STATE)
    assert pub == (
        "@ros2_lv/0/a1b2c3/0/5/MP/%/%/teleop_bridge/%joint_states/"
        f"sensor_msgs::msg::dds_::JointState_/{JOINT_STATE_HASH}/::,10:,:,:,,"
    )
    fields = wire.parse_token(pub)
    assert fields["kind"] == "MP" and fields["topic"] == "/joint_states"
    assert wire.NodeName("n", "z", 1, namespace="/lab/arm").token().endswith("/NN/%/%lab%arm/n")
    assert wire.parse_token("teleop/rig0/state") is None


def test_attachment_matches_zenohs_serialiser():
    gid = bytes(range(16))
    ours = wire.attachment(7, 1_700_000_000_123_456_789, gid)
    theirs = z_serialize((Int64(7), Int64(1_700_000_000_123_456_789), gid)).to_bytes()
    assert ours == theirs and len(ours) == 33
    assert wire.parse_attachment(ours) == (7, 1_700_000_000_123_456_789, gid)
    with pytest.raises(ValueError):
        wire.parse_attachment(ours[:-1])


def _string(s: str, offset: int) -> tuple[bytes, int]:
    raw = s.encode() + b"\0"
    return struct.pack("<I", len(raw)) + raw, offset + 4 + len(raw)


def _align(offset: int, n: int) -> bytes:
    return b"\0" * ((-offset) % n)


def golden_joint_state(names, position, stamp_s, stamp_ns) -> bytes:
    """sensor_msgs/JointState as CDR, from its definition: Header(stamp: int32 sec, uint32
    nanosec; string frame_id), string[] name, float64[] position, velocity, effort."""
    out, off = bytearray(struct.pack("<iI", stamp_s, stamp_ns)), 8
    raw, off = _string("", off)
    out += raw
    out += _align(off, 4)
    off += (-off) % 4
    out += struct.pack("<I", len(names))
    off += 4
    for n in names:
        out += _align(off, 4)
        off += (-off) % 4
        raw, off = _string(n, off)
        out += raw
    for values in (position, [], []):
        out += _align(off, 4)
        off += (-off) % 4
        out += struct.pack("<I", len(values))
        off += 4
        if values:
            out += _align(off, 8)
            off += (-off) % 8
            out += struct.pack(f"<{len(values)}d", *values)
            off += 8 * len(values)
    return b"\x00\x01\x00\x00" + bytes(out)


def test_joint_state_cdr_matches_the_definition():
    msg = wire.joint_state(["a", "knuckle"], [1.0, -0.5], stamp_ns=1_000_000_002)
    ours = wire.encode(msg)
    assert ours == golden_joint_state(["a", "knuckle"], [1.0, -0.5], 1, 2)
    back = wire.decode(ours, wire.JOINT_STATE)
    assert list(back.name) == ["a", "knuckle"] and np.allclose(back.position, [1.0, -0.5])
    assert wire.stamp_ns_of(back) == 1_000_000_002


def test_trajectory_and_pose_round_trip():
    traj = wire.joint_trajectory(["j1", "j2"], [0.1, 0.2], 0.15, stamp_ns=5)
    back = wire.decode(wire.encode(traj), wire.JOINT_TRAJECTORY)
    point = back.points[0]
    assert list(back.joint_names) == ["j1", "j2"] and np.allclose(point.positions, [0.1, 0.2])
    assert (point.time_from_start.sec, point.time_from_start.nanosec) == (0, 150_000_000)
    pose = wire.pose_stamped([0.5, 0.0, 0.3], None, frame_id="base_link", stamp_ns=5)
    back = wire.decode(wire.encode(pose), wire.POSE_STAMPED)
    assert back.header.frame_id == "base_link" and back.pose.orientation.w == 1.0


def test_foreign_bytes_are_a_clear_error():
    with pytest.raises(ValueError, match="not a CDR"):
        wire.decode(b"\x00\x01\x00\x00\x05", wire.JOINT_STATE)
