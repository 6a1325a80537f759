"""Dataglove control end to end: glove -> decoder --method glove -> mapper -> pybullet SDH."""

import threading
import time

import numpy as np
import pytest

from common.codec import decode_any
from common.messages import RobotState, SubspacePoint
from tests.conftest import wait_for

# it checks what the hand did, not when: it runs beside the other tests, not in the real-time pass

PROX = ("f1_prox", "thumb_prox", "f2_prox")


@pytest.mark.slow
def test_the_robot_hand_closes_when_the_operators_hand_closes(router, session, spawn):
    states: list[tuple[float, RobotState]] = []
    psis: list[SubspacePoint] = []
    lock = threading.Lock()

    def on_state(sample):
        with lock:
            states.append(
                (time.monotonic(), decode_any(sample.payload.to_bytes(), str(sample.encoding)))
            )

    session.declare_subscriber("teleop/rig0/state", on_state)
    session.declare_subscriber(
        "teleop/rig0/subspace",
        lambda s: psis.append(decode_any(s.payload.to_bytes(), str(s.encoding))),
    )
    alive = set()
    session.liveliness().declare_subscriber(
        "teleop/rig0/alive/**", lambda s: alive.add(str(s.key_expr).split("/")[-2]), history=True
    )
    spawn("run", "robot_bridge", "--connect", router)
    spawn("run", "mapper", "--hand", "schunk_sdh", "--connect", router)
    spawn("run", "decoder", "--method", "glove", "--connect", router)
    wait_for(lambda: {"robot_bridge", "mapper", "decoder"} <= alive, 60, "the three services")
    began = time.monotonic()
    source = spawn(
        "run", "emg_source", "--scenario", "close", "--glove-rate-hz", "100", "--connect", router
    )
    assert source.wait(30) == 0
    ended = time.monotonic()

    def after_end() -> int:  # robot states that came after the operator stopped
        with lock:
            return sum(t > ended for t, _ in states)

    wait_for(lambda: after_end() >= 25, 30, "half a second of robot states after the end")
    with lock:  # from the operator's start: the wait for the services varies with the load
        timeline = [(t, st) for t, st in states if t >= began]
    idx = [timeline[0][1].joint_names.index(j) for j in PROX]

    # what the hand did, not when: a busy machine delays every hop
    prox = np.array([np.array(s.positions_rad)[idx] for _, s in timeline])
    first_half = prox[: len(prox) // 2]
    open_q = first_half[np.argmin(first_half.mean(axis=1))]  # the most open it got early on
    closed_q = prox[-1]  # after the operator's fist
    assert np.all(open_q < np.radians(-40))  # open hand: fingers turned out
    assert np.all(closed_q > open_q + np.radians(60))  # fist: fingers closed in
    assert {p.method for p in psis} == {"glove"}
    sigma = [p.psi[1] for p in psis]
    assert max(sigma[: len(sigma) // 3]) > 0.5 and sigma[-1] < 0.0  # open, then a fist
