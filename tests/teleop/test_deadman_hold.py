"""The robot bridge's deadman with the object in the hand: the operator grasps and lifts with
the glove (the four nodes in one process, real pybullet), then its stream stops; the bridge
holds (arm stopped, grip kept) and the object stays lifted for as long as no command comes."""

import numpy as np
import pytest

from common.method_registry import method_class
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.robot_bridge.sim.simulation import GANTRY
from teleop.in_process import InProcessPipeline

HOLD_S = 3.0


@pytest.mark.slow
def test_a_held_object_stays_in_the_hand_while_no_commands_come(human):
    pipe = InProcessPipeline(
        method_class("glove")().fit(), SCENARIOS["natural_grasp"][0](2.0), human, seed=2
    )
    bridge = pipe.runtimes["robot_bridge"]
    sim = pipe.sim
    try:
        pipe.run(after_source_s=0.5)  # the grasp, then half a second without commands
        assert bridge.info["robot"] == "holding: no commands" and sim.object_lifted()
        stops = bridge.counters["deadman_stops"]
        wrist = [sim.p.getJointState(sim.hand, sim.joint_index[n])[0] for n in GANTRY]
        end = pipe.clock.now_s + HOLD_S
        while pipe.clock.now_s < end:
            pipe.step()
            assert sim.object_lifted(), f"dropped {pipe.clock.now_s - end + HOLD_S:.2f} s in"
        after = [sim.p.getJointState(sim.hand, sim.joint_index[n])[0] for n in GANTRY]
        assert np.abs(np.subtract(after, wrist)).max() < 0.005  # the arm stood still
        assert bridge.counters["deadman_stops"] == stops == 1
    finally:
        pipe.close()
