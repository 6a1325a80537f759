"""Replaying recordings through zenoh: real Myo CSV data at 200 Hz, NinaPro files, errors."""

import subprocess
import time

import numpy as np
import pytest
import scipy.io

from common.codec import decode_any
from common.messages import EmgFrame, GloveFrame
from common.recording import RecordingError
from common.recording_files import load_recording
from tests.conftest import teleop, wait_for

pytestmark = pytest.mark.realtime


def collect(session, key, into):
    session.declare_subscriber(
        key,
        lambda s: into.append(
            (time.monotonic(), decode_any(s.payload.to_bytes(), str(s.encoding)))
        ),
    )


@pytest.mark.slow
def test_libemg_folder_replays_every_sample_in_order_at_its_rate(
    router, session, spawn, libemg_dir
):
    """At --speed 4 (to keep the suite fast) frames arrive and are stamped at 4 x 200 Hz."""
    rec = load_recording(libemg_dir)
    got: list[tuple[float, EmgFrame]] = []
    collect(session, "teleop/rig0/emg", got)  # the replay waits for a subscriber
    src = spawn(
        "run",
        "emg_source",
        "--source",
        "replay",
        "--file",
        str(libemg_dir),
        "--speed",
        "4",
        "--connect",
        router,
    )
    assert src.wait(120) == 0
    wait_for(lambda: sum(len(f.samples) for _, f in got) >= len(rec.emg))
    samples = np.array([row for _, f in got for row in f.samples], np.int8)
    np.testing.assert_array_equal(samples, rec.emg)  # every sample, in order
    assert [f.seq for _, f in got] == list(range(len(got)))
    arrival = np.array([t for t, _ in got])
    rate = (len(samples) - len(got[0][1].samples)) / (arrival[-1] - arrival[0])
    assert abs(rate / (4 * 200.0) - 1) < 0.15, rate  # arrival pace: slower on a busy machine
    stamps = np.array([f.stamp_ns for _, f in got])
    assert np.allclose(np.diff(stamps), 10_000_000 / 4, atol=1)  # the sped-up source clock


def test_ninapro_file_with_glove_and_labels(router, session, spawn, tmp_path):
    n = 600
    rng = np.random.default_rng(0)
    stim = np.repeat([0, 3, 0], n // 3)[:, None]
    scipy.io.savemat(
        tmp_path / "S1_E1_A1.mat",
        {
            "emg": rng.integers(-100, 100, size=(n, 16)).astype(float),
            "glove": rng.uniform(0, 90, size=(n, 22)),
            "restimulus": stim,
            "rerepetition": np.ones((n, 1)),
        },
    )
    rec = load_recording(tmp_path / "S1_E1_A1.mat")
    assert rec.emg.shape == (n, 16) and rec.label_names == ("rest", "stimulus_3")
    assert rec.glove_rad.shape == (n, 22) and (rec.labels == 1).sum() == n // 3
    emg, glove = [], []
    collect(session, "teleop/rig0/emg", emg)
    collect(session, "teleop/rig0/glove", glove)
    src = spawn(
        "run",
        "emg_source",
        "--source",
        "replay",
        "--file",
        str(tmp_path / "S1_E1_A1.mat"),
        "--speed",
        "0",
        "--connect",
        router,
    )
    assert src.wait(60) == 0
    wait_for(lambda: sum(len(f.samples) for _, f in emg) >= n and len(glove) >= n)
    assert sum(len(f.samples) for _, f in emg) == n and emg[0][1].channels == 16
    assert len(glove) == n and isinstance(glove[0][1], GloveFrame)


def test_bad_files_give_clear_errors(tmp_path):
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("1,2,x\n")
    big = tmp_path / "big.csv"
    big.write_text("1,2,300\n")
    mat = tmp_path / "noemg.mat"
    scipy.io.savemat(mat, {"glove": np.zeros((3, 22))})
    broken = tmp_path / "broken.mat"
    broken.write_bytes(b"MATLAB nonsense")
    for path, message in [
        (tmp_path / "missing.mcap", "does not exist"),
        (bad_csv, "not a CSV of numbers"),
        (big, "3 columns per row, expected 8"),
        (mat, "no 'emg' field"),
        (broken, "not a MATLAB file"),
        (tmp_path, "no files named R_<rep>_C_<class>_EMG.csv"),
    ]:
        with pytest.raises(RecordingError, match=message):
            load_recording(path)
    res = subprocess.run(
        teleop("run", "emg_source", "--source", "replay", "--file", str(bad_csv)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "not a CSV of numbers" in res.stderr
    res = subprocess.run(
        teleop("run", "emg_source", "--source", "replay"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "needs --file" in res.stderr
