"""Learning blocks the EMG methods share, on arrays: the causal envelope as features, the
normal-motion mask, the random-forest classifier (with armband rotations) and the
cross-validated RBF kernel ridge. Pure: arrays in, packed models out.

Kernel ridge follows the paper: alpha and gamma by cross-validation on contiguous folds (the
samples are correlated in time). Exact KRR on 24,000 samples needs ~13 GB, so the regressor is
fitted on at most ``krr_max_samples`` evenly spaced samples of the smooth envelope
(``krr_solver`` "subsample", the default); "nystroem" refits a Nystroem approximation
(``nystroem_components``) with ridge on all normal samples, "exact" refits exact KRR on all of
them (memory grows with the square of the samples: ~2.6 GB for 18,000). bench/krr_scaling.py
compares the three.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_approximation import Nystroem
from sklearn.kernel_ridge import KernelRidge
from sklearn.linear_model import Ridge
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from services.decoder.filters import EnvelopeFilter
from services.decoder.packed_models import PackedForest, PackedKernelRidge

KRR_SOLVERS = ("subsample", "nystroem", "exact")
Progress = Callable[[str], None]


@dataclass(frozen=True)
class LearnerParams:
    """Settings of the shared learning blocks; each method exposes those it uses as its own
    estimator parameters. Filter window s, cut-off Hz."""

    filter_window_s: float = 0.5
    filter_cutoff_hz: float = 2.0
    n_trees: int = 100
    min_samples_leaf: int = 5
    rotation_augment: bool = True
    classifier_max_samples: int = 60_000
    krr_max_samples: int = 2000
    krr_solver: str = "subsample"
    nystroem_components: int = 1000
    cv_folds: int = 5
    krr_alphas: tuple[float, ...] = (1e-3, 1e-2, 1e-1, 1.0)
    krr_gammas: tuple[float, ...] = (0.03, 0.1, 0.3, 1.0)
    seed: int = 0

    @classmethod
    def of(cls, params: dict[str, Any]) -> LearnerParams:
        """The learner settings among an estimator's ``get_params()`` (defaults elsewhere)."""
        known = cls.__dataclass_fields__
        return cls(
            **{k: tuple(v) if isinstance(v, list) else v for k, v in params.items() if k in known}
        )


def envelope_features(emg: np.ndarray, rate_hz: float, params: LearnerParams) -> np.ndarray:
    """The causal envelope (n, C) of raw EMG (n, C), exactly as the streaming decoders see it."""
    emg = np.asarray(emg)
    filt = EnvelopeFilter(rate_hz, emg.shape[1], params.filter_window_s, params.filter_cutoff_hz)
    return filt(emg)


def warm_up_samples(rate_hz: float, params: LearnerParams) -> int:
    """Samples at the start where the envelope filter is still settling."""
    return int(round(params.filter_window_s * rate_hz))


def regression_mask(
    labels: np.ndarray, normal_label: int, rate_hz: float, params: LearnerParams
) -> np.ndarray:
    """Normal-motion samples (n,) bool, minus the filter's warm-up and a window after each
    gesture."""
    margin = warm_up_samples(rate_hz, params)
    gesture = np.asarray(labels) != normal_label
    recent = np.convolve(gesture.astype(float), np.ones(margin + 1), mode="full")[: len(gesture)]
    mask = recent == 0
    mask[:margin] = False
    return mask


def evenly_spaced(idx: np.ndarray, at_most: int) -> np.ndarray:
    """At most ``at_most`` of the indices ``idx``, evenly spaced over them."""
    return idx[np.linspace(0, len(idx) - 1, min(len(idx), at_most)).astype(int)]


