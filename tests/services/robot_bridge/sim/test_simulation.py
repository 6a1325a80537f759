"""The pybullet SDH: gear-coupled knuckles, position control, stall on a real grasp, lift."""

import numpy as np
import pytest

from common import grasp_scene as scene
from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.robot_bridge.sim.simulation import FINGERS, HAND_JOINTS, SdhSimulation

SDH = SubspaceMap.for_hand(load_hand("sdh"))


@pytest.fixture
def sim():
    s = SdhSimulation()
    yield s
    s.close()


def command(sim, psi):
    sim.set_hand_targets(dict(zip(HAND_JOINTS, SDH.from_subspace(np.array(psi)), strict=True)))


def test_position_control_reaches_targets_and_knuckles_stay_coupled(sim):
    command(sim, [0.67, 0.5, 0.4])
    sim.step(1500)
    pos, _, _ = sim.joint_state()
    np.testing.assert_allclose(pos, SDH.from_subspace(np.array([0.67, 0.5, 0.4])), atol=0.02)
    p = sim.p
    k1 = p.getJointState(sim.hand, sim.joint_index["knuckle"])[0]
    k2 = p.getJointState(sim.hand, sim.joint_index["f2_knuckle"])[0]
    assert abs(k1 - k2) < 0.01
    assert not any(sim.stalled.values())


def test_closing_on_the_object_stalls_the_fingers_and_lifts_it(sim):
    command(sim, [0.6, 0.6, 0.2])
    sim.step(500)
    sim.set_wrist_target([0, 0, scene.TABLE_TOP_Z_M + scene.GRASP_HEIGHT_M])
    sim.step(1000)
    sigma = 0.6
    for _ in range(300):
        if sum(sim.stalled.values()) < 2:
            sigma -= 0.003
        command(sim, [0.6, sigma, 0.2])
        sim.step(5)
    assert sum(sim.stalled.values()) >= 2
    assert sim.fingers_touching_object() == {"f1", "f2", "thumb"}
    assert sigma > 0.0  # stopped on contact, before the fully closed end
    sim.set_wrist_target([0, 0, scene.TABLE_TOP_Z_M + scene.LIFT_HEIGHT_M])
    sim.step(1500)
    assert sim.object_lifted()
    assert sim.object_height_m() > scene.LIFT_HEIGHT_M - scene.GRASP_HEIGHT_M


def test_unknown_joint_is_refused(sim):
    with pytest.raises(ValueError, match="unknown hand joints"):
        sim.set_hand_targets({"index_mcp": 0.1})


def test_finger_gaps_are_the_fingertips_distances_not_the_knuckles(sim):
    """A ball against finger 1's proximal link is no touch of finger 1 (a tall object may
    touch the knuckles before the hand closes); against its distal link it is."""
    p, hand = sim.p, sim.hand
    link = {p.getJointInfo(hand, i)[12].decode(): i for i in range(p.getNumJoints(hand))}
    radius = 0.01
    ball = p.createMultiBody(0, p.createCollisionShape(p.GEOM_SPHERE, radius=radius))

    def gaps_with_ball_at(link_name: str) -> list[float]:
        state = p.getLinkState(hand, link[link_name], computeForwardKinematics=1)
        rot = np.reshape(p.getMatrixFromQuaternion(state[5]), (3, 3))
        side = rot @ [0.0, 0.0, 0.04] + rot @ [radius + 0.011, 0.0, 0.0]  # beside the link
        p.resetBasePositionAndOrientation(ball, np.array(state[4]) + side, [0, 0, 0, 1])
        return sim.fingers.finger_gaps_m(ball)

    f1 = list(FINGERS).index("f1")
    assert gaps_with_ball_at("f1_proximal")[f1] > 0.02
    assert gaps_with_ball_at("f1_distal")[f1] < 0.003
