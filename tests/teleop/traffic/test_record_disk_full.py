"""`teleop record` on a disk that fills up (a real 256 KiB tmpfs): it says so, stops, exits
non-zero and leaves a readable file; the pipeline it recorded keeps running."""

import subprocess
from collections import Counter

from common.keys import KeySpace
from common.mcap_log import read_mcap
from common.messages import EmgFrame
from tests.conftest import teleop, wait_for

KEYS = KeySpace()


def test_a_full_disk_stops_the_recorder_not_the_pipeline(router, session, spawn, small_disk):
    seen = Counter()
    session.declare_subscriber(KEYS.emg, lambda s: seen.update(["emg"]))
    source = spawn("run", "emg_source", "--scenario", "free", "--connect", router)
    wait_for(lambda: seen["emg"] > 0, 60, "the emg_source never published")
    out = small_disk / "session.mcap"
    recorder = subprocess.run(
        teleop("record", str(out), "--raw", "--connect", router),
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert recorder.returncode == 1, recorder.stdout + recorder.stderr
    assert "No space left on device" in recorder.stderr, recorder.stderr
    assert "teleop recover" in recorder.stderr and "Traceback" not in recorder.stderr
    frames = [m.message for m in read_mcap(out, notice=lambda _: None) if m.key == KEYS.emg]
    assert len(frames) > 100 and all(isinstance(f, EmgFrame) for f in frames)
    assert [f.seq for f in frames] == list(range(frames[0].seq, frames[0].seq + len(frames)))
    before = seen["emg"]
    wait_for(lambda: seen["emg"] > before + 50, 60, "the pipeline stopped with the recorder")
    assert source.poll() is None
