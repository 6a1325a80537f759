"""The shared learning blocks: the gesture classifier on real Myo recordings (Rest / Open /
Close, reps 0-2 -> rep 3) and the masks and subsets the methods fit on."""

import numpy as np

from services.decoder.filters import EnvelopeFilter
from services.decoder.learning import (
    LearnerParams,
    evenly_spaced,
    fit_classifier,
    regression_mask,
)

CLASSES = {2: "normal", 1: "spread", 0: "contraction"}  # libemg class -> Method 1 class


def load(folder, reps, params):
    xs, ys = [], []
    warm = int(params.filter_window_s * 200)
    for rep in reps:
        for cls, name in CLASSES.items():
            raw = np.loadtxt(folder / f"R_{rep}_C_{cls}_EMG.csv", delimiter=",")
            env = EnvelopeFilter(200.0, 8, params.filter_window_s, params.filter_cutoff_hz)(raw)
            xs.append(env[warm:])
            ys.append(np.full(len(env) - warm, list(CLASSES.values()).index(name)))
    return np.concatenate(xs), np.concatenate(ys)


def test_separates_rest_open_close_on_a_new_repetition(libemg_dir):
    params = LearnerParams()
    x_train, y_train = load(libemg_dir, [0, 1, 2], params)
    x_test, y_test = load(libemg_dir, [3], params)
    forest = fit_classifier(x_train, y_train, params)
    assert (forest.predict(x_test) == y_test).mean() >= 0.90


def test_regression_mask_leaves_out_warm_up_and_gesture_tails():
    params = LearnerParams(filter_window_s=0.1)  # 20 samples at 200 Hz
    labels = np.zeros(200, int)
    labels[100:110] = 1
    mask = regression_mask(labels, 0, 200.0, params)
    assert not mask[:20].any() and mask[20:100].all()
    assert not mask[100:130].any() and mask[130:].all()


def test_learner_params_from_estimator_params():
    p = LearnerParams.of({"n_trees": 7, "krr_alphas": [0.1, 1.0], "variance": 0.9})
    assert p.n_trees == 7 and p.krr_alphas == (0.1, 1.0) and p.filter_window_s == 0.5
    np.testing.assert_array_equal(evenly_spaced(np.arange(10), 3), [0, 4, 9])
