"""The SDH on the 7-DOF arm (the iiwa, and the Sawyer from its URDF): the Cartesian controller's
tracking error and speed limit."""

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from services.robot_bridge.sawyer.kinematics import SAWYER_ARM
from services.robot_bridge.sim.arm import ArmConfig, ArmWithHand, CartesianController
from services.robot_bridge.sim.simulation import HAND_JOINTS, urdf_path

DT = 0.01  # control period, s
STEPS = 5  # physics steps of 1/500 s per control period


@pytest.fixture
def rig():
    p = BulletClient(connection_mode=pybullet.DIRECT)
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=DT / STEPS, numSolverIterations=50)
    arm = ArmWithHand(p, urdf_path(), ArmConfig(max_speed_m_s=0.3))
    yield p, arm, CartesianController(arm)
    p.disconnect()


def run(p, ctl, seconds, target=None, t0=0.0):
    """Step the rig (``target(t)`` moves the target); returns the wrist speed (m/s) of every
    control period."""
    speeds = []
    for k in range(round(seconds / DT)):
        if target is not None:
            ctl.set_target(target(t0 + k * DT), [0, 0, 0, 1])
        before = ctl.arm.wrist_pose()[0]
        ctl.update(DT)
        for _ in range(STEPS):
            p.stepSimulation()
        speeds.append(np.linalg.norm(ctl.arm.wrist_pose()[0] - before) / DT)
    return np.array(speeds)


def test_the_hand_is_on_the_flange(rig):
    _, arm, _ = rig
    assert set(HAND_JOINTS) - {"f2_knuckle"} <= set(arm.joint_index)
    _, orn = arm.wrist_pose()
    assert abs(orn @ np.array([0, 0, 0, 1.0])) > 0.99  # rest posture: palm down


def test_reaches_a_step_target_at_the_speed_limit(rig):
    p, arm, ctl = rig
    ctl.set_target([0.05, 0.15, 0.62], [0, 0, 0, 1])
    speeds = run(p, ctl, 3.0)
    dist, angle = ctl.tracking_error()
    assert dist < 0.003 and angle < 0.01
    assert speeds.max() < 0.3 * 1.1 and np.median(speeds[5:50]) > 0.25


def test_follows_a_moving_wrist_within_a_centimetre(rig):
    p, _, ctl = rig
    ctl.set_target([0.0, -0.15, 0.62], [0, 0, 0, 1])
    run(p, ctl, 3.0)
    errors = []

    def circle(t):  # 0.1 m radius at 0.5 rad/s: 5 cm/s, like a careful reach
        return [0.1 * np.sin(0.5 * t), -0.15 + 0.1 * (1 - np.cos(0.5 * t)), 0.62]

    for second in range(6):
        run(p, ctl, 1.0, circle, t0=second)
        errors.append(ctl.tracking_error()[0])
    assert max(errors) < 0.01, errors


@pytest.fixture
def sawyer_rig():
    p = BulletClient(connection_mode=pybullet.DIRECT)
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=DT / STEPS, numSolverIterations=50)
    arm = ArmWithHand(p, urdf_path(), ArmConfig(model=SAWYER_ARM))
    yield p, arm, CartesianController(arm)
    p.disconnect()


def test_the_sawyer_rig_holds_the_palm_down_and_reaches(sawyer_rig):
    p, arm, ctl = sawyer_rig
    assert set(HAND_JOINTS) - {"f2_knuckle"} <= set(arm.joint_index)
    _, orn = arm.wrist_pose()
    assert abs(orn @ np.array([0, 0, 0, 1.0])) > 0.99  # its rest posture: palm down
    ctl.set_target([0.05, 0.15, 0.62], [0, 0, 0, 1])
    speeds = run(p, ctl, 3.0)
    dist, angle = ctl.tracking_error()
    assert dist < 0.005 and angle < 0.02
    assert speeds.max() < 0.3 * 1.1
