"""Method 3 (Matrone): wrist MVC calibration -> (C1, C2) -> T, and the paper's variance check."""

import json

import numpy as np
import pytest

from services.decoder.artifact import load_artifact
from services.decoder.methods.base import load_method
from services.decoder.methods.matrone import (
    CLOSE_DIRECTION,
    REST_PSI,
    MatroneMethod,
    variance_check,
)
from services.emg_source.simulated_operator.scenarios import wrist_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from teleop.evaluation import variance_check as command


def names_of(rec):
    names = np.array(rec.label_names)[rec.labels]
    return np.where(names == "normal", "rest", names)


def settled(names, skip):
    """Samples at least ``skip`` after the last change of label."""
    change = np.flatnonzero(np.r_[True, names[1:] != names[:-1]])
    idx = np.arange(len(names))
    return idx - change[np.searchsorted(change, idx, "right") - 1] >= skip


@pytest.fixture(scope="module")
def sessions(human):
    train = record_synthetic(human, wrist_protocol(), operator=0, seed=41)
    test = record_synthetic(human, wrist_protocol(), operator=0, seed=42)
    return train, test


def test_wrist_motions_drive_c1_c2_and_the_hand(sessions, tmp_path):
    train, test = sessions
    method = MatroneMethod().fit(
        train.emg, labels=train.labels, label_names=train.label_names, rate_hz=train.rate_hz
    )
    path = method.save(tmp_path / "m.npz")
    header, _ = load_artifact(path, "matrone")
    assert header["training"]["class_counts"]["flexion"] > 0 and "numpy" in header["libraries"]
    loaded = load_method(path, "matrone")
    np.testing.assert_array_equal(loaded.channels_used_, method.channels_used_)
    step = loaded.stepper()
    out = [step.step(test.emg[i : i + 2], False) for i in range(0, len(test.emg), 2)]
    psi = np.array([o.psi for o in out])
    names = names_of(test)[::2]
    steady = settled(names, 150)  # 1.5 s into every hold (frames of 2 samples)
    c1 = (psi[:, 1] - REST_PSI[1]) / CLOSE_DIRECTION[1]
    c2 = (psi[:, 0] - REST_PSI[0]) / 0.5
    assert np.median(c1[steady & (names == "flexion")]) > 0.5
    assert np.median(c1[steady & (names == "extension")]) < -0.5
    assert np.median(c2[steady & (names == "abduction")]) > 0.5
    assert np.median(c2[steady & (names == "adduction")]) < -0.5
    rest = steady & (names == "rest")
    assert np.abs(c1[rest]).mean() < 0.15 and np.abs(c2[rest]).mean() < 0.15
    # flexion closes the hand: size down, curl up
    flexed = psi[steady & (names == "flexion")].mean(axis=0)
    assert flexed[1] < psi[rest, 1].mean() - 0.2 and flexed[2] > psi[rest, 2].mean() + 0.1
    gestures = np.array([o.gesture for o in out])
    assert (gestures[steady & (names == "extension")] == "extension").mean() > 0.9


def test_named_electrodes_and_missing_holds(sessions):
    train, _ = sessions
    fit = MatroneMethod(channels=[1, 2, 3, 4]).fit(
        train.emg, labels=train.labels, label_names=train.label_names
    )
    assert list(fit.channels_used_) == [1, 2, 3, 4]
    with pytest.raises(ValueError, match="4 electrode indices"):
        MatroneMethod(channels=[1, 9, 3, 4]).fit(
            train.emg, labels=train.labels, label_names=train.label_names
        )
    with pytest.raises(ValueError, match="needs holds of .*abduction, adduction"):
        keep = np.isin(names_of(train), ["rest", "flexion", "extension"])
        MatroneMethod().fit(
            train.emg[keep], labels=train.labels[keep], label_names=train.label_names
        )


def test_variance_check_tells_which_axis_follows_its_motion():
    rng = np.random.default_rng(0)
    n = 1000
    labels = np.repeat(["rest", "flexion", "extension", "abduction", "adduction"], n)
    c = 0.01 * rng.standard_normal((5 * n, 2))
    c[n : 3 * n, 0] += np.repeat([0.8, -0.8], n)  # C1 follows flexion/extension
    c[n : 5 * n, 1] += np.repeat([0.3, -0.3, 0.3, -0.3], n)  # C2 moves with everything
    result = variance_check(c, labels)
    assert result["c1_follows_flexion_extension"]
    assert not result["c2_follows_abduction_adduction"]
    assert result["rows"]["rest"]["var_c1"] < 1e-3 < result["rows"]["flexion/extension"]["var_c1"]
    settle = variance_check(c, labels, settle=500)
    assert settle["rows"]["rest"]["samples"] == 500


def test_variance_check_command_prints_the_table(sessions, tmp_path, capsys):
    _, test = sessions
    path = test.save(tmp_path / "wrist.mcap")
    assert command.main([str(path), "--json", str(tmp_path / "v.json")]) == 0
    printed = capsys.readouterr().out
    for row in ("rest", "flexion/extension", "abduction/adduction", "C1 follows", "C2 follows"):
        assert row in printed
    table = json.loads((tmp_path / "v.json").read_text())
    rows = table["rows"]
    assert rows["flexion/extension"]["var_c1"] > 10 * rows["rest"]["var_c1"]
    assert set(table["electrodes"]) == {"flexion", "extension", "abduction", "adduction"}
    with pytest.raises(SystemExit, match="needs holds"):
        command.main([str(path), "--classes", "rest=normal"])
    with pytest.raises(SystemExit, match="neither a class number nor a label"):
        command.main([str(path), "--classes", "rest=0"])
