"""`teleop evaluate`: Table II on real CSV recordings and on synthetic sessions."""

import json
import shutil
import subprocess

import numpy as np
import pytest
from sklearn.ensemble import RandomForestClassifier

from services.decoder.learner_params import LearnerParams
from services.emg_source.simulated_operator.scenarios import pose_training, training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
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
        "--paper",  # repetition 3 finds the band turned: the envelope with every rotation
        # holds it (TDPSD with rotations: 0.75)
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
    assert "ETA" in res.stdout and "RF confusion" in res.stdout
    confusion = table["confusion"]["method1"]
    assert confusion["classes"] == ["normal", "spread", "contraction"]
    counts = np.array(confusion["matrices"]["RF"])
    assert counts.shape == (3, 3) and np.isclose(np.trace(counts) / counts.sum(), rows["RF"], 0.02)


SPLITS = [("0", "1,2,3"), ("1", "2,3"), ("2", "3")]  # one session -> the later ones
CLASSES = {2: "normal", 1: "spread", 0: "contraction"}


def plain_baseline(folder, train_rep: int, test_reps: list[int], skip: int) -> float:
    """MAV on 200 ms windows, scikit-learn's default forest, no augmentation: written here
    with numpy alone, scored from sample ``skip`` of each file on, per test repetition."""

    def windows(rep):
        xs, ys = [], []
        for cls, name in CLASSES.items():
            emg = np.abs(np.loadtxt(folder / f"R_{rep}_C_{cls}_EMG.csv", delimiter=","))
            ends = np.arange(skip, len(emg))
            xs.append(np.stack([emg[e - 39 : e + 1].mean(axis=0) for e in ends]))
            ys += [name] * len(ends)
        return np.concatenate(xs), np.array(ys)

    forest = RandomForestClassifier(random_state=0).fit(*windows(train_rep))
    return float(np.mean([(forest.predict(x) == y).mean() for x, y in map(windows, test_reps)]))


@pytest.mark.slow
def test_beats_a_plain_mav_forest_on_later_real_sessions(libemg_dir, tmp_path):
    """On the real recordings, trained on one session and tested on the later ones (the band
    turned between them), the classifiers that learn the band's rotations beat a MAV + random
    forest baseline scored on the same samples: the default features with ``--rotations on``
    on average, the paper's envelope with its rotations in every split; the baseline evaluate
    reports is the same as one written independently."""
    ours, base, rf_off, paper = [], [], [], []
    for train, test in SPLITS:
        tables = {}
        for mode in (("--rotations", "on"), ("--rotations", "off"), ("--paper",)):
            out = tmp_path / f"t{train}{mode[-1]}.json"
            res = run(
                "--train", str(libemg_dir), "--train-reps", train, "--test-reps", test,
                "--classes", "rest=2,spread=1,contraction=0", *mode, "--json", str(out),
            )  # fmt: skip
            assert res.returncode == 0, res.stderr
            tables[mode[-1]] = json.loads(out.read_text())["classification"]["method1"]
        rows = tables["on"]
        independent = plain_baseline(libemg_dir, int(train), [int(r) for r in test.split(",")], 100)
        assert abs(rows["MAV 200 ms + RF"] - independent) < 0.02, (rows, independent)
        ours.append(rows["RF"])
        base.append(independent)
        rf_off.append(tables["off"]["RF"])
        paper.append(tables["--paper"]["RF"])
    assert np.mean(ours) > np.mean(base) + 0.1, (ours, base)
    assert all(o > b for o, b in zip(paper, base, strict=True)), (paper, base)
    # the band moved between these sessions: the rotations are what wins
    assert np.mean(ours) > np.mean(rf_off) + 0.1, (ours, rf_off)


