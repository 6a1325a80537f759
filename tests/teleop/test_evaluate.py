"""`teleop evaluate`: Table II on real CSV recordings and on synthetic sessions."""

import json
import subprocess

import pytest

from services.emg_source.scenarios import pose_training, training_protocol
from services.emg_source.session_file import record_synthetic
from tests.conftest import teleop


def run(*args):
    return subprocess.run(teleop("evaluate", *args), capture_output=True, text=True, timeout=600)


def test_libemg_classification_part(libemg_dir, tmp_path):
    out = tmp_path / "table.json"
    res = run(
        "--train",
        str(libemg_dir),
        "--train-reps",
        "0,1,2",
        "--test-reps",
        "3",
        "--classes",
        "rest=2,spread=1,contraction=0",
        "--json",
        str(out),
    )
    assert res.returncode == 0, res.stderr
    table = json.loads(out.read_text())
    rows = table["classification"]["method1"]
    assert rows["RF"] >= 0.9 and rows["RF"] > rows["majority class"] + 0.3
    assert rows["SVM"] > rows["majority class"] + 0.3
    assert table["regression"] == {}
    assert any("no glove" in n for n in table["notices"])
    assert "Table II" in res.stdout and "fitting RF" in res.stdout


@pytest.mark.slow
def test_synthetic_sessions_full_table_beats_baselines(human, tmp_path):
    paths = []  # per seed: a Method 1 session, then a Method 4 session
    for seed in (41, 42, 43):
        for name, script in (("m1", training_protocol(minutes=1.0)), ("m4", pose_training(2.0))):
            rec = record_synthetic(human, script, seed=seed)
            paths.append(str(rec.save(tmp_path / f"{name}_{seed}.mcap")))
    out = tmp_path / "t.json"
    small = ["--set", "n_trees=30", "--set", "krr_max_samples=600", "--set", "cv_folds=3"]
    res = run("--train", *paths[:2], "--test", *paths[2:], "--json", str(out), *small)
    assert res.returncode == 0, res.stderr
    table = json.loads(out.read_text())
    for target in ("method1", "method2"):
        rows = table["regression"][target]
        base = rows.pop("mean predictor")
        assert set(rows) == {"KRR", "NMF+LR", "LS"}
        for name, scores in rows.items():
            for col, value in scores.items():
                assert value < 0.75 * base[col], (target, name, col, value, base[col])
    for cname in ("method1", "method4"):
        rows = table["classification"][cname]
        base = rows["majority class"]
        for name in ("RF", "SVM"):  # at least half way from the majority class to perfect
            assert rows[name] - base > 0.5 * (1 - base), (cname, rows)
    assert not table["notices"]
    assert all(v >= 0 for v in table["fit_time_s"].values())


def test_bad_arguments(tmp_path, libemg_dir):
    res = run("--train", str(libemg_dir), "--train-reps", "0", "--test-reps", "9")
    assert res.returncode != 0 and "no files of repetitions [9]" in res.stderr
    res = run(
        "--train", str(libemg_dir), "--classes", "rest", "--test-reps", "3", "--train-reps", "0"
    )
    assert res.returncode != 0 and "NAME=NUMBER" in res.stderr
    res = run("--train", str(libemg_dir), "--test-reps", "3", "--set", "n_tres=3")
    assert res.returncode != 0 and "--set 'n_tres=3'" in res.stderr and "n_trees" in res.stderr


def test_train_a_gesture_only_model_on_the_real_csv_recordings(libemg_dir, tmp_path):
    from services.decoder.methods.base import load_method

    out = tmp_path / "lib.npz"
    res = subprocess.run(
        teleop(
            "train",
            str(libemg_dir),
            "--classes",
            "rest=2,spread=1,contraction=0",
            "--out",
            str(out),
        ),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "gesture-only" in res.stdout and "fitted in" in res.stdout
    method = load_method(out, "hybrid")
    assert set(method.summary_["class_counts"]) >= {"normal", "spread", "contraction"}
    assert method.summary_["gesture_only"] is True
