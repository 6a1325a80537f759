"""Method 1 model: random-forest gesture classifier + RBF kernel ridge for (sigma, epsilon).

Fitting follows the paper: features are the low-passed EMG envelope; targets are the glove
angles projected into T; the classifier learns from all data, the regressor only from normal
motion; KRR's alpha and gamma come from cross-validation (contiguous folds, since neighbouring
samples are correlated). Exact KRR on 24,000 samples needs ~13 GB, so the regressor is fitted
on at most ``krr_max_samples`` evenly spaced samples of the smooth envelope (``krr_solver``
"subsample", the default); "nystroem" refits a Nystroem approximation (``nystroem_components``)
with ridge on all normal samples, "exact" refits exact KRR on all of them (memory grows with the
square of the samples: ~2.6 GB for 18,000). alpha and gamma always come from the cross-validation
on the subsample. bench/krr_scaling.py compares the three.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_approximation import Nystroem
from sklearn.kernel_ridge import KernelRidge
from sklearn.linear_model import Ridge
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.artifact import load_artifact, save_artifact
from services.decoder.filters import EnvelopeFilter
from services.decoder.packed_models import PackedForest, PackedKernelRidge

METHOD = "hybrid"


@dataclass(frozen=True)
class HybridParams:
    filter_window_s: float = 0.5
    filter_cutoff_hz: float = 2.0
    n_trees: int = 100
    min_samples_leaf: int = 5
    rotation_augment: bool = True
    classifier_max_samples: int = 60_000
    krr_max_samples: int = 2000
    krr_solver: str = "subsample"
    gesture_only_psi: tuple[float, float] = (0.6, 0.2)  # sigma, epsilon held without glove
    nystroem_components: int = 1000
    cv_folds: int = 5
    krr_alphas: tuple[float, ...] = (1e-3, 1e-2, 1e-1, 1.0)
    krr_gammas: tuple[float, ...] = (0.03, 0.1, 0.3, 1.0)
    seed: int = 0


@dataclass
class HybridModel:
    """A fitted Method 1 model; ``predict_*`` take envelope features (n, channels)."""

    forest: PackedForest
    krr: PackedKernelRidge
    label_names: tuple[str, ...]
    rate_hz: float
    channels: int
    params: HybridParams
    summary: dict[str, Any] = field(default_factory=dict)

    def make_filter(self) -> EnvelopeFilter:
        return EnvelopeFilter(
            self.rate_hz, self.channels, self.params.filter_window_s, self.params.filter_cutoff_hz
        )

    def predict_gesture(self, features: np.ndarray) -> list[str]:
        return [self.label_names[int(i)] for i in self.forest.predict(features)]

    def predict_regression(self, features: np.ndarray) -> np.ndarray:
        """(n, channels) -> (n, 2): sigma, epsilon."""
        return self.krr.predict(features)

    def to_artifact(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        header = {
            "params": asdict(self.params),
            "label_names": list(self.label_names),
            "rate_hz": self.rate_hz,
            "channels": self.channels,
            "training": self.summary,
        }
        return {**self.forest.arrays(), **self.krr.arrays()}, header

    def save(self, path: str | Path) -> Path:
        arrays, header = self.to_artifact()
        return save_artifact(path, METHOD, arrays, header)

    @classmethod
    def load(cls, path: str | Path) -> HybridModel:
        header, arrays = load_artifact(path, METHOD)
        return cls.from_artifact(header, arrays)

    @classmethod
    def from_artifact(cls, header: dict[str, Any], arrays: dict[str, np.ndarray]) -> HybridModel:
        params = params_from_header(header)
        return cls(
            forest=PackedForest(arrays),
            krr=PackedKernelRidge(arrays),
            label_names=tuple(header["label_names"]),
            rate_hz=float(header["rate_hz"]),
            channels=int(header["channels"]),
            params=params,
            summary=header.get("training", {}),
        )


def params_from_header(header: dict[str, Any]) -> HybridParams:
    """The HybridParams stored in a model file's header (JSON lists back to tuples)."""
    known = {f.name for f in fields(HybridParams)}
    return HybridParams(
        **{
            k: tuple(v) if isinstance(v, list) else v
            for k, v in header["params"].items()
            if k in known
        }
    )


def envelope_features(rec: Recording, params: HybridParams) -> np.ndarray:
    """The causal envelope of a whole recording, exactly as the online decoder computes it."""
    filt = EnvelopeFilter(
        rec.rate_hz, rec.emg.shape[1], params.filter_window_s, params.filter_cutoff_hz
    )
    return filt(rec.emg)


