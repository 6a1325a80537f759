"""The mapper's node logic on an in-memory bus: one command per psi, the wrist pose carried,
out-of-range psi refused, and a robot with other joints refused (the mapper stops when only
such states come)."""

import numpy as np
import pytest

from common.hand_model import load_hand
from common.messages import HandCommand, RobotState, SubspacePoint, TrackerPose
from services.mapper.core import HandMapper
from services.mapper.node import PSI_WAITING, MapperNode
from tests.memory import KEYS, Rig


def psi(seq, value):
    return SubspacePoint(
        seq=seq, psi=list(value), mode="normal", gesture="normal", method="t",
        source_seq=10 + seq, source_stamp_ns=100 + seq, published_ns=0,
    )  # fmt: skip


def robot_state(hand):
    n = hand.dof
    return RobotState(
        seq=0, stamp_ns=0, joint_names=list(hand.joint_names), positions_rad=[0.0] * n,
        velocities_rad_s=[0.0] * n, efforts_nm=[0.0] * n, finger_names=[], stalled=[],
        commands_applied=0, published_ns=0,
    )  # fmt: skip


def mapper(hand_name):
    rig = Rig()
    rt = rig.runtime("mapper")
    hand = load_hand(hand_name)
    MapperNode(rt, HandMapper(hand), hand.name)
    return rig, rt, hand


def test_one_command_per_psi_with_the_latest_wrist_pose():
    rig, rt, hand = mapper("schunk_sdh")
    out = rig.tap(KEYS.command)
    rig.put(KEYS.subspace, psi(0, (0.5, 0.3, 0.2)))
    pose = TrackerPose(
        seq=0, stamp_ns=0, position_m=[0.1, 0.2, 0.3], orientation_xyzw=[0, 0, 0, 1],
        published_ns=0,
    )  # fmt: skip
    rig.put(KEYS.tracker, pose)
    rig.put(KEYS.subspace, psi(1, (0.0, 9.0, 0.0)))  # out of range: refused
    rig.put(KEYS.subspace, psi(2, (1.0, 0.0, 1.0)))
    rig.settle()
    first, second = out.of(HandCommand)
    assert first.arm_position_m is None and second.arm_position_m == [0.1, 0.2, 0.3]
    assert first.joint_names == list(hand.joint_names) and second.source_seq == 12
    np.testing.assert_allclose(first.positions_rad, HandMapper(hand).joints_for([0.5, 0.3, 0.2]))
    assert rt.counters["rejected"] == 1 and [c.seq for c in (first, second)] == [0, 1]


def test_a_robot_that_drives_other_joints_is_refused_within_a_second():
    rig, rt, _ = mapper("barrett_bh8_282")
    wrong = robot_state(load_hand("schunk_sdh"))
    rig.put(KEYS.state, wrong)  # one stray state: refused and counted, the mapper runs on
    rig.settle()
    assert not rt.stopped and rt.counters["rejected"] == 1 and "problem" in rt.info
    for _ in range(60):  # the bridge keeps driving the other hand: 50 Hz for 1.2 s
        rig.put(KEYS.state, wrong)
        rig.advance(0.02)
    assert rt.stopped and rt.exit_code == 1
    assert "barrett_bh8_282" in rt.info["failed"] and "--hand" in rt.info["failed"]


def test_a_stray_state_between_right_ones_never_stops_the_mapper():
    rig, rt, hand = mapper("schunk_sdh")
    for i in range(200):
        other = load_hand("barrett_bh8_282") if i % 2 else hand
        rig.put(KEYS.state, robot_state(other))
        rig.advance(0.02)
    assert not rt.stopped and rt.counters["rejected"] == 100


def test_the_robot_it_was_made_for_is_accepted():
    rig, rt, hand = mapper("schunk_sdh")
    rig.put(KEYS.state, robot_state(hand))
    rig.settle()
    assert not rt.stopped and rt.exit_code == 0 and rt.info["robot"] == "joints match"


