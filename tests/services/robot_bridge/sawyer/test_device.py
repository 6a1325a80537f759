"""The Sawyer over Intera's ROS 1 topics on a real zenoh session, against an imitation of the
robot behind zenoh-bridge-ros1: it is refused until enabled, follows wrist poses in position
mode with Intera's command timeout set, and an e-stop or a cut link stops it and says why."""

from __future__ import annotations

import numpy as np
import pytest
import zenoh

from common import grasp_scene as scene
from common.session import client_config
from fakes.sawyer_ros1 import FakeSawyer
from services.robot_bridge.device import DeviceStopped, LinkLost
from services.robot_bridge.ros1.link import Ros1Link
from services.robot_bridge.sawyer.device import InteraTopics, SawyerArm
from services.robot_bridge.sawyer.follower import WristFollower
from services.robot_bridge.sawyer.kinematics import SawyerKinematics
from tests.conftest import wait_for

BASE = (-0.6, 0.0, scene.TABLE_TOP_Z_M)
DOWN = list(scene.PALM_DOWN_XYZW)


@pytest.fixture
def rig(router, session):
    robot_session = zenoh.open(client_config([router]))
    robot = FakeSawyer(robot_session, enabled=False)
    kin = SawyerKinematics(BASE)
    link = Ros1Link(session)
    arm = SawyerArm(link, WristFollower(kin), InteraTopics())
    yield robot, arm
    link.close()
    kin.close()
    robot.close()
    robot_session.close()


def attempt(arm: SawyerArm) -> str:
    """What connecting says: "connected", or why not."""
    try:
        arm.connect()
    except LinkLost as exc:
        return str(exc)
    return "connected"


def connected(arm: SawyerArm) -> bool:
    return attempt(arm) == "connected"


def test_enabled_follows_and_stops_on_estop_and_link_loss(rig):
    robot, arm = rig
    wait_for(lambda: "not enabled" in attempt(arm), 20, "refused: the Sawyer is not enabled")
    with pytest.raises(DeviceStopped, match="not enabled"):
        arm.connect()
    assert robot.refused == 0 and not robot.commands  # nothing was sent to a disabled robot
    robot.enable()
    wait_for(lambda: connected(arm), 20, "the enabled Sawyer")
    start = np.array(arm.read_state().wrist_position_m)
    goal = [0.0, 0.1, scene.TABLE_TOP_Z_M + 0.3]

    def near_goal() -> bool:
        arm.command(goal, DOWN)
        return np.linalg.norm(np.array(arm.read_state().wrist_position_m) - goal) < 0.01

    wait_for(
        near_goal,
        30,
        lambda: f"the wrist at the goal, not {arm.read_state().wrist_position_m} ({arm.info})",
    )
    assert np.linalg.norm(start - goal) > 0.05
    assert robot.timeouts_set and set(robot.timeouts_set) == {0.2}  # Intera's deadman set
    for _, q in robot.commands:
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
    robot.estop()
    with pytest.raises(DeviceStopped, match="e-stopped \\(by the e-stop button\\)"):
        wait_for(lambda: arm.command(goal, DOWN) and False, 5, "the e-stop seen")
    robot.release()
    wait_for(lambda: "not enabled" in attempt(arm), 5, "released, still not enabled")
    robot.enable()
    wait_for(lambda: connected(arm), 20, "the Sawyer enabled again")
    robot.cut()
    with pytest.raises(LinkLost, match="no /robot/joint_states from the Sawyer for"):
        wait_for(lambda: arm.read_state() and False, 5, "the cut link seen")
    robot.restore()
    wait_for(lambda: connected(arm), 20, "the link back")


def test_the_robot_stops_by_its_own_timeout(rig):
    robot, arm = rig
    robot.enable()
    wait_for(lambda: connected(arm), 20, "the enabled Sawyer")
    goal = [0.2, -0.2, scene.TABLE_TOP_Z_M + 0.25]
    wait_for(lambda: arm.command(goal, DOWN) or robot.moving(), 20, "the Sawyer moving")
    wait_for(lambda: not robot.moving(), 5, "the Sawyer stopped by Intera's timeout")
