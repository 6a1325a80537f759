import json
import subprocess
import time

import zenoh

from common.codec import encode, encoding_of
from common.messages import EmgFrame
from tests.conftest import teleop


def test_spy_prints_decoded_messages_and_flags_bad_ones(router, session):
    proc = subprocess.Popen(
        teleop("spy", "teleop/**", "--connect", router, "--count", "2", "--duration", "20"),
        stdout=subprocess.PIPE,
        text=True,
    )
    time.sleep(2.0)
    frame = EmgFrame(
        seq=1, stamp_ns=5, rate_hz=200, channels=8, samples=[[1] * 8] * 2, published_ns=6
    )
    enc = zenoh.Encoding(encoding_of(EmgFrame))
    session.put("teleop/rig0/emg", encode(frame), encoding=enc)
    time.sleep(0.2)
    session.put("teleop/rig0/emg", b"\xc1", encoding=enc)
    out, _ = proc.communicate(timeout=30)
    lines = [json.loads(line) for line in out.splitlines()]
    assert lines[0]["schema"] == "EmgFrame" and lines[0]["samples"] == [[1] * 8] * 2
    assert lines[1]["key"] == "teleop/rig0/emg" and "not msgpack" in lines[1]["error"]
