"""ROS 1 over zenoh-bridge-ros1: the bridge's key layout, ROS 1's MD5 sums (the well-known ones
of std_msgs and sensor_msgs, and Intera's from its message files), ROS 1 bytes both ways, and
bytes that are not a message refused with what is wrong."""

import numpy as np
import pytest

from services.robot_bridge.ros1 import wire


def test_keys_are_the_bridges():
    key = wire.data_key("/robot/joint_states", wire.JOINT_STATE)
    hex_type, md5, namespace, topic = key.split("/", 3)
    assert bytes.fromhex(hex_type).decode() == "sensor_msgs/JointState"
    assert (md5, namespace, topic) == (
        "3066dcd76a6cfaef579bd0f34173e9fd",
        "*",
        "robot/joint_states",
    )
    assert wire.data_key("/a/b/", wire.BOOL, "lab1").split("/", 2)[2] == "lab1/a/b"
    with pytest.raises(ValueError, match="one key chunk"):
        wire.data_key("/a", wire.BOOL, "x/y")


def test_md5_sums_are_ros_1s():
    assert wire.md5(wire.BOOL) == "8b94c1b53db61fb6aed406028ad6332a"
    assert wire.md5(wire.FLOAT64) == "fdb28210bfa9d7c91146260178d9a584"
    assert wire.md5(wire.JOINT_STATE) == "3066dcd76a6cfaef579bd0f34173e9fd"
    for msgtype in (wire.JOINT_COMMAND, wire.ENDPOINT_STATE, wire.ROBOT_STATE):
        assert len(wire.md5(msgtype)) == 32  # from Intera's vendored message files


def test_messages_round_trip_in_ros_1_bytes():
    cmd = wire.joint_command(["right_j0", "right_j1"], [0.1, -0.2], stamp_ns=1_500_000_000)
    data = wire.encode(cmd)
    # ROS 1 layout: header (seq, stamp sec, nsec, frame_id), then mode, then names
    assert data[:16] == bytes.fromhex("00000000010000000065cd1d00000000")
    back = wire.decode(data, wire.JOINT_COMMAND)
    assert back.mode == wire.POSITION_MODE and back.names == ["right_j0", "right_j1"]
    assert np.allclose(back.position, [0.1, -0.2]) and wire.stamp_ns_of(back) == 1_500_000_000
    state = wire.decode(wire.encode(wire.robot_state(enabled=False, stopped=True, estop_source=1)),
                        wire.ROBOT_STATE)  # fmt: skip
    assert state.stopped and not state.enabled and state.estop_button == 1


@pytest.mark.parametrize("data", [b"", b"\x01\x02", b"\xff" * 40])
def test_garbage_is_refused(data):
    with pytest.raises(ValueError, match="not a ROS 1 intera_core_msgs/JointCommand"):
        wire.decode(data, wire.JOINT_COMMAND)


def test_trailing_bytes_are_refused():
    data = wire.encode(wire.boolean(True)) + b"\x00"
    with pytest.raises(ValueError, match="not a ROS 1 std_msgs/Bool"):
        wire.decode(data, wire.BOOL)
