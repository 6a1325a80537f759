"""`teleop record --profile ros2` files: every channel CDR with a ros2msg schema, read by an
independent ROS 2 decoder (mcap-ros2-support, what Foxglove's Python tools use; no ROS is
installed here), and `teleop replay`'s reader gets the traffic back unchanged."""

from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from common.codec import encode, encoding_of
from common.mcap_log import McapLogError, read_mcap
from common.mcap_ros2 import ros_topic
from common.messages import RobotState, TaskState
from services.robot_bridge.sim.sdh_hand import SDH
from teleop.traffic.record import Ros2Recording
from tests.teleop.view.test_topics import T0, frame, psi

N = len(SDH.joint_names)


def state(seq: int) -> RobotState:
    return RobotState(
        seq=seq,
        stamp_ns=T0,
        joint_names=list(SDH.joint_names),
        positions_rad=[0.01 * seq] * N,
        velocities_rad_s=[0.0] * N,
        efforts_nm=[0.5] * N,
        finger_names=list(SDH.fingers),
        stalled=[False] * len(SDH.fingers),
        task=TaskState(
            object_height_m=0.06,
            fingers_in_contact=1,
            lifted=False,
            wrist_position_m=[0.1, 0.0, 0.6],
            object_position_m=[0.0, 0.0, 0.46],
        ),
        commands_applied=seq,
        published_ns=T0,
    )


def write(path: Path, n: int = 20) -> list:
    sent = []
    rec = Ros2Recording(path, {"note": "test"}, raw=False)
    for s in range(n):
        for key, msg in (
            ("teleop/rig-a.1/emg", frame(s)),
            ("teleop/rig-a.1/subspace", psi(s)),
            ("teleop/rig-a.1/state", state(s)),
        ):
            rec.write(T0 + s * 10_000_000, key, encoding_of(type(msg)), encode(msg))
            sent.append((key, msg))
    rec.write(T0 + n * 10_000_000, "other/raw", "text/plain", b"hello")
    rec.close()
    return sent


def test_ros_topic_names_are_legal():
    assert ros_topic("teleop/rig-a.1/emg") == "/teleop/rig_a_1/emg"
    assert ros_topic("lab/0rig/state") == "/lab/_0rig/state"


def test_every_channel_is_ros2_and_decodes_with_an_independent_reader(tmp_path):
    path = tmp_path / "r.mcap"
    write(path)
    counts, decoded = {}, {}
    with path.open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, _, ros_msg in reader.iter_decoded_messages():
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            decoded[channel.topic] = (schema.name, ros_msg)
    assert counts["/rig_a_1/joint_states"] == counts["/rig_a_1/psi"] == 20
    assert counts["/rig_a_1/wrist_pose"] == counts["/rig_a_1/object_pose"] == 20
    assert counts["/teleop/rig_a_1/emg"] == counts["/rig_a_1/emg"] == 20
    name, js = decoded["/rig_a_1/joint_states"]
    assert name == "sensor_msgs/msg/JointState"
    assert list(js.name) == list(SDH.joint_names)
    assert list(js.position) == pytest.approx([0.19] * N)
    assert list(js.effort) == pytest.approx([0.5] * N)
    name, pose = decoded["/rig_a_1/wrist_pose"]
    assert name == "geometry_msgs/msg/PoseStamped" and pose.header.frame_id == "world"
    assert (pose.pose.position.x, pose.pose.position.z) == pytest.approx((0.1, 0.6))
    name, v = decoded["/rig_a_1/psi"]
    assert name == "geometry_msgs/msg/Vector3Stamped"
    assert (v.vector.x, v.vector.y, v.vector.z) == pytest.approx((0.1, 0.39, 0.3))
    name, emg = decoded["/rig_a_1/emg"]
    assert [d.size for d in emg.layout.dim] == [2, 8]
    assert list(emg.data[:8]) == [float(x) for x in frame(19).samples[0]]
    assert decoded["/teleop/rig_a_1/emg"][0] == "std_msgs/msg/UInt8MultiArray"


def test_replay_reads_the_traffic_back_unchanged(tmp_path):
    path = tmp_path / "r.mcap"
    sent = write(path)
    got = list(read_mcap(path))
    assert [(m.key, m.message) for m in got if m.message is not None] == sent
    (other,) = [m for m in got if m.message is None]
    assert (other.key, other.encoding, other.payload) == ("other/raw", "text/plain", b"hello")


def test_a_cut_ros2_file_reads_up_to_its_last_chunk_and_says_so(tmp_path):
    path = tmp_path / "r.mcap"
    write(path, n=400)  # 4 s of log time: 4 chunks (CHUNK_S), so half the file holds one
    whole = list(read_mcap(path))
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    notes = []
    part = list(read_mcap(path, notice=notes.append))
    assert len(notes) == 1 and "recovered" in notes[0] and "cut short" in notes[0], notes
    assert 0 < len(part) <= len(whole) and [m.payload for m in part] == [
        m.payload for m in whole[: len(part)]
    ]
    path.write_bytes(b"not an mcap file at all")
    with pytest.raises(McapLogError, match="not a readable MCAP file"):
        list(read_mcap(path))
