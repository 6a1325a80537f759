"""The ROS 2 backend on a real zenoh session: joint names through the hand model or a map file,
a robot that lacks our joints refused, the bridge's plain-key mode, the deadman's hold."""

from __future__ import annotations

import json

import numpy as np
import pytest
import zenoh

from common.session import client_config
from fakes.ros2_robot import FakeRos2Robot
from services.robot_bridge.device import DeviceRefused, LinkLost
from services.robot_bridge.ros2 import wire
from services.robot_bridge.ros2.device import Ros2Device, Ros2Topics
from services.robot_bridge.ros2.joint_names import JointMapError, load_joint_map
from services.robot_bridge.ros2.participant import Ros2Participant
from services.robot_bridge.sim.sdh_hand import SDH
from services.robot_bridge.sim.simulation import urdf_path
from tests.conftest import wait_for

THEIRS = [SDH.ros_joint_names[n] for n in SDH.joint_names]


@pytest.fixture
def robot_session(router):
    s = zenoh.open(client_config([router]))
    yield s
    s.close()


def device_on(session, joint_map=None, **topics) -> Ros2Device:
    node = Ros2Participant(session, "bridge_under_test")
    jm = joint_map or load_joint_map(SDH, None, urdf_path())
    return Ros2Device(node, SDH, jm, Ros2Topics(**topics))


def test_joint_map_defaults_and_file(tmp_path):
    jm = load_joint_map(SDH, None, urdf_path())
    assert jm.theirs("f1_prox") == "sdh_finger_22_joint"
    assert jm.effort_limits_nm["knuckle"] == 5.0  # the simulated hand's URDF
    path = tmp_path / "map.json"
    path.write_text(json.dumps({"joints": {"knuckle": "base_spread"},
                                "effort_limits_nm": {"knuckle": 3.0}}))  # fmt: skip
    jm = load_joint_map(SDH, path, urdf_path())
    assert jm.theirs("knuckle") == "base_spread" and jm.effort_limits_nm["knuckle"] == 3.0
    path.write_text(json.dumps({"joints": {"pinky": "x"}}))
    with pytest.raises(JointMapError, match="pinky"):
        load_joint_map(SDH, path, urdf_path())
    path.write_text("{not json")
    with pytest.raises(JointMapError, match="not valid"):
        load_joint_map(SDH, path, urdf_path())


def test_commands_states_hold_and_refusal(session, robot_session):
    robot = FakeRos2Robot(robot_session, THEIRS)
    device = device_on(session, wrist=None)
    try:
        with pytest.raises(LinkLost):
            device.connect()  # no /joint_states seen yet
        wait_for(lambda: device.latest is not None, 20, "the robot's joint states")
        device.connect()
        targets = dict(zip(SDH.joint_names, [0.3, -0.2, 0.4, -0.2, 0.4, -0.2, 0.4], strict=True))
        device.command(targets)
        wait_for(lambda: robot.trajectories, 20, "a trajectory at the robot")
        wait_for(lambda: np.allclose(device.read_state().positions_rad, list(targets.values()),
                                     atol=0.01), 20, "the robot at the targets")  # fmt: skip
        device.hold()  # the deadman: the hand commanded where it is
        wait_for(lambda: len(robot.trajectories) >= 2, 20, "the hold")
        held = np.asarray(robot.trajectories[-1].points[0].positions)
        assert np.allclose(held, robot.position, atol=0.05)
    finally:
        robot.close()
    other = FakeRos2Robot(robot_session, ["joint_a", "joint_b"])
    device = device_on(session, wrist=None)
    try:
        with pytest.raises(LinkLost):
            device.connect()
        wait_for(lambda: device.latest is not None, 20, "the other robot's joint states")
        with pytest.raises(DeviceRefused, match="--joint-map"):
            device.connect()
    finally:
        other.close()


def test_bridge_mode_uses_plain_topic_keys(session, robot_session):
    got: list[bytes] = []
    sub = robot_session.declare_subscriber(
        "joint_trajectory_controller/joint_trajectory", lambda s: got.append(s)
    )
    node = Ros2Participant(session, "plain", mode="bridge")
    jm = load_joint_map(SDH, None, urdf_path())
    device = Ros2Device(node, SDH, jm, Ros2Topics(wrist=None))
    with pytest.raises(LinkLost):  # declares the topics; no robot publishes joint states
        device.connect()

    def sent():
        device.command({"knuckle": 0.2})
        return got

    samples = wait_for(sent, 20, "a CDR trajectory on the plain key")
    msg = wire.decode(samples[-1].payload.to_bytes(), wire.JOINT_TRAJECTORY)
    assert list(msg.joint_names) == THEIRS and samples[-1].attachment is None
    sub.undeclare()
    node.close()
