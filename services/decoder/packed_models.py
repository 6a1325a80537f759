"""Fitted scikit-learn models packed into plain arrays: safe to save, fast to evaluate.

A random forest and an RBF kernel ridge are fitted with scikit-learn, then their learned
parameters are copied into numpy arrays. Loading needs no pickle, and one-sample prediction
(compiled.py) costs tens of microseconds instead of milliseconds (docs/architecture.md, model
cost).
"""

from __future__ import annotations

import numpy as np
from sklearn.compose import TransformedTargetRegressor
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_approximation import Nystroem
from sklearn.kernel_ridge import KernelRidge
from sklearn.linear_model import Ridge
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from services.decoder.compiled import forest_proba, rbf_kernel_sum


class PackedForest:
    """A RandomForestClassifier as padded node arrays (trees, nodes), fitted on features
    divided by ``scale`` (features,), which :meth:`predict_proba` divides by too (ones in
    files written before it existed)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.left = np.ascontiguousarray(arrays["forest_left"], np.int32)
        self.right = np.ascontiguousarray(arrays["forest_right"], np.int32)
        self.feature = np.ascontiguousarray(arrays["forest_feature"], np.int32)
        self.threshold = np.ascontiguousarray(arrays["forest_threshold"], float)
        # (trees, nodes, classes), leaf class fractions
        self.value = np.ascontiguousarray(arrays["forest_value"], float)
        self.classes = arrays["forest_classes"]
        self.depth = int(arrays["forest_depth"])
        scale = arrays.get("forest_scale")  # absent in files written before it existed
        features = len(scale) if scale is not None else int(self.feature.max()) + 1
        self.scale = np.ones(features) if scale is None else np.asarray(scale, float)
        self.features = features
        self._check()
        self._nodes, self._thresholds = walk_nodes(self.left, self.right, self.feature,
                                                   self.threshold)  # fmt: skip

    def _check(self) -> None:
        """ValueError unless every walk stays inside the arrays and ends at a leaf: the
        compiled walk trusts them (a file's digest proves no author)."""
        shape = self.left.shape
        if len(shape) != 2 or not shape[0] or not shape[1]:
            raise ValueError(f"forest node arrays have shape {shape}, not (trees, nodes)")
        if self.right.shape != shape or self.feature.shape != shape:
            raise ValueError("forest node arrays differ in shape")
        if self.threshold.shape != shape or self.value.shape[:2] != shape:
            raise ValueError("forest thresholds or values do not match its nodes")
        if self.value.ndim != 3 or self.value.shape[2] != len(self.classes):
            raise ValueError("forest values do not have one column per class")
        node = np.arange(shape[1])[None, :]
        inner = self.left >= 0
        if np.any(self.left[~inner] != -1) or np.any(
            inner & ((self.left <= node) | (self.right <= node) | (self.right >= shape[1]))
        ):
            raise ValueError("forest children must come after their parent, inside the tree")
        if np.any(self.left >= shape[1]) or np.any(inner & (self.feature >= self.features)):
            raise ValueError("forest nodes point outside the tree or the features")
        if np.any(self.feature < 0):
            raise ValueError("forest nodes name negative features")

    @classmethod
    def from_sklearn(
        cls, rf: RandomForestClassifier, scale: np.ndarray | None = None
    ) -> PackedForest:
        """Pack ``rf``, which learnt from features divided by ``scale`` (default: none)."""
        trees = [est.tree_ for est in rf.estimators_]
        n_nodes = max(t.node_count for t in trees)
        n_cls = len(rf.classes_)
        shape = (len(trees), n_nodes)
        left = np.full(shape, -1, np.int32)
        right = np.full(shape, -1, np.int32)
        feature = np.zeros(shape, np.int32)
        threshold = np.zeros(shape)
        value = np.zeros(shape + (n_cls,))
        for i, t in enumerate(trees):
            n = t.node_count
            left[i, :n], right[i, :n] = t.children_left, t.children_right
            feature[i, :n] = np.maximum(t.feature, 0)
            threshold[i, :n] = t.threshold
            v = t.value[:, 0, :]
            value[i, :n] = v / v.sum(axis=1, keepdims=True)
        return cls(
            {
                "forest_left": left,
                "forest_right": right,
                "forest_feature": feature,
                "forest_threshold": threshold,
                "forest_value": value,
                "forest_classes": np.asarray(rf.classes_),
                "forest_depth": np.asarray(max(t.max_depth for t in trees)),
                "forest_scale": np.ones(rf.n_features_in_) if scale is None else scale,
            }
        )

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "forest_left": self.left,
            "forest_right": self.right,
            "forest_feature": self.feature,
            "forest_threshold": self.threshold,
            "forest_value": self.value,
            "forest_classes": self.classes,
            "forest_depth": np.asarray(self.depth),
            "forest_scale": self.scale,
        }

    def predict_proba(self, x: np.ndarray) -> np.ndarray:
        """x (n, features) -> class probabilities (n, classes), as scikit-learn computes them.

        Features are divided by ``scale``, then rounded to float32, as scikit-learn's trees do;
        the walk itself is compiled (compiled.py).
        """
        x = np.atleast_2d(np.asarray(x, float))
        if x.shape[1] != self.features:
            raise ValueError(f"the forest takes {self.features} features, not {x.shape[1]}")
        out = np.empty((len(x), self.value.shape[2]))
        forest_proba(x, *self.walk_arrays(), out)
        return out

    def walk_arrays(self) -> tuple[np.ndarray, ...]:
        """(scale, nodes, thresholds, value): what the compiled walk reads (compiled.py)."""
        return self.scale, self._nodes, self._thresholds, self.value

    def predict(self, x: np.ndarray) -> np.ndarray:
        return self.classes[np.argmax(self.predict_proba(x), axis=1)]

    def class_of(self, proba: np.ndarray) -> int:
        """The class :meth:`predict` gives for one sample's probabilities (classes,)."""
        return int(self.classes[proba.argmax()])


