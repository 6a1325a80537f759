import numpy as np
import pytest
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_ridge import KernelRidge
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from services.decoder.packed_models import PackedForest, PackedKernelRidge


def test_packed_forest_equals_scikit_learn():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(600, 8)) * [1, 2, 3, 4, 5, 6, 7, 8]
    y = (x[:, 0] + x[:, 3] > 0).astype(int) + (x[:, 5] > 4)
    rf = RandomForestClassifier(27, min_samples_leaf=3, random_state=0).fit(x, y)
    packed = PackedForest(PackedForest.from_sklearn(rf).arrays())
    test = rng.normal(size=(300, 8)) * [1, 2, 3, 4, 5, 6, 7, 8]
    np.testing.assert_allclose(packed.predict_proba(test), rf.predict_proba(test), atol=1e-12)
    np.testing.assert_array_equal(packed.predict(test), rf.predict(test))


def test_packed_kernel_ridge_equals_scikit_learn():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(300, 8)) * 10 + 3
    y = np.c_[np.sin(x[:, 0] / 10), x[:, 1] * x[:, 2] / 100]
    pipe = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", alpha=0.1, gamma=0.2)).fit(
        x, y
    )
    packed = PackedKernelRidge(PackedKernelRidge.from_sklearn(pipe).arrays())
    test = rng.normal(size=(50, 8)) * 10 + 3
    np.testing.assert_allclose(packed.predict(test), pipe.predict(test), atol=1e-9)


def test_packed_nystroem_ridge_equals_scikit_learn():
    from sklearn.kernel_approximation import Nystroem
    from sklearn.linear_model import Ridge

    rng = np.random.default_rng(2)
    x = rng.normal(size=(400, 8)) * 5
    y = np.c_[np.sin(x[:, 0] / 5), x[:, 1] / 5]
    pipe = make_pipeline(
        StandardScaler(), Nystroem(gamma=0.2, n_components=100, random_state=0), Ridge(alpha=0.1)
    ).fit(x, y)
    packed = PackedKernelRidge(PackedKernelRidge.from_sklearn(pipe).arrays())
    test = rng.normal(size=(50, 8)) * 5
    np.testing.assert_allclose(packed.predict(test), pipe.predict(test), atol=1e-9)


def test_packed_forest_refuses_arrays_whose_walk_could_leave_the_tree():
    """The compiled walk trusts the node arrays, so a file's arrays are checked first."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=(200, 4))
    rf = RandomForestClassifier(4, random_state=0).fit(x, x[:, 0] > 0)
    good = PackedForest.from_sklearn(rf).arrays()
    inner = np.argwhere(good["forest_left"] >= 0)[0]
    for key, value in (
        ("forest_left", inner[1]),  # a loop back to itself
        ("forest_right", good["forest_left"].shape[1]),  # past the end
        ("forest_feature", 4),  # a fifth feature of four
        ("forest_feature", -1),
    ):
        bad = {k: v.copy() for k, v in good.items()}
        bad[key][tuple(inner)] = value
        with pytest.raises(ValueError):
            PackedForest(bad)
    with pytest.raises(ValueError, match="takes 4 features, not 3"):
        PackedForest(good).predict(x[:, :3])


def test_packed_forest_decides_like_scikit_learn_at_the_thresholds():
    """Features a float32 step either side of a split: the float32 thresholds of the
    compiled walk decide exactly as scikit-learn's float64 ones."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=(400, 3)).astype(np.float32).astype(float)
    rf = RandomForestClassifier(8, random_state=0).fit(x, (x[:, 0] + x[:, 1] > 0).astype(int))
    packed = PackedForest.from_sklearn(rf)
    tree = rf.estimators_[0].tree_
    inner = tree.children_left >= 0
    rows = []
    for f, t in zip(tree.feature[inner], tree.threshold[inner], strict=True):
        for v in (np.float32(t), np.nextafter(np.float32(t), np.float32(-np.inf)),
                  np.nextafter(np.float32(t), np.float32(np.inf))):  # fmt: skip
            row = rng.normal(size=3)
            row[f] = v
            rows.append(row)
    test = np.asarray(rows)
    np.testing.assert_allclose(packed.predict_proba(test), rf.predict_proba(test), atol=1e-12)


def test_packed_kernel_ridge_refuses_arrays_the_compiled_sum_would_overrun():
    rng = np.random.default_rng(5)
    x = rng.normal(size=(60, 3))
    pipe = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", gamma=0.5)).fit(x, x[:, :2])
    good = PackedKernelRidge.from_sklearn(pipe).arrays()
    for key, value in (
        ("krr_dual", good["krr_dual"][:-1]),
        ("krr_mean", good["krr_mean"][:2]),
        ("krr_intercept", np.zeros(3)),
    ):
        with pytest.raises(ValueError):
            PackedKernelRidge({**good, key: value})
    with pytest.raises(ValueError, match="takes 3 features, not 2"):
        PackedKernelRidge(good).predict(x[:, :2])


def test_centred_kernel_ridge_packs_its_mean_and_returns_to_it_far_from_the_data():
    from sklearn.compose import TransformedTargetRegressor

    from services.decoder.learning import kernel_ridge

    rng = np.random.default_rng(2)
    x = rng.normal(size=(300, 4))
    y = np.c_[5.0 + np.sin(x[:, 0]), -3.0 + x[:, 1] ** 2]
    model = kernel_ridge(0.1, 0.5).fit(x, y)
    packed = PackedKernelRidge(PackedKernelRidge.from_sklearn(model).arrays())
    test = rng.normal(size=(40, 4))
    np.testing.assert_allclose(packed.predict(test), model.predict(test), atol=1e-9)
    far = np.full((1, 4), 50.0)  # no training sample near: the training mean, not 0
    np.testing.assert_allclose(packed.predict(far)[0], y.mean(axis=0), atol=1e-9)
    assert np.allclose(kernel_ridge(0.1, 0.5, center=False).fit(x, y).predict(far), 0.0)
    scaled = TransformedTargetRegressor(
        make_pipeline(StandardScaler(), KernelRidge(kernel="rbf")), transformer=StandardScaler()
    ).fit(x, y)
    with pytest.raises(ValueError, match="only a target shift"):
        PackedKernelRidge.from_sklearn(scaled)
