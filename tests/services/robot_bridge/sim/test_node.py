"""The robot bridge's node logic on an in-memory bus with a real pybullet simulation: the newest
command wins each tick (older ones counted as replaced), commands for joints the SDH lacks are
refused, and under --clock sim it steps exactly as far as the commands received allow."""

import json

import numpy as np
import pytest

from common.hand_model import load_hand
from common.messages import HandCommand, RobotState
from common.subspace import SubspaceMap
from services.robot_bridge.sim.node import BridgeNode, BridgeSettings
from services.robot_bridge.sim.objects import select
from services.robot_bridge.sim.pick_place_scene import Layout, PickPlaceScene
from services.robot_bridge.sim.pick_place_trials import PickPlaceTrials
from services.robot_bridge.sim.sdh_hand import SDH
from services.robot_bridge.sim.simulation import GANTRY, SdhSimulation, SimConfig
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
    # the runtime's queue keeps only the newest command waiting: the older two are replaced
    assert rt.counters["applied"] == 1 and rt.inbound.replaced == 2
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


def test_a_command_outside_the_joint_limits_is_refused(grasp_rig):
    rig, node = grasp_rig
    bad = command(0)
    bad.positions_rad[1] = 7.0  # f1_prox far beyond its limit
    rig.put(KEYS.command, bad)
    rig.settle()
    rig.advance(PERIOD_S)
    assert rig.runtimes[0].counters["rejected"] == 1 and node.applied == 0


def test_the_deadman_holds_the_grip_and_stops_the_arm_then_resumes(grasp_rig):
    rig, node = grasp_rig
    rt, sim = rig.runtimes[0], node.sim
    assert rt.info["robot"] == "idle: waiting for commands"
    moving = command(0)
    moving.arm_position_m = [0.05, -0.15, 0.95]  # far above: the gantry is still on its way
    rig.put(KEYS.command, moving)
    rig.advance(0.1)
    assert rt.info["robot"] == "moving" and rt.counters["deadman_stops"] == 0
    targets = sim.fingers.targets.copy()
    rig.advance(0.15)  # 0.25 s without a command: beyond the 0.2 s timeout
    assert rt.info["robot"] == "holding: no commands" and rt.counters["deadman_stops"] == 1
    held = sim.wrist_target.copy()
    assert held[2] < 0.95 - 0.01, "the arm target did not stop where the arm was"
    rig.advance(0.5)
    wrist = np.array([sim.p.getJointState(sim.hand, sim.joint_index[n])[0] for n in GANTRY])
    assert np.abs(wrist - held).max() < 0.01  # stopped, not on its way up
    assert np.array_equal(sim.fingers.targets, targets)  # the grip is kept
    rig.put(KEYS.command, command(1))
    rig.advance(PERIOD_S)
    assert rt.info["robot"] == "moving" and rt.counters["deadman_stops"] == 1
    assert list(sim.wrist_target) == [0.05, -0.15, 0.8]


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
