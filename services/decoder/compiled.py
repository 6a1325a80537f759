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
    nodes: np.ndarray,
    thresholds: np.ndarray,
    value: np.ndarray,
    out: np.ndarray,
) -> None:
    """Mean over trees of the leaf class fractions: x (n, features) float64, divided by
    ``scale`` (features,) and rounded to float32 as scikit-learn's trees see it; ``nodes``
    (trees, nodes, 4) int32 rows of (left, right, feature, -) and ``thresholds`` the same
    memory as float32, its last column the threshold (one 16-byte row per node: a step of
    the walk reads one cache line); value (trees, nodes, classes); writes out (n, classes).
    A node whose left child is negative is a leaf; trees are summed in order, as
    scikit-learn sums them. Four trees are walked side by side: their memory reads overlap
    instead of waiting on each other."""
    trees, classes = nodes.shape[0], value.shape[2]
    xs = np.empty(x.shape[1], np.float32)
    for r in range(x.shape[0]):
        for f in range(x.shape[1]):
            xs[f] = np.float32(x[r, f] / scale[f])
        for c in range(classes):
            out[r, c] = 0.0
        for t in range(0, trees - trees % 4, 4):
            n0 = n1 = n2 = n3 = 0
            while True:
                d0, d1 = nodes[t, n0, 0], nodes[t + 1, n1, 0]
                d2, d3 = nodes[t + 2, n2, 0], nodes[t + 3, n3, 0]
                if d0 < 0 and d1 < 0 and d2 < 0 and d3 < 0:
                    break
                if d0 >= 0:
                    go = xs[nodes[t, n0, 2]] <= thresholds[t, n0, 3]
                    n0 = d0 if go else nodes[t, n0, 1]
                if d1 >= 0:
                    go = xs[nodes[t + 1, n1, 2]] <= thresholds[t + 1, n1, 3]
                    n1 = d1 if go else nodes[t + 1, n1, 1]
                if d2 >= 0:
                    go = xs[nodes[t + 2, n2, 2]] <= thresholds[t + 2, n2, 3]
                    n2 = d2 if go else nodes[t + 2, n2, 1]
                if d3 >= 0:
                    go = xs[nodes[t + 3, n3, 2]] <= thresholds[t + 3, n3, 3]
                    n3 = d3 if go else nodes[t + 3, n3, 1]
            for c in range(classes):
                out[r, c] += value[t, n0, c]
                out[r, c] += value[t + 1, n1, c]
                out[r, c] += value[t + 2, n2, c]
                out[r, c] += value[t + 3, n3, c]
        for t in range(trees - trees % 4, trees):
            n = 0
            while nodes[t, n, 0] >= 0:
                go = xs[nodes[t, n, 2]] <= thresholds[t, n, 3]
                n = nodes[t, n, 0] if go else nodes[t, n, 1]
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


@njit(cache=True, nogil=True)
def envelope_frame(x: np.ndarray, history: np.ndarray, b_rev: np.ndarray, out: np.ndarray) -> None:
    """One short frame of the rectified, FIR-filtered EMG envelope, in place: x (k, C) raw
    samples, history (taps - 1, C) the last rectified samples (shifted on by k), b_rev
    (taps,) the taps reversed; writes out (k, C). Row i is sum_j b_rev[j] * |s|[i + j] over
    the history followed by the frame, as ``EnvelopeFilter``'s matrix product."""
    k, channels = x.shape
    h = history.shape[0]
    for i in range(k):
        lead = max(h - i, 0)
        for c in range(channels):
            acc = 0.0
            for j in range(lead):
                acc += b_rev[j] * history[i + j, c]
            for j in range(lead, h + 1):
                acc += b_rev[j] * abs(x[i + j - h, c])
            out[i, c] = acc
    if k >= h:
        for r in range(h):
            for c in range(channels):
                history[r, c] = abs(x[k - h + r, c])
    else:
        for r in range(h - k):
            for c in range(channels):
                history[r, c] = history[r + k, c]
        for r in range(k):
            for c in range(channels):
                history[h - k + r, c] = abs(x[r, c])


@njit(cache=True, nogil=True)
def median_push(ring: np.ndarray, count: int, value: np.ndarray, out: np.ndarray) -> None:
    """Store ``value`` (d,) as the ``count``-th row of ``ring`` (size, d) (its oldest row
    replaced once full) and write the median per column of the rows kept into out (d,)."""
    size = ring.shape[0]
    ring[count % size] = value
    n = min(count + 1, size)
    column = np.empty(n)
    for d in range(ring.shape[1]):
        for r in range(n):
            column[r] = ring[r, d]
        column.sort()
        if n % 2:
            out[d] = column[n // 2]
        else:
            out[d] = 0.5 * (column[n // 2 - 1] + column[n // 2])


@njit(cache=True, nogil=True)
def frame_step(
    x: np.ndarray,
    history: np.ndarray,
    b_rev: np.ndarray,
    envelope: np.ndarray,
    forest_scale: np.ndarray,
    nodes: np.ndarray,
    thresholds: np.ndarray,
    value: np.ndarray,
    proba: np.ndarray,
    krr_mean: np.ndarray,
    krr_scale: np.ndarray,
    twice_gamma_support_t: np.ndarray,
    minus_gamma_sq: np.ndarray,
    gamma: float,
    dual: np.ndarray,
    intercept: np.ndarray,
    regression: np.ndarray,
) -> None:
    """A live frame in one call: :func:`envelope_frame` of x (k, C) into envelope (k, C),
    then on its newest row :func:`forest_proba` into proba (1, classes) unless the forest
    has no trees, and :func:`rbf_kernel_sum` into regression (1, targets) unless the kernel
    ridge has no targets."""
    envelope_frame(x, history, b_rev, envelope)
    last = envelope[envelope.shape[0] - 1 :]
    if nodes.shape[0]:
        forest_proba(last, forest_scale, nodes, thresholds, value, proba)
    if regression.shape[1]:
        rbf_kernel_sum(last, krr_mean, krr_scale, twice_gamma_support_t, minus_gamma_sq,
                       gamma, dual, intercept, regression)  # fmt: skip
