"""The robot bridge's node logic on an in-memory bus with a real pybullet simulation: the newest
command wins each tick (older ones counted as superseded), commands for joints the SDH lacks are
refused, and under --clock sim it steps exactly as far as the commands received allow."""

import json

import numpy as np
import pytest

from common.hand_model import load_hand
from common.messages import HandCommand, RobotState
from common.subspace import SubspaceMap
from services.robot_bridge.node import BridgeNode, BridgeSettings
from services.robot_bridge.objects import select
from services.robot_bridge.pick_place_scene import Layout, PickPlaceScene
from services.robot_bridge.pick_place_trials import PickPlaceTrials
from services.robot_bridge.sdh_hand import SDH
from services.robot_bridge.sim import SdhSimulation, SimConfig
from tests.memory import KEYS, Rig

SDH_MAP = SubspaceMap.for_hand(load_hand("sdh"))
LATENCY_S = 0.015
PERIOD_S = 0.01


def command(seq, stamp_s=0.0, psi=(0.6, 0.7, 0.2), names=SDH.joint_names):
    q = SDH_MAP.from_subspace(np.array(psi)).tolist()
    return HandCommand(
        seq=seq, hand="schunk_sdh", joint_names=list(names), positions_rad=q,
        arm_position_m=[0.05, -0.15, 0.8], arm_orientation_xyzw=[1.0, 0, 0, 0],
        source_seq=seq, source_stamp_ns=round(stamp_s * 1e9), subspace_published_ns=0,
        published_ns=0,
    )  # fmt: skip


@pytest.fixture
def grasp_rig():
    rig = Rig()
    sim = SdhSimulation(SimConfig())
    node = BridgeNode(rig.runtime("robot_bridge"), sim, BridgeSettings())
    node.start()
    yield rig, node
    sim.close()


def test_the_newest_command_wins_each_tick(grasp_rig):
    rig, node = grasp_rig
    rt = rig.runtimes[0]
    states = rig.tap(KEYS.state)
    for seq in range(3):  # three commands arrive within one control period
        rig.put(KEYS.command, command(seq, psi=(0.1 * seq, 0.7, 0.2)))
    rig.settle()
    rig.advance(PERIOD_S)
    assert rt.counters["applied"] == 1 and rt.counters["superseded"] == 2
    assert node.last.seq == 2
    rig.advance(0.1)  # 10 more ticks, state at 50 Hz
    (first, *_), last = states.of(RobotState), states.of(RobotState)[-1]
    assert len(states.messages) == 5 and first.joint_names == list(SDH.joint_names)
    assert last.commands_applied == 1 and last.last_command_seq == 2
    assert last.finger_names == list(SDH.fingers)


def test_a_command_for_other_joints_is_refused(grasp_rig):
    rig, node = grasp_rig
    names = ("knuckle", "f1_prox", "f1_dist", "thumb_prox", "thumb_dist", "f2_prox", "f3_dist")
    rig.put(KEYS.command, command(0, names=names))
    rig.settle()
    rig.advance(PERIOD_S)
    assert rig.runtimes[0].counters["rejected"] == 1 and node.applied == 0


@pytest.mark.slow
def test_under_the_sim_clock_it_steps_as_far_as_the_commands_allow(tmp_path):
    rig = Rig()
    scene = PickPlaceScene(Layout())
    trials = PickPlaceTrials(scene, select("can"), 3.0)
    results = tmp_path / "results.jsonl"
    settings = BridgeSettings(sim_clock=True, latency_s=LATENCY_S, results=results)
    rt = rig.runtime("robot_bridge")
    try:
        BridgeNode(rt, scene, settings, trials).start()
        states = rig.tap(KEYS.state)
        rig.advance(0.6)  # before any command it repeats its state for late subscribers
        assert states.messages and states.messages[-1].stamp_ns == 0
        assert states.messages[-1].task.object == "can"
        for k in range(101):  # commands for 0 .. 1 s of simulated time, sent at once
            rig.put(KEYS.command, command(k, k * PERIOD_S))
        rig.advance(1.0)  # a second of wall time, less than --stall-timeout: no stepping on
        stamps = [s.stamp_ns for s in states.of(RobotState)]
        assert max(stamps) <= round((1.0 + LATENCY_S + 1e-6) * 1e9)
        assert max(stamps) >= round(0.98e9)
        last = states.messages[-1]
        # the 1.0 s command acts only at 1.015 s: the last applied is stamped 0.98-0.99 s; one
        # that falls due in the same 10 ms step as the next is superseded by it
        assert 0.98e9 - 1e3 <= last.last_command_source_stamp_ns <= 0.99e9 + 1e3
        assert 90 <= last.commands_applied <= 100 and rt.counters["clock_timeouts"] == 0
        for k in range(101, 400):  # up to 4 s: the 3 s limit ends the only trial, in sim time
            rig.put(KEYS.command, command(k, k * PERIOD_S))
        rig.advance(1.0)
        assert rt.stopped
        (line,) = results.read_text().splitlines()
        record = json.loads(line)
        assert not record["success"] and record["time_s"] == pytest.approx(3.0, abs=0.02)
    finally:
        scene.close()
