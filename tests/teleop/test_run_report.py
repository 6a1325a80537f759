"""The demo's report keeps to the operator's stream: frames of another shape on the EMG key
(a stray client, a fuzzer) and states of other joints neither crash it nor enter its figures."""

from common.codec import encode, encoding_of
from common.messages import EmgFrame, RobotState, TaskState
from teleop.run_report import Capture, summarise, write_timeline
from tests.common.wire_examples import SDH_JOINTS


def frame(seq, channels=8, k=2, rate_hz=200.0):
    return EmgFrame(seq=seq, stamp_ns=10**9 + seq * 10**7, rate_hz=rate_hz, channels=channels,
                    samples=[[seq % 7] * channels] * k, published_ns=0)  # fmt: skip


def state(seq, joints=SDH_JOINTS, height=0.06):
    n = len(joints)
    return RobotState(
        seq=seq, stamp_ns=10**9 + seq * 2 * 10**7, joint_names=list(joints),
        positions_rad=[0.1] * n, velocities_rad_s=[0.0] * n, efforts_nm=[0.0] * n,
        finger_names=["f1"], stalled=[False], commands_applied=seq, published_ns=0,
        task=TaskState(object_height_m=height, fingers_in_contact=3, lifted=height > 0.1),
    )  # fmt: skip


def test_foreign_frames_and_states_are_left_out(tmp_path):
    capture = Capture()
    capture.start()
    for msg in [frame(i) for i in range(100)] + [frame(5, channels=16, k=500, rate_hz=2000.0)]:
        capture.on_payload("teleop/rig0/emg", encode(msg), encoding_of(EmgFrame))
    for i in range(50):
        capture.on_payload("teleop/rig0/state", encode(state(i, height=0.06 + i * 0.004)),
                           encoding_of(RobotState))  # fmt: skip
    capture.on_payload("teleop/rig0/state", encode(state(51, joints=["a", "b"])),
                       encoding_of(RobotState))  # fmt: skip
    capture.on_payload("teleop/rig0/emg", b"junk", encoding_of(EmgFrame))
    summary = summarise(capture, "hybrid")
    assert summary["frames"]["published"] == 100 and summary["frames"]["foreign_emg"] == 1
    assert summary["success"] and summary["object_lift_m"] > 0.19
    write_timeline(capture, tmp_path / "timeline.png")
    assert (tmp_path / "timeline.png").stat().st_size > 10_000
