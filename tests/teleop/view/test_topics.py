"""What the viewer makes of a rig's messages, alone (no zenoh, no server): Foxglove schemas, one
series per EMG channel, forward kinematics of the hand, and the MCAP channels `teleop record`
writes beside the traffic, which a replay leaves out."""

import json

import jsonschema
import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory
from mcap.reader import make_reader

from common.keys import split_key
from common.mcap_log import McapLog, read_mcap
from common.messages import EmgFrame, HandCommand, RobotState, SubspacePoint, TaskState
from services.robot_bridge.sim.sdh_hand import SDH
from teleop.traffic.record import write_view
from teleop.view.hand import PosedHand
from teleop.view.topics import TrafficView

T0 = 1_700_000_000_000_000_000
N = len(SDH.joint_names)


def frame(seq: int) -> EmgFrame:
    rows = [[seq % 100 - 50 + c for c in range(8)] for _ in range(2)]
    return EmgFrame(
        seq=seq, stamp_ns=T0, rate_hz=200, channels=8, samples=rows, published_ns=T0 + seq
    )


def psi(seq: int, mode: str = "normal") -> SubspacePoint:
    return SubspacePoint(
        seq=seq,
        psi=[0.1, 0.2 + seq / 100, 0.3],
        mode=mode,
        gesture="rest",
        method="hybrid",
        source_seq=seq,
        source_stamp_ns=T0,
        published_ns=T0 + seq + 2_000_000,
    )


def state(seq: int, flex_rad: float) -> RobotState:
    return RobotState(
        seq=seq,
        stamp_ns=T0,
        joint_names=list(SDH.joint_names),
        positions_rad=[0.0] + [flex_rad] * (N - 1),
        velocities_rad_s=[0.0] * N,
        efforts_nm=[0.0] * N,
        finger_names=list(SDH.fingers),
        stalled=[False] * len(SDH.fingers),
        task=TaskState(object_height_m=0.06, fingers_in_contact=0, lifted=False),
        commands_applied=seq,
        published_ns=T0,
    )


def test_keys_name_their_rig_under_any_prefix():
    assert split_key("teleop/rig0/emg") == ("rig0", "emg")
    assert split_key("lab/teleop/left/status/decoder") == ("left", "status/decoder")
    assert split_key("other/thing") is None


def test_forward_kinematics_bends_the_fingers_and_follows_the_wrist():
    hand = PosedHand()
    try:
        straight = hand.link_poses({n: 0.0 for n in SDH.joint_names}, (0.0, 0.0, 0.8))
        bent = hand.link_poses({n: 0.8 for n in SDH.joint_names[1:]}, (0.1, 0.0, 0.8))
    finally:
        hand.close()
    assert {"palm", "f1_distal", "f2_distal", "thumb_distal"} <= set(straight)
    palm0, palm1 = np.array(straight["palm"][0]), np.array(bent["palm"][0])
    assert np.allclose(palm1 - palm0, [0.1, 0.0, 0.0], atol=1e-6)
    reach0 = np.linalg.norm(np.array(straight["f1_distal"][0]) - palm0)
    reach1 = np.linalg.norm(np.array(bent["f1_distal"][0]) - palm1)
    assert reach1 < reach0 - 0.005  # a bent finger's tip link comes closer to the palm


def test_emg_samples_psi_and_hops_become_plottable_json():
    view = TrafficView()
    try:
        out = view.add("teleop/rig0/emg", frame(3), T0 + 10_000_000)
        assert [m.topic for m in out] == ["/rig0/emg", "/rig0/emg"]
        rows = [json.loads(m.data) for m in out]
        assert rows[0] == {f"ch{c + 1}": -47 + c for c in range(8)}
        assert out[1].log_time_ns - out[0].log_time_ns == 5_000_000  # 200 Hz
        schema = json.loads(out[0].schema_data)
        jsonschema.validate(rows[0], schema)
        assert set(schema["properties"]) == {f"ch{c}" for c in range(1, 9)}

        out = view.add("teleop/rig0/subspace", psi(3), T0 + 12_000_000)
        body = {m.topic: json.loads(m.data) for m in out}
        assert body["/rig0/psi"]["sigma"] == pytest.approx(0.23)
        assert body["/rig0/psi"]["mode_index"] == 0
        assert body["/rig0/latency"]["emg_to_subspace_ms"] == pytest.approx(2.0)
        out = view.add("teleop/rig0/subspace", psi(4, "closing"), T0 + 13_000_000)
        assert [m.topic for m in out][-1] == "/log"  # the mode change is logged
    finally:
        view.close()


