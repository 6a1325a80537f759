"""The gesture classifier on real Myo recordings: Rest / Open / Close, reps 0-2 -> rep 3."""

import numpy as np

from services.decoder.filters import EnvelopeFilter
from services.decoder.hybrid import HybridParams, fit_classifier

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
    params = HybridParams()
    x_train, y_train = load(libemg_dir, [0, 1, 2], params)
    x_test, y_test = load(libemg_dir, [3], params)
    forest = fit_classifier(x_train, y_train, params)
    assert (forest.predict(x_test) == y_test).mean() >= 0.90
