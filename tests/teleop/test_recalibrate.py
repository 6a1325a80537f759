"""The band put on again, as a user runs it: a short recording of the turned band, `teleop
train --update MODEL`, and the updated model file."""

import json
import subprocess

import pytest

from services.decoder.artifact import load_artifact
from services.decoder.methods.hybrid import HybridMethod
from tests.conftest import teleop

pytestmark = pytest.mark.slow


def run(*args, ok=True):
    res = subprocess.run(teleop(*args), capture_output=True, text=True, timeout=600)
    assert (res.returncode == 0) == ok, res.stdout + res.stderr
    return res


def test_train_update_finds_the_turn_and_records_what_it_updated(tmp_path):
    day1, short = tmp_path / "day1.mcap", tmp_path / "short.mcap"
    model, updated = tmp_path / "m.npz", tmp_path / "updated.npz"
    source = ("run", "emg_source", "--operator", "2", "--offline")
    run(*source, "--scenario", "training", "--minutes", "1", "--seed", "1", "--save", str(day1))
    run("train", str(day1), "--out", str(model))
    run(*source, "--scenario", "recalibration", "--band-turn", "-2", "--seed", "2",
        "--save", str(short))  # fmt: skip
    res = run("train", str(short), "--update", str(model), "--out", str(updated))
    assert "turned -2 electrodes" in res.stdout
    done = json.loads(res.stdout.strip().splitlines()[-2])
    assert done["rotation_electrodes"] == -2 and done["seconds"] == pytest.approx(15.0)
    assert done["model_digest"] == load_artifact(model, "hybrid")[0]["digest"]
    new = HybridMethod.load(updated)
    assert new.anchor_.rotation == -2 and new.updates_[0]["recording"] == str(short)
    # the update of an update keeps the history
    again = tmp_path / "again.npz"
    run("train", str(short), "--update", str(updated), "--out", str(again))
    history = HybridMethod.load(again).updates_
    assert len(history) == 2 and history[1]["model"] == str(updated)
    # what cannot be updated says why
    res = run("train", str(short), "--update", str(tmp_path / "none.npz"), "--out",
              str(again), ok=False)  # fmt: skip
    assert "does not exist" in res.stderr
    res = run("train", str(short), "--method", "pca", "--update", str(model), "--out",
              str(again), ok=False)  # fmt: skip
    assert "not 'pca'" in res.stderr