def test_a_posture_of_its_own_hand_is_commanded_within_limits_another_refused():
    rig, rt, hand = mapper("schunk_sdh")
    out = rig.tap(KEYS.command)
    wanted = [0.3, -0.5, 0.4, -0.5, 0.4, -0.5, 9.0]  # the last beyond its limit
    rig.put(KEYS.subspace, psi(0, (0.1, 0.2, 0.3)).model_copy(
        update={"robot_hand": "schunk_sdh", "joints_rad": wanted}))  # fmt: skip
    rig.put(KEYS.subspace, psi(1, (0.1, 0.2, 0.3)).model_copy(
        update={"robot_hand": "barrett_bh8_282", "joints_rad": [0.0] * 8}))  # fmt: skip
    rig.settle()
    (cmd,) = out.of(HandCommand)
    np.testing.assert_allclose(cmd.positions_rad, hand.clip(np.array(wanted)))
    assert cmd.positions_rad[-1] == hand.upper_rad[-1] and rt.counters["rejected"] == 1


def pose_at(seq: int, stamp_ns: int) -> TrackerPose:
    return TrackerPose(
        seq=seq, stamp_ns=stamp_ns, position_m=[0.01 * seq, 0.0, 0.3],
        orientation_xyzw=[0, 0, 0, 1], published_ns=0,
    )  # fmt: skip


def test_at_frame_the_wrist_pose_of_the_psis_own_instant_rides_along():
    """A lockstep source runs ahead: the poses of later instants arrive before the psi of an
    earlier frame, or after it. at-frame sends the pose stamped at or before the psi's EMG
    frame, waiting for it if need be; newest the latest received, at once."""
    got = {}
    for arm_pose in ("at-frame", "newest"):
        rig = Rig()
        hand = load_hand("schunk_sdh")
        MapperNode(rig.runtime("mapper", block=True), HandMapper(hand), hand.name,
                   arm_pose=arm_pose)  # fmt: skip
        out = rig.tap(KEYS.command)
        for seq in range(6):
            rig.put(KEYS.tracker, pose_at(seq, stamp_ns=100 + 2 * seq))  # 100, 102 ... 110
        for seq in (3, 9, 20):  # their frames stamped 103, 109 and 120
            rig.put(KEYS.subspace, psi(seq, (0.5, 0.3, 0.2)))
        rig.settle()
        early = len(out.of(HandCommand))
        rig.put(KEYS.tracker, pose_at(10, stamp_ns=120))  # the pose of psi 20's instant
        rig.settle()
        got[arm_pose] = early, [c.arm_position_m[0] for c in out.of(HandCommand)]
    assert got["at-frame"] == (2, pytest.approx([0.01, 0.04, 0.10]))
    assert got["newest"] == (3, pytest.approx([0.05, 0.05, 0.05]))


def test_at_frame_psi_go_without_their_pose_when_the_tracker_stops():
    rig = Rig()
    hand = load_hand("schunk_sdh")
    MapperNode(rig.runtime("mapper", block=True), HandMapper(hand), hand.name,
               arm_pose="at-frame")  # fmt: skip
    out = rig.tap(KEYS.command)
    rig.put(KEYS.tracker, pose_at(1, stamp_ns=100))
    for seq in range(PSI_WAITING + 4):  # stamped 100 on: no newer pose comes
        rig.put(KEYS.subspace, psi(seq, (0.5, 0.3, 0.2)))
    rig.settle()
    commands = out.of(HandCommand)
    assert len(commands) == 5 and {c.arm_position_m[0] for c in commands} == {0.01}
    assert [c.source_seq for c in commands] == [10, 11, 12, 13, 14]


def test_the_mapper_refuses_an_unknown_arm_pose_choice():
    rig = Rig()
    hand = load_hand("schunk_sdh")
    with pytest.raises(ValueError, match="at-frame"):
        MapperNode(rig.runtime("mapper"), HandMapper(hand), hand.name, arm_pose="latest")
