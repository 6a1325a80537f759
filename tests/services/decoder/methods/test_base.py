"""The decoding method contract: cards, estimators that compose with scikit-learn, the registry,
safe artifacts and plugins by import path."""

import subprocess

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, KFold, cross_val_score

from common.codec import decode_any
from common.method_card import Instructions, MethodCard
from common.method_registry import method_card, method_class, method_names
from common.subspace import SubspaceMap
from services.decoder.artifact import ArtifactError
from services.decoder.methods.base import load_method
from services.emg_source.simulated_operator.scenarios import SCENARIOS, training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import teleop, wait_for

PLUGIN = "tests.services.decoder.methods.plugin_example:ConstantMethod"


def test_builtin_methods_are_estimators():
    for name in ("hybrid", "pca", "glove"):
        cls = method_class(name)
        est = cls()
        assert cls.name == name and clone(est).get_params() == est.get_params()
    assert method_class("hybrid")(n_trees=7).get_params()["n_trees"] == 7
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        method_class("nope")
    with pytest.raises(ValueError, match="cannot import"):
        method_class("no.such.module:Thing")
    with pytest.raises(ValueError, match="not a DecoderMethod"):
        method_class("numpy:ndarray")


def test_every_installed_method_has_a_card_the_tools_can_use():
    names = method_names()
    assert {"hybrid", "pca", "matrone", "pose_force", "glove"} <= set(names)
    for name in names:
        card = method_card(name)
        cls = method_class(name)
        assert card.name == name == cls.name and cls.input == card.input
        assert card.training_scenario is None or card.training_scenario in SCENARIOS
        assert card.demo_scenario in SCENARIOS
        assert (card.training_scenario is None) == (card.targets == "none")


def test_a_card_refuses_words_no_operator_knows():
    with pytest.raises(ValueError, match="'wiggle'"):
        Instructions(open=(("wiggle", "open"),), close=(("contract", "firm"),), release=())
    with pytest.raises(ValueError, match="is not \\(gesture, until\\)"):
        Instructions(open=(("spread", 1.4),), close=(("contract", "firm"),), release=())
    with pytest.raises(ValueError, match="instructions to release are empty"):
        Instructions(open=(("spread", "spread"),), close=(("contract", "firm"),), release=())
    with pytest.raises(ValueError, match="input 'eeg'"):
        MethodCard(name="x", title="x", summary="x", input="eeg")


@pytest.fixture(scope="module")
def minute(human):
    rec = record_synthetic(human, training_protocol(minutes=1.0), seed=31)
    return rec, SubspaceMap.for_hand(human).to_subspace(rec.glove_at_emg())


SMALL = dict(n_trees=10, krr_max_samples=300, cv_folds=3, krr_alphas=(0.1,), krr_gammas=(0.03,))


@pytest.mark.slow
def test_methods_compose_with_scikit_learn_model_selection(minute):
    rec, psi = minute
    fit_params = {"labels": rec.labels, "label_names": rec.label_names, "rate_hz": 200.0}
    hybrid = method_class("hybrid")(**SMALL, rotation_augment=False)
    scores = cross_val_score(hybrid, rec.emg, psi, cv=KFold(2), params=fit_params)
    assert scores.shape == (2,) and np.all(np.isfinite(scores)) and np.all(scores < 1.0)
    search = GridSearchCV(hybrid, {"filter_window_s": [0.3, 0.5]}, cv=KFold(2), refit=False).fit(
        rec.emg, psi, **fit_params
    )
    assert search.best_params_["filter_window_s"] in (0.3, 0.5)
    again = clone(hybrid).set_params(n_trees=5)
    assert again.get_params()["n_trees"] == 5 and not hasattr(again, "forest_")


@pytest.mark.slow
def test_score_rates_regression_and_gestures(minute):
    rec, psi = minute
    half = len(rec.emg) // 2
    method = method_class("hybrid")(**SMALL).fit(
        rec.emg[:half], psi[:half], labels=rec.labels[:half], label_names=rec.label_names
    )
    good = method.score(rec.emg[half:], psi[half:])
    shuffled = method.score(rec.emg[half:], np.random.default_rng(0).permutation(psi[half:]))
    assert good > shuffled
    accuracy = method.score(rec.emg[half:], labels=rec.labels[half:], label_names=rec.label_names)
    assert 0.5 < accuracy <= 1.0
    with pytest.raises(ValueError, match="needs targets y or labels"):
        method.score(rec.emg[half:])