def subspace_targets(rec: Recording, human: SubspaceMap) -> np.ndarray:
    """Glove angles at the EMG stamps projected into T: (N, 3) alpha, sigma, epsilon."""
    return human.to_subspace(rec.glove_at_emg())


def regression_mask(rec: Recording, params: HybridParams, normal_label: int) -> np.ndarray:
    """Normal-motion samples, minus the filter's warm-up and a window after each gesture."""
    margin = int(round(params.filter_window_s * rec.rate_hz))
    gesture = rec.labels != normal_label
    recent = np.convolve(gesture.astype(float), np.ones(margin + 1), mode="full")[: len(gesture)]
    mask = recent == 0
    mask[:margin] = False
    return mask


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


def fit_classifier(x: np.ndarray, labels: np.ndarray, params: HybridParams) -> PackedForest:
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


def fit_regressor(x: np.ndarray, y: np.ndarray, params: HybridParams) -> GridSearchCV:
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


KRR_SOLVERS = ("subsample", "nystroem", "exact")


def refit_regressor(
    search: GridSearchCV, x: np.ndarray, y: np.ndarray, params: HybridParams, progress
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


def fit_hybrid(
    rec: Recording,
    human: SubspaceMap,
    params: HybridParams | None = None,
    progress: Callable[[str], None] = lambda _: None,
) -> HybridModel:
    """Fit on a recording with glove data, projected into T through ``human``."""
    return fit_hybrid_targets(rec, subspace_targets(rec, human), params, progress)


def fit_hybrid_targets(
    rec: Recording,
    psi: np.ndarray,
    params: HybridParams | None = None,
    progress: Callable[[str], None] = lambda _: None,
) -> HybridModel:
    """Fit on a recording's EMG and labels with psi targets (N, 3) per EMG sample.

    Without targets (a recording with no glove) the model is gesture-only: the classifier is
    trained as usual and sigma, epsilon stay at ``gesture_only_psi`` outside the gestures.
    """
    params = params or HybridParams()
    if "normal" not in rec.label_names:
        raise ValueError(f"recording labels {rec.label_names} have no 'normal' class")
    t0 = time.perf_counter()
    x = envelope_features(rec, params)
    warm = int(round(params.filter_window_s * rec.rate_hz))
    labelled = rec.labels >= 0
    labelled[:warm] = False
    classes = np.unique(rec.labels[labelled])
    if len(classes) < 2:
        raise ValueError("the recording has fewer than two gesture classes")
    progress(f"random forest on {labelled.sum()} samples, {len(classes)} classes")
    rf = fit_classifier(x[labelled], rec.labels[labelled], params)

    normal = rec.label_names.index("normal")
    mask = regression_mask(rec, params, normal)
    if psi is None:
        progress(f"no glove data: a gesture-only model, sigma, epsilon = {params.gesture_only_psi}")
        krr = PackedKernelRidge.constant(params.gesture_only_psi, x.shape[1])
        best, search, idx = {"kernelridge__alpha": None, "kernelridge__gamma": None}, None, []
    else:
        y = np.asarray(psi, float)[:, 1:]
        idx = np.flatnonzero(mask)
        if len(idx) < 50:
            raise ValueError("the recording has too little normal motion to fit the regressor")
        idx = idx[np.linspace(0, len(idx) - 1, min(len(idx), params.krr_max_samples)).astype(int)]
        progress(
            f"kernel ridge on {len(idx)} of {mask.sum()} normal samples, "
            f"{len(params.krr_alphas) * len(params.krr_gammas)} (alpha, gamma) pairs x "
            f"{params.cv_folds} folds"
        )
        search = fit_regressor(x[idx], y[idx], params)
        best = search.best_params_
        krr = refit_regressor(search, x[mask], y[mask], params, progress)
    summary = {
        "samples": int(len(rec.emg)),
        "duration_s": rec.duration_s,
        "class_counts": {rec.label_names[c]: int((rec.labels == c).sum()) for c in classes},
        "regression_samples": 0
        if psi is None
        else int(len(idx) if params.krr_solver == "subsample" else mask.sum()),
        "krr_solver": params.krr_solver,
        "krr_alpha": best["kernelridge__alpha"],
        "krr_gamma": best["kernelridge__gamma"],
        "cv_rmse": None if search is None else float(-search.best_score_),
        "gesture_only": psi is None,
        "fit_time_s": time.perf_counter() - t0,
        "recording_meta": rec.meta,
    }
    if search is not None:
        progress(f"chose alpha={best['kernelridge__alpha']}, gamma={best['kernelridge__gamma']}")
    return HybridModel(
        forest=rf,
        krr=krr,
        label_names=tuple(rec.label_names),
        rate_hz=rec.rate_hz,
        channels=int(rec.emg.shape[1]),
        params=params,
        summary=summary,
    )
