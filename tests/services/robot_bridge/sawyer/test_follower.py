"""Wrist poses to Sawyer joints on Rethink's URDF: the inverse kinematics lands the wrist on
reachable poses around the table, every target stays within the joint limits and the velocity
limit, a pose outside the workspace box is clipped into it, and an unreachable pose is held
where the arm was, never a jump."""

import numpy as np
import pytest

from common import grasp_scene as scene
from services.robot_bridge.sawyer.follower import Workspace, WristFollower
from services.robot_bridge.sawyer.kinematics import NEUTRAL_RAD, SawyerKinematics

DOWN = np.array(scene.PALM_DOWN_XYZW)
DT_S = 0.04  # the bridge's control period at 25 Hz


@pytest.fixture(scope="module")
def kin():
    k = SawyerKinematics((-0.6, 0.0, scene.TABLE_TOP_Z_M))
    yield k
    k.close()


def test_urdf_limits_and_frames(kin):
    assert kin.lower_rad[0] == pytest.approx(-3.0503) and kin.upper_rad[1] == pytest.approx(2.2736)
    assert kin.max_velocity_rad_s[0] == pytest.approx(1.74)
    q = np.array(NEUTRAL_RAD)
    pos, orn = kin.wrist_pose(q)
    ep_pos, ep_orn = kin.endpoint_in_base(q)  # what Intera's endpoint_state reports
    back = kin.wrist_from_endpoint(ep_pos, ep_orn)
    assert np.allclose(back[0], pos, atol=1e-6) and abs(float(np.dot(back[1], orn))) > 1 - 1e-9


def test_follows_reachable_poses_within_limits(kin):
    f = WristFollower(kin)
    f.reset(np.array(NEUTRAL_RAD))
    rng = np.random.default_rng(3)
    for _ in range(4):
        goal = np.array([rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25),
                         scene.TABLE_TOP_Z_M + rng.uniform(0.25, 0.45)])  # fmt: skip
        previous = f.last_rad.copy()
        for _ in range(200):  # 8 s of control
            step = f.step(goal, DOWN, DT_S)
            assert not step.clipped and not step.unreachable
            assert np.all(np.abs(step.q_rad - previous) <= f.max_step_rad_s * DT_S + 1e-9)
            assert np.all(step.q_rad >= kin.lower_rad) and np.all(step.q_rad <= kin.upper_rad)
            previous = step.q_rad
        pos, orn = kin.wrist_pose(step.q_rad)
        assert np.linalg.norm(pos - goal) < 0.005, (pos, goal)
        assert abs(float(np.dot(orn, DOWN))) > np.cos(0.02)


def test_a_pose_outside_the_box_is_clipped(kin):
    box = Workspace()
    f = WristFollower(kin, box)
    f.reset(np.array(NEUTRAL_RAD))
    below = np.array([0.1, 0.0, scene.TABLE_TOP_Z_M - 0.3])  # through the table
    for _ in range(200):
        step = f.step(below, DOWN, DT_S)
    assert step.clipped
    pos, _ = kin.wrist_pose(step.q_rad)
    assert pos[2] == pytest.approx(box.low_m[2], abs=0.005)
    with pytest.raises(ValueError, match="empty box"):
        Workspace((0, 0, 1), (1, 1, 0.5))


def test_an_unreachable_pose_is_held_not_jumped_to(kin):
    box = Workspace((-5, -5, -5), (5, 5, 5))  # no box: the arm's reach decides
    f = WristFollower(kin, box)
    f.reset(np.array(NEUTRAL_RAD))
    previous, steps = f.last_rad.copy(), []
    for _ in range(300):  # 12 s towards a point 3.6 m from the base
        step = f.step([3.0, 0.0, 0.8], DOWN, DT_S)
        assert np.all(np.abs(step.q_rad - previous) <= f.max_step_rad_s * DT_S + 1e-9)
        previous = step.q_rad
        steps.append(step)
    assert steps[-1].unreachable and not steps[0].unreachable
    assert np.allclose(steps[-1].q_rad, steps[-2].q_rad)  # held at the edge of its reach
    reach = np.linalg.norm(kin.wrist_pose(steps[-1].q_rad)[0] - kin.base[0])
    assert 0.9 < reach < 1.4
    with pytest.raises(ValueError, match="fraction"):
        WristFollower(kin, speed_scale=1.5)