def test_fit_predict_save_load_round_trip(human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=1.0), seed=31)
    psi = SubspaceMap.for_hand(human).to_subspace(rec.glove_at_emg())
    method = method_class("hybrid")(
        n_trees=10, krr_max_samples=300, cv_folds=3, krr_alphas=(0.1,), krr_gammas=(0.03,)
    )
    method.fit(rec.emg, psi, labels=rec.labels, label_names=rec.label_names, rate_hz=200.0)
    out = method.predict(rec.emg[:400])
    assert out.shape == (400, 3) and np.all(np.isfinite(out))
    path = method.save(tmp_path / "h.npz")
    again = load_method(path, "hybrid")
    np.testing.assert_allclose(again.predict(rec.emg[:400]), out)
    with pytest.raises(ArtifactError, match="method 'hybrid', not 'pca'"):
        load_method(path, "pca")


def test_a_plugin_by_import_path_needs_trust_for_pickled_models(human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=32)
    rec_path = rec.save(tmp_path / "s.mcap")
    model = tmp_path / "c.npz"
    res = subprocess.run(
        teleop(
            "train", str(rec_path), "--method", PLUGIN, "--out", str(model), "--set", "scale=0.5"
        ),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    with pytest.raises(ArtifactError, match="--trust"):
        load_method(model, PLUGIN)
    assert load_method(model, PLUGIN, trust=True).scale == 0.5


@pytest.mark.slow
def test_the_decoder_service_runs_a_plugin_with_trust(human, router, session, spawn, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=33)
    model = tmp_path / "c.npz"
    method = method_class(PLUGIN)().fit(rec.emg, np.tile([0.2, 0.4, 0.6], (len(rec.emg), 1)))
    method.save(model)
    refused = subprocess.run(
        teleop("run", "decoder", "--method", PLUGIN, "--model", str(model), "--connect", router),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert refused.returncode != 0 and "--trust" in refused.stderr
    got = []
    session.declare_subscriber(
        "teleop/rig0/subspace",
        lambda s: got.append(decode_any(s.payload.to_bytes(), str(s.encoding))),
    )
    spawn(
        "run", "decoder", "--method", PLUGIN, "--model", str(model), "--trust", "--connect", router
    )
    spawn("run", "emg_source", "--connect", router, "--after", "decoder")
    wait_for(lambda: len(got) >= 20, 30, "20 points from the plugin")
    assert got[-1].method == "constant" and got[-1].psi == pytest.approx([0.2, 0.4, 0.6])


@pytest.mark.slow
def test_train_settings_low_lag_sets_the_filters_and_the_model_keeps_its_median(human, tmp_path):
    """`teleop train --settings low-lag`: the model's envelope and median are the short ones,
    a flag still overrides one value, and the decoder's stepper uses the model's median."""
    rec_path = record_synthetic(human, training_protocol(minutes=0.5), seed=34).save(
        tmp_path / "s.mcap"
    )
    for extra, window in (([], 0.1), (["--filter-window", "0.2"], 0.2)):
        model = tmp_path / "m.npz"
        res = subprocess.run(
            teleop("train", str(rec_path), "--method", "pca", "--out", str(model),
                   "--settings", "low-lag", *extra),
            capture_output=True,
            text=True,
            timeout=300,
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        method = load_method(model, "pca")
        assert method.filter_window_s == window and method.filter_cutoff_hz == 5.0
        assert method.median_window_s == 0.05
        step = method.stepper()
        step.step(np.zeros((2, 8)), False)
        assert step.median.size == 5  # 0.05 s of frames of 2 samples at 200 Hz
        step = method.stepper(median_window_s=0.2)
        step.step(np.zeros((2, 8)), False)
        assert step.median.size == 20
    paper = method_class("pca")()
    assert (paper.filter_window_s, paper.median_window_s) == (0.5, 0.2)