def test_rates_per_topic_every_second():
    view = TrafficView()
    try:
        assert view.tick(T0) == []
        for s in range(100):
            view.add("teleop/rig0/emg", frame(s), T0 + s * 5_000_000)
        assert view.tick(T0 + 500_000_000) == []
        (out,) = view.tick(T0 + 1_000_000_000)
        assert out.topic == "/rig0/rates" and json.loads(out.data) == {"emg": 100.0}
        (out,) = view.tick(T0 + 2_000_000_000)
        assert json.loads(out.data) == {"emg": 0.0}
    finally:
        view.close()


def _proto(schema_name: str, schema_data: bytes, data: bytes) -> dict:
    pool = descriptor_pool.DescriptorPool()
    for fd in descriptor_pb2.FileDescriptorSet.FromString(schema_data).file:
        pool.Add(fd)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))
    return json_format.MessageToDict(cls.FromString(data), preserving_proto_field_name=True)


def test_the_hands_shapes_hang_in_the_frames_tf_moves():
    view = TrafficView()
    try:
        out = view.add("teleop/left/state", state(0, 0.3), T0)
    finally:
        view.close()
    decoded = {m.topic: _proto(m.schema_name, m.schema_data, m.data) for m in out}
    frames = {t["child_frame_id"] for t in decoded["/tf"]["transforms"]}
    assert {t["parent_frame_id"] for t in decoded["/tf"]["transforms"]} == {"world"}
    entities = {e["id"]: e for e in decoded["/left/scene"]["entities"]}
    hand = [e for name, e in entities.items() if name.startswith("hand/")]
    assert len(hand) >= 10 and all(e["frame_id"] in frames for e in hand)
    assert entities["hand/palm"]["frame_id"] == "left/palm"
    assert entities["hand/palm"]["cylinders"] and entities["hand/f1_distal"]["cubes"]
    assert entities["object"]["cylinders"][0]["pose"]["position"]["z"] == pytest.approx(0.46)


def test_a_recording_has_foxglove_channels_beside_the_traffic_and_replays_only_the_traffic(
    tmp_path,
):
    path = tmp_path / "r.mcap"
    log = McapLog(path)
    view = TrafficView()
    seqs = range(50)
    for s in seqs:
        t = T0 + s * 10_000_000
        for key, msg in (
            ("teleop/rig0/emg", frame(s)),
            ("teleop/rig0/subspace", psi(s)),
            (
                "teleop/rig0/command",
                HandCommand(
                    seq=s,
                    hand="schunk_sdh",
                    joint_names=list(SDH.joint_names),
                    positions_rad=[0.1] * N,
                    source_seq=s,
                    source_stamp_ns=T0,
                    subspace_published_ns=T0 + s,
                    published_ns=T0 + s + 1_000_000,
                ),
            ),
            ("teleop/rig0/state", state(s, s / 50)),
        ):
            log.write_message(key, msg, t)
            for m in view.add(key, msg, t) + view.tick(t):
                write_view(log, m)
    log.close()
    view.close()

    counts, schemas = {}, {}
    with path.open("rb") as fh:
        for schema, channel, message in make_reader(fh).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            schemas[channel.topic] = schema.name
            if schema.encoding == "protobuf":
                decoded = _proto(schema.name, schema.data, message.data)
                if channel.topic == "/rig0/hand/joint_states":
                    assert [j["name"] for j in decoded["joints"]] == list(SDH.joint_names)
            elif schema.encoding == "jsonschema":
                jsonschema.validate(json.loads(message.data), json.loads(schema.data))
    n = len(seqs)
    assert counts["/rig0/emg"] == 2 * n  # one message per sample
    assert counts["/rig0/psi"] == counts["/rig0/hand/joint_states"] == n
    assert counts["/rig0/latency"] == 2 * n  # two hops a frame
    # at most ~30 Hz (33 ms apart) of a 100 Hz state: every 4th
    assert counts["/tf"] == counts["/rig0/scene"] == len(range(0, n, 4))
    for key in ("emg", "subspace", "command", "state"):
        assert counts[f"teleop/rig0/{key}"] == n
    assert schemas["/tf"] == "foxglove.FrameTransforms"
    assert schemas["/rig0/scene"] == "foxglove.SceneUpdate"
    assert schemas["/rig0/hand/joint_states"] == "foxglove.JointStates"

    replayed = {m.key for m in read_mcap(path)}
    assert replayed == {f"teleop/rig0/{k}" for k in ("emg", "subspace", "command", "state")}
