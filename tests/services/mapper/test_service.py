"""The mapper as a user starts it: in front of an SDH bridge, a Barrett hand model is refused at
start-up with a clear message, over a real router."""

import subprocess

from common.keys import KeySpace
from tests.conftest import teleop, wait_for


def test_a_mapper_for_another_hand_is_refused_at_start_up(router, session, spawn):
    spawn("run", "robot_bridge", "--connect", router)
    keys = KeySpace()
    wait_for(
        lambda: any(r.ok for r in session.liveliness().get(keys.alive_of("robot_bridge"))),
        60,
        "the robot bridge",
    )
    res = subprocess.run(
        teleop("run", "mapper", "--hand", "barrett_bh8_282", "--connect", router),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 1, res.stderr
    assert "barrett_bh8_282" in res.stderr and "drives" in res.stderr
    assert "knuckle" in res.stderr and "--hand" in res.stderr
