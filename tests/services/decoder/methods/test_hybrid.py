"""Method 1 trained on one synthetic session, tested on another (Table II quantities)."""

import numpy as np
import pytest

from common.subspace import SubspaceMap
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import emg_features, regression_mask
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic


def nrmse(pred, true):
    return float(np.sqrt(np.mean((pred - true) ** 2)) / (true.max() - true.min()))


@pytest.fixture(scope="module")
def trained(human, tmp_path_factory):
    train = record_synthetic(human, training_protocol(), operator=0, seed=11)
    method = fit_recording(HybridMethod(), train, SubspaceMap.for_hand(human))
    path = method.save(tmp_path_factory.mktemp("model") / "m.npz")
    return HybridMethod.load(path)


def features(method, rec, spec=None):
    """The method's classifier features of rec (``spec`` None) or those of ``spec``."""
    params = LearnerParams.of(method.get_params())
    kind, floor = method.signal_, method.amplitude_floor_
    return params, emg_features(rec.emg, rec.rate_hz, params, spec, kind, floor)


@pytest.mark.slow
def test_meets_the_issue_targets_on_another_session(trained, human):
    test = record_synthetic(human, training_protocol(), operator=0, seed=12)
    params, x = features(trained, test)
    _, xr = features(trained, test, params.regression_features)
    y = SubspaceMap.for_hand(human).to_subspace(test.glove_at_emg())
    mask = regression_mask(test.labels, test.label_names.index("normal"), test.rate_hz, params)
    pred = trained.krr_.predict(xr[mask])
    assert nrmse(pred[:, 0], y[mask, 1]) <= 0.10
    assert nrmse(pred[:, 1], y[mask, 2]) <= 0.20
    warm = int(trained.filter_window_s * test.rate_hz)
    labels = np.array(trained.label_names_)[test.labels[warm:]]
    guess = np.array(trained.label_names_)[trained.forest_.predict(x[warm:]).astype(int)]
    assert (guess == labels).mean() >= 0.90
    for name in ("spread", "contraction"):  # majority guessing would score 0 here
        assert (guess[labels == name] == name).mean() >= 0.75


@pytest.mark.slow
def test_regressor_beats_predicting_the_mean(trained, human):
    test = record_synthetic(human, training_protocol(minutes=1), operator=0, seed=13)
    params, x = features(trained, test, LearnerParams.of(trained.get_params()).regression_features)
    y = SubspaceMap.for_hand(human).to_subspace(test.glove_at_emg())[:, 1]
    mask = regression_mask(test.labels, 0, test.rate_hz, params)
    model_err = nrmse(trained.krr_.predict(x[mask])[:, 0], y[mask])
    assert model_err < 0.5 * nrmse(np.full(mask.sum(), y[mask].mean()), y[mask])


def test_streaming_options_reach_the_state_machine(trained):
    step = trained.stepper(spread_rate_per_s=0.9, close_rate_per_s=0.2, median_window_s=0.1)
    config = step.machine.config
    assert config.spread_rate_per_s == 0.9 and config.close_rate_per_s == 0.2
    assert config.settle_s == trained.filter_window_s and step.median_window_s == 0.1
