"""`teleop demo` grasps while 10,000 malformed payloads a key are thrown at the keys its
services subscribe to (the issue's own trial: before, the junk crowded out the valid traffic
and the grasp failed). The services count every one of them and the grasp succeeds."""

import json
import time

import pytest
import zenoh

from common.messages import GloveFrame, HandCommand, RobotState, SubspacePoint, TrackerPose
from common.session import client_config
from tests.conftest import free_port, teleop, wait_for
from tests.fuzz_payloads import Fuzzer
from tests.teleop.test_multi_host import Running

pytestmark = [pytest.mark.realtime, pytest.mark.slow]
BAD_PER_KEY = 10_000
KEYS = {"glove": GloveFrame, "tracker": TrackerPose, "subspace": SubspacePoint,
        "command": HandCommand, "state": RobotState}  # fmt: skip


def test_the_demo_grasps_through_a_flood_of_junk(tmp_path):
    port = free_port()
    demo = Running(teleop("demo", "--method", "glove", "--out", str(tmp_path), "--port", str(port)))
    lines = demo.lines
    session = None
    try:
        fuzzers = {k: Fuzzer(cls, seed) for seed, (k, cls) in enumerate(KEYS.items())}
        junk = [(f"teleop/rig0/{topic}", *fuzzer.one()[:2])
                for _ in range(BAD_PER_KEY) for topic, fuzzer in fuzzers.items()]  # fmt: skip
        wait_for(lambda: any("[4/4]" in line for line in lines), 90, "the operator to start")
        session = zenoh.open(client_config([f"tcp/127.0.0.1:{port}"]))
        block = zenoh.CongestionControl.BLOCK
        t0 = time.monotonic()
        for key, payload, encoding in junk:
            session.put(key, payload, encoding=encoding or None, congestion_control=block)
        print(f"{len(KEYS) * BAD_PER_KEY} payloads in {time.monotonic() - t0:.1f} s")
        assert demo.proc.poll() is None, "the grasp was over before the junk was"
        assert demo.proc.wait(120) == 0, "".join(lines[-20:])
    finally:
        if session is not None:
            session.close()
        demo.stop()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"], summary
    # the glove decoder reads the glove; the mapper psi, tracker and state; the bridge commands
    assert summary["rejected"] == {"decoder": BAD_PER_KEY, "mapper": 3 * BAD_PER_KEY,
                                   "robot_bridge": BAD_PER_KEY, "emg_source": 0}  # fmt: skip