def walk_nodes(
    left: np.ndarray, right: np.ndarray, feature: np.ndarray, threshold: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The node rows the compiled walk reads: (trees, nodes, 4) int32 of (left, right,
    feature, threshold bits) and the same memory as float32. Each threshold is the largest
    float32 not above it: for the float32 features the trees compare, x <= that float32
    exactly when x <= the float64 threshold."""
    nodes = np.zeros(left.shape + (4,), np.int32)
    nodes[..., 0], nodes[..., 1], nodes[..., 2] = left, right, feature
    view = nodes.view(np.float32)
    t32 = threshold.astype(np.float32)
    view[..., 3] = np.where(t32 > threshold, np.nextafter(t32, np.float32(-np.inf)), t32)
    return nodes, view


class PackedKernelRidge:
    """An RBF kernel regressor as arrays: y = exp(-gamma |z - s|^2) @ dual + intercept, z the
    scaled input. Packs StandardScaler + KernelRidge(rbf), or StandardScaler + Nystroem(rbf) +
    Ridge (support = the Nystroem components, dual = normalization @ coef.T)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.mean = np.asarray(arrays["krr_mean"], float)
        self.scale = np.asarray(arrays["krr_scale"], float)
        self.support = np.asarray(arrays["krr_support"], float)
        self.dual = arrays["krr_dual"]
        self.gamma = float(arrays["krr_gamma"])
        self.intercept = np.asarray(arrays["krr_intercept"], float)
        # exp(-gamma |z - s|^2) = exp(2 gamma z.s - gamma |s|^2 - gamma |z|^2): one product
        self._twice_gamma_support_t = np.ascontiguousarray(2.0 * self.gamma * self.support.T)
        self._minus_gamma_sq = -self.gamma * np.einsum("ij,ij->i", self.support, self.support)
        self._dual = np.ascontiguousarray(self.dual, float)
        m, f = self.support.shape if self.support.ndim == 2 else (0, 0)
        if not m or self._dual.ndim != 2 or self._dual.shape[0] != m:
            raise ValueError(f"kernel ridge support {self.support.shape} and dual "
                             f"{self._dual.shape} do not match")  # fmt: skip
        if self.mean.shape != (f,) or self.scale.shape != (f,):
            raise ValueError("kernel ridge scaler does not match its support's features")
        if self.intercept.shape != (self._dual.shape[1],):
            raise ValueError("kernel ridge intercept does not match its targets")

    @classmethod
    def from_sklearn(cls, pipe: Pipeline | TransformedTargetRegressor) -> PackedKernelRidge:
        """Pack a fitted pipeline, or one inside a TransformedTargetRegressor whose
        transformer only shifts the targets (StandardScaler(with_std=False))."""
        offset = 0.0
        if isinstance(pipe, TransformedTargetRegressor):
            shift = pipe.transformer_
            if not isinstance(shift, StandardScaler) or shift.with_std:
                raise ValueError("only a target shift (StandardScaler(with_std=False)) packs")
            offset, pipe = shift.mean_, pipe.regressor_
        steps = [step for _, step in pipe.steps]
        scaler, model = steps[0], steps[-1]
        if isinstance(model, KernelRidge):
            if model.kernel != "rbf":
                raise ValueError("only the rbf kernel can be packed")
            support, gamma = np.asarray(model.X_fit_, float), model.gamma
            dual = model.dual_coef_.reshape(len(model.dual_coef_), -1)
            intercept = np.zeros(dual.shape[1])
        elif isinstance(model, Ridge) and len(steps) == 3 and isinstance(steps[1], Nystroem):
            nys = steps[1]
            support, gamma = nys.components_, nys.gamma
            coef = np.atleast_2d(model.coef_)
            dual = nys.normalization_.T @ coef.T
            intercept = np.atleast_1d(model.intercept_).astype(float)
        else:
            raise ValueError("pack StandardScaler + KernelRidge, or + Nystroem + Ridge")
        return cls(
            {
                "krr_mean": scaler.mean_,
                "krr_scale": scaler.scale_,
                "krr_support": support,
                "krr_dual": dual,
                "krr_gamma": np.asarray(gamma),
                "krr_intercept": intercept + offset,
            }
        )

    @classmethod
    def constant(cls, values: np.ndarray, features: int) -> PackedKernelRidge:
        """A regressor that always predicts ``values`` (for models trained without glove)."""
        values = np.asarray(values, float)
        return cls(
            {
                "krr_mean": np.zeros(features),
                "krr_scale": np.ones(features),
                "krr_support": np.zeros((1, features)),
                "krr_dual": np.zeros((1, len(values))),
                "krr_gamma": np.asarray(1.0),
                "krr_intercept": values,
            }
        )

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "krr_mean": self.mean,
            "krr_scale": self.scale,
            "krr_support": self.support,
            "krr_dual": self.dual,
            "krr_gamma": np.asarray(self.gamma),
            "krr_intercept": self.intercept,
        }

    def predict(self, x: np.ndarray) -> np.ndarray:
        """x (n, features) -> (n, targets)."""
        x = np.atleast_2d(np.asarray(x, float))
        if x.shape[1] != self.support.shape[1]:
            raise ValueError(f"the regressor takes {self.support.shape[1]} features, not "
                             f"{x.shape[1]}")  # fmt: skip
        out = np.empty((len(x), self._dual.shape[1]))
        rbf_kernel_sum(x, *self.kernel_arrays(), out)
        return out

    def kernel_arrays(self) -> tuple:
        """(mean, scale, 2 gamma support.T, -gamma |support|^2, gamma, dual, intercept): what
        the compiled kernel sum reads (compiled.py)."""
        return (self.mean, self.scale, self._twice_gamma_support_t, self._minus_gamma_sq,
                self.gamma, self._dual, self.intercept)  # fmt: skip
