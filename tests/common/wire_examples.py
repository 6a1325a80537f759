"""One valid message of every wire schema, for tests that break them."""

from common.messages import (
    CalibrationPrompt,
    EmgFrame,
    GestureLabel,
    GloveFrame,
    HandCommand,
    LatencyFigures,
    Message,
    RobotState,
    Status,
    SubspacePoint,
    TaskEvent,
    TaskState,
    TrackerPose,
)

SDH_JOINTS = ["knuckle", "f1_prox", "f1_dist", "thumb_prox", "thumb_dist", "f2_prox", "f2_dist"]


def examples() -> list[Message]:
    n = len(SDH_JOINTS)
    return [
        EmgFrame(seq=1, stamp_ns=10, rate_hz=200.0, channels=8, samples=[[1] * 8, [-2] * 8],
                 published_ns=11),
        GloveFrame(seq=1, stamp_ns=10, angles_rad=[0.1] * 22, published_ns=11),
        TrackerPose(seq=1, stamp_ns=10, position_m=[0.1, 0.2, 0.9],
                    orientation_xyzw=[0.0, 0.0, 0.0, 1.0], published_ns=11),
        SubspacePoint(seq=1, psi=[0.1, 0.5, 0.2], mode="normal", gesture="rest", method="hybrid",
                      source_seq=1, source_stamp_ns=10, published_ns=11),
        HandCommand(seq=1, hand="schunk_sdh", joint_names=SDH_JOINTS, positions_rad=[0.1] * n,
                    arm_position_m=[0.05, -0.15, 0.8], arm_orientation_xyzw=[1.0, 0.0, 0.0, 0.0],
                    source_seq=1, source_stamp_ns=10, subspace_published_ns=11, published_ns=12),
        RobotState(seq=1, stamp_ns=10, joint_names=SDH_JOINTS, positions_rad=[0.1] * n,
                   velocities_rad_s=[0.0] * n, efforts_nm=[0.0] * n,
                   finger_names=["f1", "f2", "thumb"], stalled=[False] * 3,
                   task=TaskState(object_height_m=0.05, fingers_in_contact=2, lifted=False),
                   commands_applied=3, last_command_seq=2, published_ns=11),
        Status(service="decoder", instance="h-1", host="h", pid=1, uptime_s=1.0,
               counters={"received": 1}, rates_hz={"received": 1.0},
               latency={"hop": LatencyFigures(p50_ms=1.0, p99_ms=2.0, count=3)},
               info={"method": "hybrid"}, published_ns=11),
        CalibrationPrompt(seq=1, pose="flat", index=0, total=4, phase="hold",
                          instruction="hold your hand flat", published_ns=11),
        GestureLabel(seq=1, stamp_ns=10, label="fist", phase="start", published_ns=11),
        TaskEvent(seq=1, stamp_ns=10, trial=0, object="can", kind="picked", t_s=1.5, tries=1,
                  done=False, published_ns=11),
    ]  # fmt: skip
