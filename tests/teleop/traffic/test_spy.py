import json
import subprocess

import zenoh

from common.codec import encode, encoding_of
from common.messages import EmgFrame
from tests.conftest import teleop, wait_for


def test_spy_prints_decoded_messages_and_flags_bad_ones(router, session):
    proc = subprocess.Popen(
        teleop("spy", "teleop/**", "--connect", router, "--count", "2", "--duration", "20"),
        stdout=subprocess.PIPE,
        text=True,
    )
    pub = session.declare_publisher(
        "teleop/rig0/emg", encoding=zenoh.Encoding(encoding_of(EmgFrame))
    )
    wait_for(lambda: pub.matching_status.matching, 30, "the spy's subscriber")
    frame = EmgFrame(
        seq=1, stamp_ns=5, rate_hz=200, channels=8, samples=[[1] * 8] * 2, published_ns=6
    )
    pub.put(encode(frame))
    pub.put(b"\xc1")
    out, _ = proc.communicate(timeout=30)
    lines = [json.loads(line) for line in out.splitlines()]
    assert lines[0]["schema"] == "EmgFrame" and lines[0]["samples"] == [[1] * 8] * 2
    assert lines[1]["key"] == "teleop/rig0/emg" and "not msgpack" in lines[1]["error"]
