"""The packed models' inner loops, compiled with numba: a forest's walk from root to leaf and
an RBF kernel sum cost what their arithmetic costs (~100 trees x their depth; support vectors x
features), not a numpy call per tree level or per intermediate array.

The compiled code is cached on disk (numba ``cache=True``: beside this file, or in the user's
cache directory when that is read-only), so only the first process on a machine compiles it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def forest_proba(
    x: np.ndarray,
    scale: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    feature: np.ndarray,
    threshold: np.ndarray,
    value: np.ndarray,
    out: np.ndarray,
) -> None:
    """Mean over trees of the leaf class fractions: x (n, features) float64, divided by
    ``scale`` (features,) and rounded to float32 as scikit-learn's trees see it; node arrays
    (trees, nodes), value (trees, nodes, classes); writes out (n, classes). A node whose
    ``left`` is negative is a leaf; trees are summed in order, as scikit-learn sums them.
    Four trees are walked side by side: their memory reads overlap instead of waiting on
    each other (about twice as fast as one at a time)."""
    trees, classes = left.shape[0], value.shape[2]
    xs = np.empty(x.shape[1])
    for r in range(x.shape[0]):
        for f in range(x.shape[1]):
            xs[f] = np.float32(x[r, f] / scale[f])
        for c in range(classes):
            out[r, c] = 0.0
        for t in range(0, trees - trees % 4, 4):
            n0 = n1 = n2 = n3 = 0
            while True:
                d0, d1, d2, d3 = left[t, n0], left[t + 1, n1], left[t + 2, n2], left[t + 3, n3]
                if d0 < 0 and d1 < 0 and d2 < 0 and d3 < 0:
                    break
                if d0 >= 0:
                    n0 = d0 if xs[feature[t, n0]] <= threshold[t, n0] else right[t, n0]
                if d1 >= 0:
                    n1 = d1 if xs[feature[t + 1, n1]] <= threshold[t + 1, n1] else right[t + 1, n1]
                if d2 >= 0:
                    n2 = d2 if xs[feature[t + 2, n2]] <= threshold[t + 2, n2] else right[t + 2, n2]
                if d3 >= 0:
                    n3 = d3 if xs[feature[t + 3, n3]] <= threshold[t + 3, n3] else right[t + 3, n3]
            for c in range(classes):
                out[r, c] += value[t, n0, c]
                out[r, c] += value[t + 1, n1, c]
                out[r, c] += value[t + 2, n2, c]
                out[r, c] += value[t + 3, n3, c]
        for t in range(trees - trees % 4, trees):
            n = 0
            while left[t, n] >= 0:
                n = left[t, n] if xs[feature[t, n]] <= threshold[t, n] else right[t, n]
            for c in range(classes):
                out[r, c] += value[t, n, c]
        for c in range(classes):
            out[r, c] /= trees


@njit(cache=True, nogil=True)
def rbf_kernel_sum(
    x: np.ndarray,
    mean: np.ndarray,
    scale: np.ndarray,
    twice_gamma_support_t: np.ndarray,
    minus_gamma_sq: np.ndarray,
    gamma: float,
    dual: np.ndarray,
    intercept: np.ndarray,
    out: np.ndarray,
) -> None:
    """out (n, targets) = exp(-gamma |z - s|^2) @ dual + intercept for z = (x - mean) / scale,
    x (n, features), the support s (m, features) given as 2 gamma s.T (features, m) and
    -gamma |s|^2 (m,); dual (m, targets)."""
    features, m = twice_gamma_support_t.shape
    a = np.empty(m)
    z = np.empty(features)
    for r in range(x.shape[0]):
        zz = 0.0
        for f in range(features):
            z[f] = (x[r, f] - mean[f]) / scale[f]
            zz += z[f] * z[f]
        for j in range(m):
            a[j] = minus_gamma_sq[j] - gamma * zz
        for f in range(features):
            zf = z[f]
            for j in range(m):
                a[j] += zf * twice_gamma_support_t[f, j]
        for t in range(out.shape[1]):
            out[r, t] = intercept[t]
        for j in range(m):
            k = math.exp(min(a[j], 0.0))
            for t in range(out.shape[1]):
                out[r, t] += k * dual[j, t]
