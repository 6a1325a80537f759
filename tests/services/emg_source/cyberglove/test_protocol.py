"""The CyberGlove source against a byte-level fake glove on a pseudo-terminal."""

import os
import threading
import tty

import numpy as np
import pytest

from common.codec import decode_any
from common.glove_calibration import GloveCalibration
from common.hand_model import load_hand
from services.emg_source.cyberglove.protocol import GloveProtocolError, parse_record
from tests.conftest import wait_for

HAND = load_hand("human_cyberglove22")


def test_parse_record_and_errors():
    raw = bytes(range(1, 23))
    np.testing.assert_array_equal(parse_record(b"G" + raw + b"\x00", 22), np.arange(1, 23))
    with pytest.raises(GloveProtocolError, match="expected 'G'"):
        parse_record(b"G" + raw, 22)
    with pytest.raises(GloveProtocolError, match="reserved"):
        parse_record(b"G" + b"\x00" * 22 + b"\x00", 22)


def test_default_calibration_spans_the_joint_limits():
    cal = GloveCalibration.default_for(HAND)
    np.testing.assert_allclose(cal.angles(np.full(22, 1)), HAND.lower_rad)
    np.testing.assert_allclose(cal.angles(np.full(22, 255)), HAND.upper_rad)


class FakeGlove:
    """Answers 'G' polls on the master side of a pty like a 22-sensor CyberGlove."""

    def __init__(self) -> None:
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.port = os.ttyname(slave)
        self.slave = slave
        self.polls = 0
        self.value = 1
        self.running = True
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self) -> None:
        try:
            while self.running:
                for byte in os.read(self.master, 64):
                    if byte == ord("G"):
                        self.polls += 1
                        if self.polls == 5:  # one corrupt record: the source must resync
                            os.write(self.master, b"G\x07\x07")
                            continue
                        self.value = min(255, self.value + 1)
                        os.write(self.master, b"G" + bytes([self.value] * 22) + b"\x00")
        except OSError:  # the test closed the pty
            return

    def close(self) -> None:
        self.running = False
        os.close(self.master)
        os.close(self.slave)
        self.thread.join(2)


@pytest.mark.slow
def test_glove_source_publishes_the_angles(router, session, spawn):
    glove = FakeGlove()
    got = []
    session.declare_subscriber(
        "teleop/rig0/glove", lambda s: got.append(decode_any(s.payload.to_bytes(), str(s.encoding)))
    )
    try:
        spawn(
            "run",
            "emg_source",
            "--source",
            "cyberglove",
            "--port",
            glove.port,
            "--hand",
            "human_cyberglove22",
            "--glove-rate-hz",
            "50",
            "--connect",
            router,
        )
        wait_for(lambda: len(got) >= 40, 20, "40 glove frames")
    finally:
        glove.close()
    assert len(got) >= 40
    cal = GloveCalibration.default_for(HAND)
    for msg in got:
        assert msg.layout == "human_cyberglove22" and len(msg.angles_rad) == 22
    values = [round(float(cal.offset[0] + msg.angles_rad[0] / cal.gain_rad[0])) for msg in got]
    assert values == sorted(values) and len(set(values)) == len(values)  # every record, in order
    assert [m.seq for m in got] == list(range(len(got)))
