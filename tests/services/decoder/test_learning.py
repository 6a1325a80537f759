"""The shared learning blocks: the gesture classifier on real Myo recordings (Rest / Open /
Close, reps 0-2 -> rep 3) and the masks and subsets the methods fit on."""

import numpy as np
import pytest

from services.decoder.filters import EnvelopeFilter
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import evenly_spaced, fit_classifier, regression_mask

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
    # repetition 3 finds the band turned: only a forest that learnt every rotation holds
    # (0.57 without them, which is why rotations are an option, off by default)
    params = LearnerParams(rotation_augment=True)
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


def test_kernel_ridge_search_widens_past_an_edge_and_says_when_it_cannot():
    from services.decoder.learning import ALPHA_LIMITS, search_kernel_ridge

    rng = np.random.default_rng(0)
    x = rng.uniform(-2, 2, (400, 2))
    y = np.sin(2 * x[:, :1]) + 0.3 * x[:, 1:] + 0.01 * rng.standard_normal((400, 1))
    lines = []
    # the best gamma lies far below this grid: the search walks down to it
    params = LearnerParams(krr_alphas=(1e-3, 1e-2), krr_gammas=(30.0, 100.0), cv_folds=3)
    choice = search_kernel_ridge(x, y, params, lines.append)
    assert choice.gamma < 30.0 and any("widening" in line for line in lines)
    assert any("kernel ridge search" in line and "ETA" in line for line in lines)
    gammas = sorted({g for _, g in choice.scores})
    assert gammas[0] < choice.gamma < gammas[-1]
    # an axis given one value stays fixed
    fixed = search_kernel_ridge(x, y, LearnerParams(krr_alphas=(0.1,), krr_gammas=(3.0,)), print)
    assert set(fixed.scores) == {(0.1, 3.0)} and fixed.edge_warning is None
    # a nearly noiseless target wants ever less ridge: the search stops at its limit, and says
    smooth = np.sin(x[:, :1])
    low = (ALPHA_LIMITS[0] * 10, ALPHA_LIMITS[0] * 100)
    edge = search_kernel_ridge(x, smooth, LearnerParams(krr_alphas=low, cv_folds=3), print)
    assert edge.alpha == ALPHA_LIMITS[0] == min(a for a, _ in edge.scores)
    assert "alpha=1e-08 is at the edge" in edge.edge_warning and "limit" in edge.edge_warning


def test_one_search_of_several_target_sets_scores_each_as_its_own_search_would():
    from services.decoder.learning import search_kernel_ridge, search_kernel_ridges

    rng = np.random.default_rng(1)
    x = rng.uniform(-2, 2, (300, 3))
    ys = {
        "smooth": np.sin(x[:, :2]) + 0.05 * rng.standard_normal((300, 2)),
        "rough": np.sin(4 * x[:, 2:]) + 0.3 * rng.standard_normal((300, 1)),
    }
    params = LearnerParams(krr_alphas=(0.01, 0.1, 1.0), krr_gammas=(0.03, 0.3, 3.0), cv_folds=3)
    joint = search_kernel_ridges(x, ys, params, lambda _: None)
    for name, y in ys.items():
        alone = search_kernel_ridge(x, y, params, lambda _: None)
        assert (joint[name].alpha, joint[name].gamma) == (alone.alpha, alone.gamma)
        for pair, rmse in alone.scores.items():
            assert joint[name].scores[pair] == pytest.approx(rmse, rel=1e-9)
    assert joint["smooth"].cv_rmse < joint["rough"].cv_rmse


def test_rotations_shift_every_feature_block_alike_and_cap_the_rows():
    from services.decoder.learning import channel_rotations

    x = np.arange(3 * 16, dtype=float).reshape(3, 16)  # two blocks of 8 channels
    xs, ys = channel_rotations(x, np.array([0, 1, 2]), 100, channels=8)
    expected = np.concatenate(
        [np.roll(x.reshape(3, 2, 8), k, axis=2).reshape(3, 16) for k in range(8)]
    )
    assert np.array_equal(xs, expected) and np.array_equal(ys, np.tile([0, 1, 2], 8))
    assert len(channel_rotations(x, np.array([0, 1, 2]), 10, channels=8)[0]) == 10


def test_cv_folds_are_whole_stretches_dealt_round_robin():
    from services.decoder.learning import block_folds, cv_blocks

    params = LearnerParams(cv_block_s=1.0, cv_folds=3)
    blocks = cv_blocks(np.arange(0, 1000, 10), 100.0, params)  # 10 s at 100 Hz: 10 stretches
    np.testing.assert_array_equal(blocks, np.arange(100) // 10)
    assert cv_blocks(np.arange(100), 100.0, params) is None  # one stretch: contiguous folds
    assert cv_blocks(np.arange(1000), 100.0, LearnerParams(cv_block_s=0.0)) is None
    folds = block_folds(blocks, 3)
    for k, (train, test) in enumerate(folds):
        assert set(blocks[test]) == set(range(k, 10, 3))  # from the start, middle and end
        assert not set(blocks[train]) & set(blocks[test])
    assert sorted(np.concatenate([t for _, t in folds]).tolist()) == list(range(100))
