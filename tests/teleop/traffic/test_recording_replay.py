"""`teleop replay FILE.mat`: a recording in NinaPro DB1's layout through the live pipeline
(router, robot_bridge, mapper, decoder, replay source as processes), every frame decoded."""

import json
import subprocess

import numpy as np
import pytest

from common.recording_files import ReadOptions, read_recording
from fakes.db1_file import db1_like
from teleop.traffic.recording_replay import masks, subset
from tests.conftest import free_port, teleop


def test_subset_keeps_the_chosen_repetitions_as_one_stream(tmp_path):
    rec = read_recording(db1_like(tmp_path / "S1.mat", movements=2, repetitions=3), ReadOptions())
    train, play = masks(rec, [1, 2], [3])
    part = subset(rec, play)
    assert len(part.emg) == play.sum() and part.signal == "amplitude"
    assert set(part.meta["repetitions"]) == {3}  # the rest after it belongs to it
    np.testing.assert_array_equal(np.diff(part.emg_stamp_ns), 10_000_000)
    np.testing.assert_allclose(part.glove_rad, rec.glove_at_emg()[play])
    with pytest.raises(ValueError, match=r"--reps \[9\]: the file's repetitions are \[1, 2, 3\]"):
        masks(rec, [1], [9])


@pytest.mark.slow
def test_a_db1_file_replays_through_the_pipeline_without_loss(tmp_path):
    path = db1_like(tmp_path / "S1_A1_E1.mat", movements=2, repetitions=3)
    out = tmp_path / "out"
    res = subprocess.run(
        teleop("replay", str(path), "--train-reps", "1,2", "--reps", "3", "--out", str(out),
               "--port", str(free_port())),
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    summary = json.loads((out / "replay_summary.json").read_text())
    rec = read_recording(path, ReadOptions())
    played = masks(rec, [1, 2], [3])[1].sum()  # one 100 Hz sample a frame
    assert summary["frames"]["published"] == summary["frames"]["decoded"] == played
    assert summary["frames"]["lost"] == 0 and summary["frames"]["applied"] > 0
    assert summary["replayed_s"] == pytest.approx((played - 1) / 100.0, abs=0.02)
    for axis in ("sigma", "epsilon"):  # this simple forearm is easy to follow
        assert summary["ratio_to_mean_predictor"][axis] < 0.7
    assert (out / "replay.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "OK: " in res.stdout
