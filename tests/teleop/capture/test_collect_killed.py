"""`teleop collect` killed with SIGKILL at 20 random moments: every file reads (as `teleop
train` reads it), says what it recovered, and keeps all but at most the last second."""

import os
import random
import signal
import subprocess
import time

import pytest

from common.mcap_file import CHUNK_S
from common.mcap_log import read_mcap
from common.recording_files import load_recording
from tests.conftest import teleop

pytestmark = [pytest.mark.realtime, pytest.mark.slow]
KILLS = 20
DRAIN_S = 0.1  # collect writes what arrived every 50 ms


def test_a_collection_killed_at_any_moment_loses_at_most_the_last_second(router, spawn, tmp_path):
    spawn("run", "emg_source", "--scenario", "prompted", "--connect", router)
    moments = random.Random(7).sample([0.25 * k for k in range(1, 25)], KILLS)  # 0.25-6 s
    for n, after_s in enumerate(moments):
        out = tmp_path / f"killed{n}.mcap"
        proc = subprocess.Popen(
            teleop("collect", "--out", str(out), "--minutes", "1", "--connect", router),
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip
        try:
            while "Recording to" not in proc.stdout.readline():
                assert proc.poll() is None, f"collect {n} ended before recording"
            time.sleep(after_s)
            killed_ns = time.time_ns()
            os.kill(proc.pid, signal.SIGKILL)
        finally:
            proc.kill()
            proc.wait(10)
        notes = []
        emg = [m for m in read_mcap(out, notice=notes.append) if m.key.endswith("/emg")]
        assert len(notes) == 1 and "recovered" in notes[0], (n, notes)
        if not emg:  # killed before its first second was written: it had no more to lose
            assert after_s <= CHUNK_S + DRAIN_S, (n, after_s)
            continue
        lost_s = (killed_ns - emg[-1].log_time_ns) / 1e9
        assert lost_s <= CHUNK_S + DRAIN_S, (n, after_s, lost_s)
        rec = load_recording(out)
        assert rec.duration_s >= after_s - CHUNK_S - DRAIN_S, (n, after_s, rec.duration_s)
