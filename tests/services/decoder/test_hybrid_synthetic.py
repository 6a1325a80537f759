"""Method 1 trained on one synthetic session, tested on another (Table II quantities)."""

import numpy as np
import pytest

from common.subspace import SubspaceMap
from services.decoder.hybrid import (
    HybridModel,
    envelope_features,
    fit_hybrid,
    regression_mask,
    subspace_targets,
)
from services.emg_source.scenarios import training_protocol
from services.emg_source.session_file import record_synthetic


def nrmse(pred, true):
    return float(np.sqrt(np.mean((pred - true) ** 2)) / (true.max() - true.min()))


@pytest.fixture(scope="module")
def trained(human, tmp_path_factory):
    train = record_synthetic(human, training_protocol(), operator=0, seed=11)
    model = fit_hybrid(train, SubspaceMap.for_hand(human))
    path = model.save(tmp_path_factory.mktemp("model") / "m.npz")
    return HybridModel.load(path)


@pytest.mark.slow
def test_meets_the_issue_targets_on_another_session(trained, human):
    test = record_synthetic(human, training_protocol(), operator=0, seed=12)
    x = envelope_features(test, trained.params)
    y = subspace_targets(test, SubspaceMap.for_hand(human))
    mask = regression_mask(test, trained.params, test.label_names.index("normal"))
    pred = trained.predict_regression(x[mask])
    assert nrmse(pred[:, 0], y[mask, 1]) <= 0.10
    assert nrmse(pred[:, 1], y[mask, 2]) <= 0.20
    warm = int(trained.params.filter_window_s * test.rate_hz)
    labels = np.array(trained.label_names)[test.labels[warm:]]
    guess = np.array(trained.predict_gesture(x[warm:]))
    assert (guess == labels).mean() >= 0.90
    for name in ("spread", "contraction"):  # majority guessing would score 0 here
        assert (guess[labels == name] == name).mean() >= 0.75


@pytest.mark.slow
def test_regressor_beats_predicting_the_mean(trained, human):
    test = record_synthetic(human, training_protocol(minutes=1), operator=0, seed=13)
    x = envelope_features(test, trained.params)
    y = subspace_targets(test, SubspaceMap.for_hand(human))[:, 1]
    mask = regression_mask(test, trained.params, 0)
    model_err = nrmse(trained.predict_regression(x[mask])[:, 0], y[mask])
    assert model_err < 0.5 * nrmse(np.full(mask.sum(), y[mask].mean()), y[mask])
