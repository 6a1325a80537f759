"""robot_bridge --clock sim over zenoh: it steps exactly as far as the commands received allow,
faster than real time, with simulation-time stamps, and scores the time limit in simulated
time."""

import json
import time

import numpy as np
import pytest
import zenoh

from common.codec import decode_as, encode, encoding_of
from common.hand_model import load_hand
from common.keys import KeySpace
from common.messages import HandCommand, RobotState
from common.subspace import SubspaceMap
from services.robot_bridge.sdh_hand import HAND_JOINTS

SDH = SubspaceMap.for_hand(load_hand("sdh"))
KEYS = KeySpace()
LATENCY_S = 0.015
PERIOD_S = 0.01


def command(seq: int, stamp_s: float) -> bytes:
    q = SDH.from_subspace(np.array([0.6, 0.7, 0.2])).tolist()
    return encode(
        HandCommand(
            seq=seq, hand="schunk_sdh", joint_names=list(HAND_JOINTS), positions_rad=q,
            arm_position_m=[0.05, -0.15, 0.8], arm_orientation_xyzw=[1.0, 0, 0, 0],
            source_seq=seq, source_stamp_ns=round(stamp_s * 1e9), subspace_published_ns=0,
            published_ns=time.time_ns(),
        )
    )  # fmt: skip


def wait_for(pred, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        assert time.monotonic() < deadline, what
        time.sleep(0.02)


@pytest.mark.slow
def test_the_bridge_steps_as_far_as_the_commands_allow(router, session, spawn, tmp_path):
    results = tmp_path / "results.jsonl"
    bridge = spawn(
        "run", "robot_bridge", "--scene", "pick_place", "--objects", "can", "--clock", "sim",
        "--latency", str(LATENCY_S), "--trial-timeout", "3", "--results", str(results),
        "--congestion", "block", "--connect", router,
    )  # fmt: skip
    states: list[RobotState] = []
    session.declare_subscriber(
        KEYS.state, lambda s: states.append(decode_as(s.payload.to_bytes(), RobotState))
    )
    wait_for(lambda: states, 30, "no state from the bridge before any command")
    assert states[-1].stamp_ns == 0 and states[-1].task.object == "can"
    pub = session.declare_publisher(
        KEYS.command,
        encoding=zenoh.Encoding(encoding_of(HandCommand)),
        congestion_control=zenoh.CongestionControl.BLOCK,
    )
    for k in range(101):  # commands for 0 .. 1 s of simulated time, sent at once
        pub.put(command(k, k * PERIOD_S))
    limit_ns = round((1.0 + LATENCY_S + 1e-6) * 1e9)
    wait_for(lambda: states[-1].stamp_ns >= round(0.98e9), 20, "the simulation did not advance")
    time.sleep(1.0)  # it waits for commands: it does not step on
    assert max(s.stamp_ns for s in states) <= limit_ns
    # the 1.0 s command acts only at 1.015 s: the last one applied is stamped 0.98-0.99 s; a
    # command that falls due in the same 10 ms step as the next one is superseded by it
    assert 0.98e9 - 1e3 <= states[-1].last_command_source_stamp_ns <= 0.99e9 + 1e3
    assert 90 <= states[-1].commands_applied <= 100
    assert states[-1].task.wrist_position_m is not None
    for k in range(101, 400):  # up to 4 s: the 3 s time limit ends the only trial (simulated time)
        pub.put(command(k, k * PERIOD_S))
    assert bridge.wait(30) == 0
    (line,) = results.read_text().splitlines()
    record = json.loads(line)
    assert not record["success"] and record["time_s"] == pytest.approx(3.0, abs=0.02)
