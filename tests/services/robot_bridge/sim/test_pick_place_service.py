"""robot_bridge --scene pick_place over zenoh: commands in (as the mapper sends them: SDH
joints, wrist pose), trial events out on the task key and in the results file."""

import json
import queue
import time

import numpy as np
import pytest
import zenoh

from common.codec import decode_as, encode, encoding_of
from common.hand_model import load_hand
from common.keys import KeySpace
from common.messages import HandCommand, RobotState, TaskEvent
from common.subspace import SubspaceMap
from services.robot_bridge.sim.pick_place_scene import Layout
from services.robot_bridge.sim.sdh_hand import FINGERS, HAND_JOINTS
from tests.conftest import wait_for

SDH = SubspaceMap.for_hand(load_hand("sdh"))
KEYS = KeySpace()
PALM_DOWN = [1.0, 0.0, 0.0, 0.0]


class Operator:
    """Sends commands at 50 Hz and keeps the latest robot state (a scripted stand-in for the
    decoder and mapper)."""

    def __init__(self, session: zenoh.Session) -> None:
        self.pub = session.declare_publisher(
            KEYS.command, encoding=zenoh.Encoding(encoding_of(HandCommand))
        )
        self.state: RobotState | None = None
        self.events: queue.SimpleQueue = queue.SimpleQueue()
        session.declare_subscriber(
            KEYS.state,
            lambda s: setattr(self, "state", decode_as(s.payload.to_bytes(), RobotState)),
        )
        session.declare_subscriber(
            KEYS.task, lambda s: self.events.put(decode_as(s.payload.to_bytes(), TaskEvent))
        )
        self.seq = 0
        self.psi = [0.6, 0.7, 0.2]
        self.wrist = [0.05, -0.15, 0.8]

    def send(self, seconds: float) -> None:
        for _ in range(round(seconds * 50)):
            now = time.time_ns()
            q = SDH.from_subspace(np.array(self.psi))
            self.pub.put(
                encode(
                    HandCommand(
                        seq=self.seq, hand="schunk_sdh", joint_names=list(HAND_JOINTS),
                        positions_rad=q.tolist(), arm_position_m=list(self.wrist),
                        arm_orientation_xyzw=PALM_DOWN, source_seq=self.seq, source_stamp_ns=now,
                        subspace_published_ns=now, published_ns=now,
                    )
                )
            )  # fmt: skip
            self.seq += 1
            time.sleep(0.02)

    def stalled(self) -> int:
        return 0 if self.state is None else sum(self.state.stalled)


@pytest.mark.slow
def test_a_pick_and_place_trial_over_zenoh(router, session, spawn, tmp_path):
    results = tmp_path / "results.jsonl"
    bridge = spawn(
        "run", "robot_bridge", "--scene", "pick_place", "--objects", "can",
        "--results", str(results), "--connect", router,
    )  # fmt: skip
    op = Operator(session)
    wait_for(lambda: op.state is not None or bridge.poll() is not None, 30, "a robot state")
    assert op.state is not None, "no robot state"
    top = Layout().table_top_z_m
    op.send(3.0)
    op.wrist = [0.05, -0.15, top + 0.26]
    op.send(2.5)
    while op.stalled() < 2 and op.psi[1] > -0.5:
        op.psi[1] -= 0.006
        op.send(0.04)
    op.send(0.5)
    for wrist in ([0.05, -0.15, top + 0.40], [0.05, 0.13, top + 0.40], [0.05, 0.13, top + 0.27]):
        op.wrist = wrist
        op.send(2.5)
    op.psi = [0.6, 0.8, 0.1]
    op.send(1.5)
    op.wrist = [0.05, 0.13, top + 0.42]
    op.send(1.5)
    assert bridge.wait(15) == 0  # the only trial is over
    events = []
    while not op.events.empty():
        events.append(op.events.get())
    assert [e.kind for e in events] == ["trial_start", "picked", "placed"], events
    assert events[-1].done and events[-1].success and events[-1].tries == 1
    assert len(op.state.finger_names) == len(FINGERS)
    (line,) = results.read_text().splitlines()
    record = json.loads(line)
    assert record["object"] == "can" and record["success"] and record["tries"] == 1
    assert 5 < record["time_s"] < 30
