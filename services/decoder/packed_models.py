"""Fitted scikit-learn models packed into plain arrays: safe to save, fast to evaluate.

A random forest and an RBF kernel ridge are fitted with scikit-learn, then their learned
parameters are copied into numpy arrays. Loading needs no pickle, and one-sample prediction
costs tens of microseconds instead of milliseconds (docs/architecture.md, model cost).
"""

from __future__ import annotations

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_approximation import Nystroem
from sklearn.kernel_ridge import KernelRidge
from sklearn.linear_model import Ridge
from sklearn.pipeline import Pipeline


class PackedForest:
    """A RandomForestClassifier as padded node arrays (trees, nodes), fitted on features
    divided by ``scale`` (features,), which :meth:`predict_proba` divides by too (ones in
    files written before it existed)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.left = arrays["forest_left"]
        self.right = arrays["forest_right"]
        self.feature = arrays["forest_feature"]
        self.threshold = arrays["forest_threshold"]
        self.value = arrays["forest_value"]  # (trees, nodes, classes), leaf class fractions
        self.classes = arrays["forest_classes"]
        self.depth = int(arrays["forest_depth"])
        self.scale = arrays.get("forest_scale")
        self._rows = np.arange(self.left.shape[0])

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
        out = {
            "forest_left": self.left,
            "forest_right": self.right,
            "forest_feature": self.feature,
            "forest_threshold": self.threshold,
            "forest_value": self.value,
            "forest_classes": self.classes,
            "forest_depth": np.asarray(self.depth),
        }
        if self.scale is not None:
            out["forest_scale"] = self.scale
        return out

    def predict_proba(self, x: np.ndarray, batch: int = 4096) -> np.ndarray:
        """x (n, features) -> class probabilities (n, classes), as scikit-learn computes them.

        Features are divided by ``scale``, then rounded to float32, as scikit-learn's trees do.
        """
        x = np.atleast_2d(np.asarray(x, float))
        if self.scale is not None:
            x = x / self.scale
        x = x.astype(np.float32).astype(float)
        out = np.empty((len(x), self.value.shape[2]))
        trees = self._rows[None, :]
        for start in range(0, len(x), batch):
            xb = x[start : start + batch]
            rows = np.arange(len(xb))[:, None]
            node = np.zeros((len(xb), len(self._rows)), np.int32)
            for _ in range(self.depth):
                go_left = xb[rows, self.feature[trees, node]] <= self.threshold[trees, node]
                nxt = np.where(go_left, self.left[trees, node], self.right[trees, node])
                node = np.where(nxt >= 0, nxt, node)
            out[start : start + batch] = self.value[trees, node].mean(axis=1)
        return out

    def predict(self, x: np.ndarray) -> np.ndarray:
        return self.classes[np.argmax(self.predict_proba(x), axis=1)]


class PackedKernelRidge:
    """An RBF kernel regressor as arrays: y = exp(-gamma |z - s|^2) @ dual + intercept, z the
    scaled input. Packs StandardScaler + KernelRidge(rbf), or StandardScaler + Nystroem(rbf) +
    Ridge (support = the Nystroem components, dual = normalization @ coef.T)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.mean = arrays["krr_mean"]
        self.scale = arrays["krr_scale"]
        self.support = arrays["krr_support"]
        self.dual = arrays["krr_dual"]
        self.gamma = float(arrays["krr_gamma"])
        self.intercept = arrays["krr_intercept"]
        self._sq = np.einsum("ij,ij->i", self.support, self.support)

    @classmethod
    def from_sklearn(cls, pipe: Pipeline) -> PackedKernelRidge:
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
                "krr_intercept": intercept,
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
        z = (np.atleast_2d(np.asarray(x, float)) - self.mean) / self.scale
        d2 = np.einsum("ij,ij->i", z, z)[:, None] + self._sq[None, :] - 2.0 * z @ self.support.T
        return np.exp(-self.gamma * np.maximum(d2, 0.0)) @ self.dual + self.intercept