def channel_rotations(
    x: np.ndarray, labels: np.ndarray, max_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every circular shift of the channels (an armband worn rotated), evenly thinned.

    x (n, channels) -> (m, channels) with m <= max(max_samples, n).
    """
    shifts = x.shape[1]
    xs = np.concatenate([np.roll(x, k, axis=1) for k in range(shifts)])
    ys = np.tile(labels, shifts)
    keep = np.linspace(0, len(xs) - 1, min(len(xs), max(max_samples, len(x)))).astype(int)
    return xs[keep], ys[keep]


def fit_classifier(x: np.ndarray, labels: np.ndarray, params: LearnerParams) -> PackedForest:
    """Random forest on envelope features (n, channels) -> packed for safe, fast use.

    With ``rotation_augment`` it also learns every rotation of the band, so a model still
    recognises gestures after the armband was taken off and put back on turned.
    """
    if params.rotation_augment:
        x, labels = channel_rotations(x, labels, params.classifier_max_samples)
    rf = RandomForestClassifier(
        n_estimators=params.n_trees,
        min_samples_leaf=params.min_samples_leaf,
        n_jobs=-1,
        random_state=params.seed,
    ).fit(x, labels)
    return PackedForest.from_sklearn(rf)


def fit_regressor(x: np.ndarray, y: np.ndarray, params: LearnerParams) -> GridSearchCV:
    """Scaled RBF kernel ridge, alpha and gamma by cross-validation on contiguous folds."""
    grid = {
        "kernelridge__alpha": list(params.krr_alphas),
        "kernelridge__gamma": list(params.krr_gammas),
    }
    return GridSearchCV(
        make_pipeline(StandardScaler(), KernelRidge(kernel="rbf")),
        grid,
        cv=KFold(params.cv_folds, shuffle=False),
        scoring="neg_root_mean_squared_error",
        n_jobs=1,
    ).fit(x, y)


def refit_regressor(
    search: GridSearchCV, x: np.ndarray, y: np.ndarray, params: LearnerParams, progress: Progress
) -> PackedKernelRidge:
    """The regressor to keep: the CV winner itself, or a refit on all normal samples."""
    if params.krr_solver not in KRR_SOLVERS:
        raise ValueError(f"krr_solver {params.krr_solver!r} is not one of {KRR_SOLVERS}")
    best = search.best_params_
    alpha, gamma = best["kernelridge__alpha"], best["kernelridge__gamma"]
    if params.krr_solver == "subsample":
        return PackedKernelRidge.from_sklearn(search.best_estimator_)
    progress(f"refitting {params.krr_solver} kernel ridge on all {len(x)} normal samples")
    if params.krr_solver == "exact":
        pipe = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", alpha=alpha, gamma=gamma))
    else:
        m = min(params.nystroem_components, len(x))
        pipe = make_pipeline(
            StandardScaler(),
            Nystroem(gamma=gamma, n_components=m, random_state=params.seed),
            Ridge(alpha=alpha),
        )
    return PackedKernelRidge.from_sklearn(pipe.fit(x, y))


def fit_kernel_ridge(
    x: np.ndarray, y: np.ndarray, mask: np.ndarray, params: LearnerParams, progress: Progress
) -> tuple[PackedKernelRidge, dict[str, Any]]:
    """Kernel ridge from features x (n, C) to targets y (n, m) on the ``mask`` samples:
    cross-validated on at most ``krr_max_samples`` of them, refitted per ``krr_solver``.
    Returns the packed regressor and what was chosen (for a model's header)."""
    idx = evenly_spaced(np.flatnonzero(mask), params.krr_max_samples)
    progress(
        f"kernel ridge on {len(idx)} of {mask.sum()} samples, "
        f"{len(params.krr_alphas) * len(params.krr_gammas)} (alpha, gamma) pairs x "
        f"{params.cv_folds} folds"
    )
    search = fit_regressor(x[idx], y[idx], params)
    best = search.best_params_
    progress(f"chose alpha={best['kernelridge__alpha']}, gamma={best['kernelridge__gamma']}")
    krr = refit_regressor(search, x[mask], y[mask], params, progress)
    chosen = {
        "regression_samples": int(len(idx) if params.krr_solver == "subsample" else mask.sum()),
        "krr_solver": params.krr_solver,
        "krr_alpha": best["kernelridge__alpha"],
        "krr_gamma": best["kernelridge__gamma"],
        "cv_rmse": float(-search.best_score_),
    }
    return krr, chosen


def training_summary(
    labels: np.ndarray | None, label_names: tuple[str, ...], n: int, rate_hz: float, t0: float
) -> dict[str, Any]:
    """What a model was trained on, for its file's header: samples, duration s, class counts,
    fit time s (``t0``: ``time.perf_counter()`` when the fit began)."""
    counts: dict[str, int] = {}
    if labels is not None:
        labels = np.asarray(labels)
        names = list(label_names)
        counts = {
            names[k]: int((labels == k).sum()) for k in np.unique(labels) if 0 <= k < len(names)
        }
    return {
        "samples": int(n),
        "duration_s": round(n / rate_hz, 3),
        "class_counts": counts,
        "fit_time_s": round(time.perf_counter() - t0, 3),
    }
