"""The study's grasp plans fit the rig's hand: the wrist height planned for a tall object
keeps the open SDH (its finger bases, its opening proximal links) off the object's top."""

import numpy as np
import pytest

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.emg_source.simulated_operator.novice import plan_grasp
from services.emg_source.simulated_operator.operator_constants import OperatorModel, Traits
from services.emg_source.simulated_operator.perception import Observation
from services.robot_bridge.sim.arm import ArmConfig
from services.robot_bridge.sim.node import ARMS
from services.robot_bridge.sim.objects import BY_NAME
from services.robot_bridge.sim.pick_place_scene import PickPlaceScene
from services.robot_bridge.sim.sdh_hand import HAND_JOINTS

SDH = SubspaceMap.for_hand(load_hand("sdh"))
WIDE_OPEN = (0.0, 1.0, 0.0)  # spread, size, curl: the power grasp's fingers opened fully
OFF_M = 0.01  # how far off the object's axis the wrist comes down (2.5 sd of a seen position)
CONTROL_S = 0.01


def _touches_going_down(arm: str, traits: Traits) -> list[tuple[float, float]]:
    """The wrist offsets (m, world x and y) at which the open hand, brought down to the
    planned grasp height over the bottle, touches it."""
    scene = PickPlaceScene(arm=ArmConfig(model=ARMS[arm]))
    touched = []
    try:
        spec = BY_NAME["bottle"]
        for dx, dy in [(OFF_M, 0.0), (-OFF_M, 0.0), (0.0, OFF_M), (0.0, -OFF_M)]:
            scene.load(spec)
            centre = scene.object_position_m()
            extent = np.array([2 * spec.size_m[0], 2 * spec.size_m[0], spec.size_m[1]])
            obs = Observation(0.0, 0, centre, extent, False, centre, centre, np.zeros(3), 0.2,
                              0.0, 0.0)  # fmt: skip
            plan = plan_grasp(obs, traits)
            scene.hand.set_targets(
                dict(zip(HAND_JOINTS, SDH.from_subspace(np.array(WIDE_OPEN)), strict=True))
            )
            n = round(CONTROL_S / scene.layout.timestep_s)
            for z, seconds in [(plan.above_z_m, 3.0), (plan.grasp_z_m, 2.5)]:
                scene.set_wrist_target(np.array([centre[0] + dx, centre[1] + dy, z]))
                for _ in range(round(seconds / CONTROL_S)):
                    scene.step(n)
                    if scene.p.getContactPoints(scene.arm.body, scene.object):
                        touched.append((dx, dy))
                        break
                else:
                    continue
                break
    finally:
        scene.close()
    return touched


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_the_planned_grasp_height_keeps_the_open_hand_off_a_tall_objects_top(arm):
    assert _touches_going_down(arm, Traits.for_operator(0)) == []


def test_the_finger_bases_depth_alone_is_not_enough_clearance():
    """The clearance is the finger bases' depth below the wrist (0.091 m) and more: at that
    depth alone the hand lands on the bottle's rim (it bent a finger back in the study)."""
    bare = OperatorModel({"palm_clearance_m": 0.09}).traits(0)
    assert _touches_going_down("sawyer", bare)
