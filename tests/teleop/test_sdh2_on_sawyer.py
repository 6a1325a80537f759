"""The paper's rig under `teleop launch`: an SDH2 (the byte-level fake firmware on a TCP port)
on a Sawyer (an imitation of Intera's ROS 1 topics behind zenoh-bridge-ros1), one bridge
driving both from the pipeline's commands and reporting both in one state. An e-stop, a cut arm
link and the deadman each hold the whole rig and say why; the rig resumes without a restart."""

from __future__ import annotations

import time

import numpy as np
import pytest

from common import grasp_scene as scene
from fakes.sawyer_ros1 import FakeSawyer
from fakes.sdh2_firmware import FakeFirmware
from fakes.sdh2_server import TcpServer
from services.robot_bridge.sawyer.follower import Workspace
from services.robot_bridge.sawyer.kinematics import JOINTS
from services.robot_bridge.sim.sdh_hand import SDH
from tests.conftest import wait_for
from tests.teleop.test_real_robots import Pipeline

pytestmark = [pytest.mark.realtime, pytest.mark.slow]


class Rig:
    """The pipeline with both fakes; ``scenario``: what the synthetic operator does."""

    def __init__(self, tmp_path, scenario: str) -> None:
        self.fw = FakeFirmware(crc=False)
        self.server = TcpServer(self.fw)
        args = ["--backend", "sdh2", "--device", self.server.url, "--arm", "sawyer"]
        self.pipeline = Pipeline(tmp_path, args, scenario=scenario)
        self.sawyer = FakeSawyer(self.pipeline.session)

    def robot(self) -> str:
        return str(self.pipeline.bridge_info().get("robot", ""))

    def hand_held_since(self, t0_s: float) -> bool:
        """The SDH2 got a stop after ``t0_s`` (monotonic s)."""
        return any(t >= t0_s for t in self.fw.stops_s)

    def close(self) -> str:
        self.sawyer.close()
        out = self.pipeline.close()
        self.server.close()
        return out


def wrist_heights_m(rig: Rig) -> np.ndarray:
    """The wrist's height above the table (m) in every state received so far."""
    z = [s.wrist_position_m[2] for s in rig.pipeline.states if s.wrist_position_m is not None]
    return np.array(z) - scene.TABLE_TOP_Z_M


def test_hand_and_arm_follow_the_operator_as_one_rig(tmp_path):
    rig = Rig(tmp_path, "natural_grasp")  # reach, close the hand, lift (13 s)

    def lifted_and_held() -> bool:  # the scenario's end, then the deadman (no fixed rate)
        z = wrist_heights_m(rig)
        descended = len(z) > 0 and min(z) < scene.GRASP_HEIGHT_M + 0.02
        lifted = descended and abs(z[-1] - scene.LIFT_HEIGHT_M) < 0.02
        return lifted and rig.robot() == "holding: no commands"

    try:
        wait_for(lifted_and_held, 120, lambda: f"the scenario done, the deadman; robot "
                 f"{rig.robot()!r}, {len(rig.sawyer.commands)} arm commands")  # fmt: skip
        states = [s for s in rig.pipeline.states if s.wrist_position_m is not None]
        z = wrist_heights_m(rig)
        top = int(np.argmax(z > scene.APPROACH_HEIGHT_M - 0.05))  # reached above the object
        assert top > 0 and min(z[top:]) == pytest.approx(scene.GRASP_HEIGHT_M, abs=0.02)
        assert z[-1] == pytest.approx(scene.LIFT_HEIGHT_M, abs=0.02)  # lifted
        last = states[-1]
        assert last.joint_names == [*SDH.joint_names, *JOINTS]
        assert last.finger_names == list(SDH.fingers)
        wrist = np.array([s.wrist_position_m for s in states])
        box = Workspace()
        assert np.all(wrist >= np.array(box.low_m) - 0.01) and np.all(
            wrist <= np.array(box.high_m) + 0.01
        )
        commands = np.array([q for _, q in rig.sawyer.commands])
        assert np.all(commands >= rig.sawyer.lower) and np.all(commands <= rig.sawyer.upper)
        n = len(SDH.joint_names)
        closing = np.array(last.positions_rad[:n]) - np.array(states[0].positions_rad[:n])
        assert np.max(np.abs(closing)) > 0.3, "the hand did not close"
        assert rig.sawyer.timeouts_set and rig.pipeline.status["robot_bridge"].counters[
            "deadman_stops"] >= 1  # fmt: skip
    finally:
        rig.close()


def test_an_estop_and_a_cut_arm_link_hold_the_hand_too(tmp_path):
    rig = Rig(tmp_path, "free")  # moves freely until stopped
    try:
        wait_for(lambda: rig.robot() == "moving" and rig.sawyer.commands, 120, "the rig moving")
        t0 = time.monotonic()
        rig.sawyer.estop()
        wait_for(lambda: rig.hand_held_since(t0), 10, "the hand held after the arm's e-stop")
        wait_for(lambda: rig.robot().startswith("holding: arm: the Sawyer is e-stopped"), 10,
                 lambda: f"the e-stop said; robot {rig.robot()!r}")  # fmt: skip
        rig.sawyer.release()
        wait_for(lambda: "not enabled" in rig.robot(), 10, lambda: f"not enabled: {rig.robot()!r}")
        rig.sawyer.enable()
        wait_for(lambda: rig.robot() == "moving", 30, "moving again, no restart")
        t1 = time.monotonic()
        rig.sawyer.cut()
        wait_for(lambda: rig.hand_held_since(t1), 10, "the hand held after the arm's link cut")
        wait_for(lambda: str(rig.pipeline.bridge_info().get("last_fault", "")).startswith(
            "arm: no /robot/joint_states"), 10, "the cut said")  # fmt: skip
        rig.sawyer.restore()
        wait_for(lambda: rig.robot() == "moving", 30, "moving again after the link came back")
        rig.server.unplug()  # the hand's link: the arm holds too
        wait_for(lambda: str(rig.pipeline.bridge_info().get("last_fault", "")).startswith("hand: "),
                 10, "the hand's lost link said")  # fmt: skip
        wait_for(lambda: not rig.sawyer.moving(), 10, "the arm held for the hand's lost link")
        sent = len(rig.sawyer.commands)
        rig.server.plug()
        wait_for(lambda: rig.robot() == "moving" and len(rig.sawyer.commands) > sent + 10, 30,
                 lambda: f"moving again after the hand's link; robot {rig.robot()!r}")  # fmt: skip
        counters = rig.pipeline.status["robot_bridge"].counters
        assert counters["robot_stops"] >= 1 and counters["link_losses"] >= 2
    finally:
        rig.close()
