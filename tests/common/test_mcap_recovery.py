"""Recordings survive their recorder: a cut file reads up to its last chunk, a killed writer
loses at most the last second, `teleop recover` writes a finished copy, a full disk is a
message (a real tmpfs filled up)."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest
from mcap.reader import make_reader

from common.mcap_file import CHUNK_S, McapWriteError
from common.mcap_log import McapLog, McapLogError, read_mcap
from common.messages import EmgFrame
from common.recording_files import ReadOptions, read_recording
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import teleop

EMG = "teleop/rig0/emg"


def frame(i: int) -> EmgFrame:
    t = 10**18 + i * 10_000_000
    return EmgFrame(
        seq=i, stamp_ns=t, rate_hz=200, channels=8, samples=[[i % 100] * 8] * 2, published_ns=t
    )


@pytest.fixture(scope="module")
def session_file(tmp_path_factory, human):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=2)
    return rec, rec.save(tmp_path_factory.mktemp("rec") / "session.mcap")


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.95])
def test_a_cut_file_reads_up_to_its_last_chunk_and_says_so(session_file, tmp_path, fraction):
    rec, path = session_file
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(fraction * len(data))])
    notes = []
    times = [m.log_time_ns for m in read_mcap(cut, notice=notes.append)]
    assert len(notes) == 1 and "recovered" in notes[0] and "ends inside a chunk" in notes[0]
    assert times == sorted(times)
    back = read_recording(cut, ReadOptions())  # what train, evaluate and replay read
    assert fraction * rec.duration_s - 1.5 * CHUNK_S < back.duration_s <= rec.duration_s
    assert (back.emg == rec.emg[: len(back.emg)]).all()  # what came back is the same data


def test_a_killed_writer_loses_at_most_the_last_second(tmp_path):
    path = tmp_path / "killed.mcap"
    writer = textwrap.dedent(f"""
        import sys
        from common.mcap_log import McapLog
        from tests.common.test_mcap_recovery import frame, EMG
        log = McapLog({str(path)!r})
        i = 0
        while True:
            log.write_message(EMG, frame(i), frame(i).stamp_ns)
            if i % 50 == 0:
                print(frame(i).stamp_ns, flush=True)  # written: its log time
            i += 1
    """)
    proc = subprocess.Popen([sys.executable, "-c", writer], stdout=subprocess.PIPE, text=True)
    try:
        first = int(proc.stdout.readline())
        while (last := int(proc.stdout.readline())) - first < 5e9:
            pass
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait(10)
    kept = [m.log_time_ns for m in read_mcap(path, notice=lambda _: None)]
    assert kept[0] == first and kept[-1] >= last - CHUNK_S * 1e9


def test_teleop_recover_writes_a_finished_indexed_copy(session_file, tmp_path):
    _, path = session_file
    cut, clean = tmp_path / "cut.mcap", tmp_path / "clean.mcap"
    cut.write_bytes(path.read_bytes()[: int(0.5 * path.stat().st_size)])
    done = subprocess.run(teleop("recover", str(cut), str(clean)), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "recovered" in done.stdout and "indexed" in done.stdout
    with clean.open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert reader.get_header().profile == "teleop"
        assert {m.name for m in reader.iter_metadata()} == {"teleop"}
    recovered = list(read_mcap(cut, notice=lambda _: None))
    assert summary.statistics.message_count == len(recovered)
    again = list(read_mcap(clean, notice=pytest.fail))  # finished: no notice
    assert [(m.key, m.log_time_ns, m.payload) for m in again] == [
        (m.key, m.log_time_ns, m.payload) for m in recovered
    ]
    for args, said in (
        ((str(cut), str(clean)), "exists (--force overwrites it)"),
        ((str(cut), str(cut)), "another file than INPUT"),
        ((str(tmp_path / "none.mcap"), str(clean)), "does not exist"),
        ((__file__, str(tmp_path / "x.mcap")), "not an MCAP file"),
    ):
        bad = subprocess.run(teleop("recover", *args), capture_output=True, text=True)
        assert bad.returncode != 0 and said in bad.stderr, bad.stderr


def test_a_file_with_nothing_readable_is_refused_by_name(tmp_path):
    path = tmp_path / "junk.mcap"
    path.write_bytes(b"\x89MCAP0\r\n" + b"\xff" * 40)
    with pytest.raises(McapLogError, match="junk.mcap is not a readable MCAP file"):
        list(read_mcap(path, notice=lambda _: None))


def test_a_full_disk_stops_the_file_with_a_message_and_keeps_it_readable(small_disk):
    path = small_disk / "full.mcap"
    log = McapLog(path)
    with pytest.raises(McapWriteError) as failed:
        for i in range(200_000):
            log.write_message(EMG, frame(i), frame(i).stamp_ns)
    said = str(failed.value)
    assert "No space left on device" in said and "teleop recover" in said, said
    with pytest.raises(McapWriteError):
        log.write_message(EMG, frame(0), 1)  # it stays stopped
    log.close()  # nothing more is written, and no new error
    kept = list(read_mcap(path, notice=lambda _: None))
    assert len(kept) > 1000 and kept[-1].message.seq == len(kept) - 1
