"""`teleop run emg_source --save F` writes as it goes: killed with SIGKILL, the file holds
everything it published but the last second or so."""

import os
import signal

from common.codec import decode_as
from common.keys import KeySpace
from common.mcap_file import CHUNK_S
from common.mcap_log import read_mcap
from common.messages import EmgFrame
from tests.conftest import wait_for

KEYS = KeySpace()


def test_a_killed_source_keeps_its_saved_session_but_the_last_second(
    router, session, spawn, tmp_path
):
    out = tmp_path / "live.mcap"
    stamps: list[int] = []
    session.declare_subscriber(
        KEYS.emg, lambda s: stamps.append(decode_as(s.payload.to_bytes(), EmgFrame).stamp_ns)
    )
    source = spawn(
        "run", "emg_source", "--scenario", "free", "--save", str(out), "--connect", router
    )
    wait_for(lambda: stamps and stamps[-1] - stamps[0] > 4e9, 60, "4 s of EMG never came")
    seen = stamps[-1]
    os.kill(source.pid, signal.SIGKILL)
    source.wait(10)
    frames = [m.message for m in read_mcap(out, notice=lambda _: None) if m.key == KEYS.emg]
    assert frames[-1].stamp_ns >= seen - CHUNK_S * 1e9 - 0.2e9  # 0.2 s: generated-ahead chunks
    saved = {f.stamp_ns for f in frames}
    assert all(t in saved for t in stamps if t <= frames[-1].stamp_ns)  # nothing missing before
    assert [f.seq for f in frames] == list(range(len(frames)))