@pytest.mark.slow
def test_time_domain_features_beat_the_mav_baseline_when_the_band_stays(human, tmp_path):
    """Later sessions of the same synthetic operator, the band not moved: the paper's slow
    envelope (250 ms group delay) loses to MAV on 200 ms windows at every gesture onset, the
    LibEMG TD group with the project's forest wins."""
    paths = []
    for seed, minutes in ((21, 2.0), (22, 1.0), (23, 1.0)):
        rec = record_synthetic(human, training_protocol(minutes), seed=seed)
        rec.glove_rad, rec.glove_stamp_ns = rec.glove_rad[:0], rec.glove_stamp_ns[:0]
        paths.append(str(rec.save(tmp_path / f"s{seed}.mcap")))
    rows = {}
    for features, rotations in (("envelope", "on"), ("td", "off")):
        out = tmp_path / f"{features}.json"
        res = run(
            "--train", paths[0], "--test", *paths[1:], "--features", features,
            "--rotations", rotations, "--json", str(out),
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        rows[features] = json.loads(out.read_text())["classification"]["method1"]
    assert rows["envelope"]["RF"] < rows["envelope"]["MAV 200 ms + RF"]
    assert rows["td"]["RF"] > rows["td"]["MAV 200 ms + RF"], rows


@pytest.mark.slow
def test_subjects_give_mean_and_sd_and_a_png_report(libemg_dir, tmp_path):
    for name, classes in (("s1", "012"), ("s2", "0124")):
        folder = tmp_path / "subjects" / name
        folder.mkdir(parents=True)
        for f in libemg_dir.glob("R_*_C_*_EMG.csv"):
            if f.name[6] in classes and f.name[2] in "03":
                shutil.copy(f, folder / f.name.replace("_EMG", ""))  # LibEMG's own naming
    out, plots = tmp_path / "t.json", tmp_path / "plots"
    res = run(
        "--subjects", str(tmp_path / "subjects" / "s1"), str(tmp_path / "subjects" / "s2"),
        "--train-reps", "0", "--test-reps", "3", "--classes", "rest=2,spread=1,contraction=0",
        "--set", "n_trees=20", "--plots", str(plots), "--json", str(out),
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    table = json.loads(out.read_text())
    assert table["n_subjects"] == 2 and set(table["subjects"]) == {"s1", "s2"}
    per = [table["subjects"][s]["classification"]["method1"]["RF"] for s in ("s1", "s2")]
    assert np.isclose(table["classification"]["method1"]["RF"], np.mean(per), atol=1e-4)
    assert np.isclose(
        table["sd"]["classification"]["method1"]["RF"], np.std(per, ddof=1), atol=1e-4
    )
    assert "+-" in res.stdout and "s2:" in res.stdout
    for png in ("confusion_method1.png", "subjects.png"):
        assert (plots / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_synthetic_sessions_full_table_beats_baselines(human, tmp_path):
    paths = []  # per seed: a Method 1 session, then a Method 4 session
    for seed in (41, 42, 43):
        for name, script in (("m1", training_protocol(minutes=1.0)), ("m4", pose_training(2.0))):
            rec = record_synthetic(human, script, seed=seed)
            paths.append(str(rec.save(tmp_path / f"{name}_{seed}.mcap")))
    out = tmp_path / "t.json"
    small = ["--set", "n_trees=30", "--set", "krr_max_samples=600", "--set", "cv_folds=3"]
    # the synthetic operator's grasp poses differ only in amplitude: TDPSD, amplitude-free by
    # design (what holds up on real bands put on again), scores 0.59 there against MAV's 0.86
    small += ["--features", "envelope"]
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
    assert "ETA" in res.stdout and "kernel ridge search" in res.stdout


@pytest.mark.slow
def test_bad_arguments(tmp_path, libemg_dir):
    res = run("--train", str(libemg_dir), "--train-reps", "0", "--test-reps", "9")
    assert res.returncode != 0 and "no samples of repetitions [9]" in res.stderr
    assert "its repetitions: 0, 1, 2, 3" in res.stderr
    res = run(
        "--train", str(libemg_dir), "--classes", "rest", "--test-reps", "3", "--train-reps", "0"
    )
    assert res.returncode != 0 and "NAME=CLASS" in res.stderr
    res = run(
        "--train", str(libemg_dir), "--train-reps", "0", "--test-reps", "3", "--classes", "rest=7"
    )
    assert res.returncode != 0 and "no class 7 (its classes: 0, 1, 2, 3, 4)" in res.stderr
    res = run("--train", str(libemg_dir), "--test-reps", "3", "--features", "mav+nope")
    assert res.returncode != 0 and "'nope' is not one of envelope" in res.stderr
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


@pytest.mark.slow
def test_one_class_says_it_needs_two(libemg_dir, tmp_path):
    folder = tmp_path / "one"
    folder.mkdir()
    for rep in (0, 1):
        shutil.copy(libemg_dir / f"R_{rep}_C_2_EMG.csv", folder)
    res = run("--train", str(folder), "--train-reps", "0", "--test-reps", "1")
    assert res.returncode == 0, res.stderr
    assert "no classes of Method 1" in res.stdout and "class_2" in res.stdout
    res = run(
        "--train", str(folder), "--train-reps", "0", "--test-reps", "1", "--classes", "rest=2"
    )
    assert "need at least two of normal, spread, contraction" in res.stdout
    res = subprocess.run(
        teleop("train", str(folder), "--classes", "rest=2", "--out", str(tmp_path / "m.npz")),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode != 0 and "needs at least two classes; found normal" in res.stderr


@pytest.mark.slow
def test_subject_folders_of_train_and_test_recordings(human, tmp_path):
    for subject, seed in (("anna", 51), ("ben", 61)):
        folder = tmp_path / subject
        folder.mkdir()
        for name, offset in (("train", 0), ("test_1", 1)):
            rec = record_synthetic(human, training_protocol(minutes=0.5), seed=seed + offset)
            rec.save(folder / f"{name}.mcap")
    (tmp_path / "empty").mkdir()
    out = tmp_path / "t.json"
    small = ["--set", "n_trees=10", "--set", "krr_max_samples=300", "--set", "cv_folds=3"]
    res = run(
        "--subjects", str(tmp_path / "anna"), str(tmp_path / "ben"), "--json", str(out), *small
    )
    assert res.returncode == 0, res.stderr
    table = json.loads(out.read_text())
    assert set(table["subjects"]) == {"anna", "ben"} and table["n_subjects"] == 2
    assert set(table["sd"]["regression"]["method1"]["KRR"]) == {"sigma", "epsilon"}
    res = run("--subjects", str(tmp_path / "empty"))
    assert res.returncode != 0 and "expected recordings named train* and test*" in res.stderr


def test_db1_layout_subjects_give_ratios_to_the_mean_predictor_and_the_paper_row(tmp_path):
    from fakes.db1_file import db1_like

    for k in (1, 2):
        (tmp_path / f"S{k}").mkdir()
        db1_like(tmp_path / f"S{k}" / f"S{k}_A1_E1.mat", seed=k)
    tables = {}
    for mode in ((), ("--paper",)):
        out = tmp_path / f"t{len(mode)}.json"
        res = run(
            "--subjects", str(tmp_path / "S1"), str(tmp_path / "S2"),
            "--train-reps", "1,2,3,4", "--test-reps", "5,6", "--json", str(out), *mode,
            "--plots", str(tmp_path / f"plots{len(mode)}"),
            "--set", "krr_max_samples=1000", "--set", "krr_cv_samples=400",
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        tables[mode] = json.loads(out.read_text())
    assert "RMS" in res.stdout and "ratio to the mean predictor over 2 subjects" in res.stdout
    default, paper = tables[()], tables[("--paper",)]
    for name in ("traces_S1.png", "traces_S2.png", "subjects.png"):
        assert (tmp_path / "plots0" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "traces" not in default["subjects"]["S1"]  # plot data, not written as scores
    assert default["regression_features"] == "context" and not default["paper"]
    assert paper["regression_features"] == "envelope" and paper["rotations"] == "on"
    spread = default["ratio_spread"]["method1"]["KRR"]
    assert set(spread) == {"sigma", "epsilon"} and spread["sigma"]["worst"] in ("S1", "S2")
    for t in (default, paper):
        for name, sub in t["subjects"].items():
            rows = sub["regression"]["method2"]
            for c in ("basis1", "basis2"):  # far better than the mean on this simple forearm
                assert rows["KRR"][c] < 0.7 * rows["mean predictor"][c], (name, c, rows)


def test_the_kernel_ridge_rows_fit_with_the_solver_asked_for():
    """`teleop evaluate --set krr_solver=...` fits Table II's KRR as `teleop train` would: on
    its subsample (the default), or a Nystroem map with ridge on every training sample."""
    from sklearn.kernel_approximation import Nystroem

    from services.decoder.learner_params import LearnerParams
    from teleop.evaluation.table_ii import regressors

    rng = np.random.default_rng(0)
    x = rng.normal(size=(600, 4))
    ys = {"t": np.column_stack([np.sin(x[:, 0]), x[:, 1] ** 2])}
    fitted = {}
    for solver in ("subsample", "nystroem"):
        params = LearnerParams(
            krr_solver=solver, krr_max_samples=200, krr_cv_samples=100, nystroem_components=50
        )
        krr = regressors(params, lambda _: None, np.arange(len(x)), 100.0)["KRR"]
        fitted[solver] = krr(x, ys)["t"][0]
    nystroem = fitted["nystroem"].steps[1][1]
    assert isinstance(nystroem, Nystroem) and nystroem.n_components == 50
    assert not any(isinstance(s, Nystroem) for _, s in fitted["subsample"].regressor_.steps)
    assert len(fitted["subsample"].regressor_[-1].dual_coef_) == 200  # its subsample only


def test_shuffled_test_order_takes_away_the_recall_of_the_previous_repetition(tmp_path):
    """Noisy electrodes and each movement's repetitions in a row: a 10 s memory trained in the
    file's order averages the same movement's earlier repetitions and looks far better than it
    is in that order; in the shuffled order (the default) it does not. Trained shuffled (the
    default) it learns no such cue and does better on shuffled tests; the default memory
    scores alike in both orders."""
    from fakes.db1_file import db1_like
    from teleop.evaluation.evaluate import build_parser
    from teleop.evaluation.evaluate import run as evaluate_run

    path = db1_like(tmp_path / "S1_A1_E1.mat", seed=1, emg_noise=2.0)

    def ratio(train: str, test: str, memory_s: str) -> float:
        args = build_parser().parse_args(
            ["--train", str(path), "--train-reps", "1,3,4,6", "--test-reps", "2,5"]
            + ["--train-order", train, "--test-order", test]
            + ["--set", f"context_time_constants_s={memory_s}"]
            + ["--set", "krr_max_samples=1000", "--set", "krr_cv_samples=400"]
        )
        rows = evaluate_run(args)["regression"]["method2"]
        return rows["KRR"]["basis1"] / rows["mean predictor"]["basis1"]

    long_memory = f"{[0.1, 3, 10]}"
    recalled = ratio("recorded", "recorded", long_memory)
    exposed = ratio("recorded", "shuffled", long_memory)
    assert exposed > 2 * recalled
    assert ratio("shuffled", "shuffled", long_memory) < exposed
    default = f"{list(LearnerParams().context_time_constants_s)}"
    assert ratio("shuffled", "shuffled", default) < 1.5 * ratio("shuffled", "recorded", default)
