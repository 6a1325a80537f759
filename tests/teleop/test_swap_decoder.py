"""Replace a running decoder with another method's while mapper and robot bridge keep running."""

import signal
import threading
import time

import numpy as np
import pytest

from common.codec import decode_any
from common.hand_model import load_hand
from common.messages import RobotState, SubspacePoint
from common.method_registry import method_class
from common.subspace import SubspaceMap
from tests.conftest import wait_for
from tests.services.decoder.methods.test_base import PLUGIN

pytestmark = pytest.mark.realtime

TARGET_PSI = [0.5, 0.3, 0.6]


@pytest.mark.slow
def test_the_hand_follows_the_new_decoder_within_a_second(router, session, spawn, tmp_path):
    model = tmp_path / "constant.npz"
    method_class(PLUGIN)().fit(np.zeros((4, 8)), np.tile(TARGET_PSI, (4, 1))).save(model)
    psis: list[tuple[float, SubspacePoint]] = []
    states: list[tuple[float, RobotState]] = []
    lock = threading.Lock()

    def keep(into):
        def on(s):
            with lock:
                into.append((time.monotonic(), decode_any(s.payload.to_bytes(), str(s.encoding))))

        return on

    session.declare_subscriber("teleop/rig0/subspace", keep(psis))
    session.declare_subscriber("teleop/rig0/state", keep(states))
    bridge = spawn("run", "robot_bridge", "--connect", router)
    mapper = spawn("run", "mapper", "--connect", router)
    old = spawn("run", "decoder", "--method", "glove", "--connect", router, "--instance", "old")
    spawn("run", "emg_source", "--connect", router)  # free motion: EMG and glove

    def applied(method: str) -> bool:
        with lock:
            stamps = {p.source_stamp_ns for _, p in psis if p.method == method}
            return any(s.last_command_source_stamp_ns in stamps for _, s in states)

    wait_for(lambda: applied("glove"), 60, "the robot following the glove decoder")
    old.send_signal(signal.SIGINT)
    assert old.wait(15) == 0
    spawn(
        "run",
        "decoder",
        "--method",
        PLUGIN,
        "--model",
        str(model),
        "--trust",
        "--connect",
        router,
        "--instance",
        "new",
    )
    sdh = SubspaceMap.for_hand(load_hand("schunk_sdh"))
    target = sdh.from_subspace(np.array(TARGET_PSI))

    def settled() -> bool:
        if not applied("constant"):
            return False
        with lock:
            return np.allclose(states[-1][1].positions_rad, target, atol=0.05)

    wait_for(settled, 60, "the hand to reach the new decoder's pose")
    assert bridge.poll() is None and mapper.poll() is None  # nothing else restarted

    with lock:
        first_new = next(t for t, p in psis if p.method == "constant")
        new_stamps = {p.source_stamp_ns for _, p in psis if p.method == "constant"}
        followed = next(t for t, s in states if s.last_command_source_stamp_ns in new_stamps)
        final = states[-1][1]
    assert followed - first_new < 1.0
    np.testing.assert_allclose(final.positions_rad, target, atol=0.05)
