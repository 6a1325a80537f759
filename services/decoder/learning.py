"""Learning blocks the EMG methods share, on arrays: the features (the causal envelope by
default, features.py), the normal-motion mask, the random-forest classifier (with armband
rotations) and the cross-validated RBF kernel ridge. Pure: arrays in, packed models out.

The classifier and the regressors each have their features: ``features`` (the classifier's;
"auto" is Khushaba's TDPSD on raw EMG, which held other-day Myo sessions best, and the
log-amplitude context on an amplitude stream) and ``regression_features`` ("context", the log
amplitude with its recent history of context_features.py, which the regressors need on real
recordings; the paper's Method 1 uses the envelope for both, :data:`PAPER`).

Kernel ridge: alpha and gamma by cross-validation on ``krr_cv_samples`` evenly spaced
samples, in folds of whole ``cv_block_s`` stretches dealt round-robin (the samples are
correlated in time, so a fold never shares a stretch with its training; and every fold holds
every part of the session: NinaPro files run one movement after another, so the paper's
contiguous folds, ``cv_block_s`` 0, each hold out whole movements and chose worse settings,
0.53x against 0.50x the mean predictor on DB1); with
``krr_center`` the targets' training mean is taken out first and added back (an RBF model
without it falls back to 0, not to the mean, far from its training samples). The grid grows
past an edge when the best value lies on it (up to wide limits; a choice still on the edge is
reported), so the chosen values are inside what was searched. Exact KRR on 24,000 samples needs
~13 GB, so the regressor is fitted on at most ``krr_max_samples`` evenly spaced samples of the
smooth envelope (``krr_solver`` "subsample", the default); "nystroem" refits a Nystroem
approximation (``nystroem_components``) with ridge on all normal samples, "exact" refits exact
KRR on all of them (memory grows with the square of the samples: ~2.6 GB for 18,000).
bench/krr_scaling.py compares the three.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Any

import numpy as np
from sklearn.compose import TransformedTargetRegressor
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_approximation import Nystroem
from sklearn.kernel_ridge import KernelRidge
from sklearn.linear_model import Ridge
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.model_selection import KFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from services.decoder.context_features import (
    ContextFeatures,
    amplitude_stage,
    amplitude_warm_up,
    check_signal,
    fitted_floor,
)
from services.decoder.feature_specs import feature_names
from services.decoder.features import feature_extractor
from services.decoder.learner_params import KRR_SOLVERS, LearnerParams
from services.decoder.packed_models import PackedForest, PackedKernelRidge
from services.decoder.progress import Progress, Steps


def resolved_spec(spec: str, signal: str = "raw") -> str:
    """A feature spec with "auto" resolved for the stream's ``signal`` kind: TDPSD on raw EMG,
    the log-amplitude context on an amplitude (TDPSD's zero crossings and spectra mean nothing
    on an RMS amplitude). ValueError for an unknown spec or signal kind."""
    check_signal(signal)
    spec = spec.strip().lower()
    if spec == "auto":
        return "tdpsd" if signal == "raw" else "context"
    if spec != "context":
        try:
            feature_names(spec)
        except ValueError as exc:
            raise ValueError(f"{exc}; or auto, context (the log-amplitude context)") from exc
    return spec


def extractor(
    rate_hz: float,
    channels: int,
    params: LearnerParams,
    spec: str | None = None,
    signal: str = "raw",
    floor: float = 1.0,
):
    """The stateful extractor of ``spec`` (default ``params.features``) on a ``signal``
    stream: the context features (context_features.py, log ``floor`` in the amplitude's
    units) or those of features.py."""
    spec = resolved_spec(params.features if spec is None else spec, signal)
    if spec == "context":
        return ContextFeatures(
            rate_hz,
            channels,
            signal,
            floor,
            tuple(params.context_time_constants_s),
            params.amplitude_window_s,
            params.filter_window_s,
            params.filter_cutoff_hz,
            tuple(params.context_hold_s),
        )
    return feature_extractor(
        spec,
        rate_hz,
        channels,
        params.filter_window_s,
        params.filter_cutoff_hz,
        params.feature_window_s,
    )


def emg_features(
    emg: np.ndarray,
    rate_hz: float,
    params: LearnerParams,
    spec: str | None = None,
    signal: str = "raw",
    floor: float = 1.0,
) -> np.ndarray:
    """Features (n, F) of EMG (n, C), causal, exactly as the streaming decoders see them
    (:func:`extractor`)."""
    emg = np.asarray(emg)
    return extractor(rate_hz, emg.shape[1], params, spec, signal, floor)(emg)


def uses_context(params: LearnerParams, signal: str) -> bool:
    """Whether the classifier's or the regressors' features are the context features."""
    specs = (params.features, params.regression_features)
    return "context" in {resolved_spec(s, signal) for s in specs}


def amplitude_floor(emg: np.ndarray, rate_hz: float, params: LearnerParams, signal: str) -> float:
    """The context features' log floor fitted on training EMG (n, C), in its units (1.0,
    unused, when neither the classifier's nor the regressors' features are the context)."""
    if not uses_context(params, signal):
        return 1.0
    emg = np.asarray(emg, float)
    stage = amplitude_stage(
        rate_hz,
        emg.shape[1],
        signal,
        params.amplitude_window_s,
        params.filter_window_s,
        params.filter_cutoff_hz,
    )
    return fitted_floor(stage(emg), params.log_floor_fraction)


def warm_up_samples(
    rate_hz: float, params: LearnerParams, spec: str | None = None, signal: str = "raw"
) -> int:
    """Samples at the start where the features of ``spec`` (default ``params.features``) are
    still settling (the filter or window)."""
    spec = resolved_spec(params.features if spec is None else spec, signal)
    if spec == "envelope":
        return int(round(params.filter_window_s * rate_hz))
    if spec == "context":
        return amplitude_warm_up(rate_hz, signal, params.amplitude_window_s, params.filter_window_s)
    return max(3, int(round(params.feature_window_s * rate_hz)))


def regression_mask(
    labels: np.ndarray,
    normal_label: int,
    rate_hz: float,
    params: LearnerParams,
    signal: str = "raw",
) -> np.ndarray:
    """Normal-motion samples (n,) bool, minus the regression features' warm-up and as long
    a window after each gesture."""
    margin = warm_up_samples(rate_hz, params, params.regression_features, signal)
    gesture = np.asarray(labels) != normal_label
    recent = np.convolve(gesture.astype(float), np.ones(margin + 1), mode="full")[: len(gesture)]
    mask = recent == 0
    mask[:margin] = False
    return mask


def evenly_spaced(idx: np.ndarray, at_most: int) -> np.ndarray:
    """At most ``at_most`` of the indices ``idx``, evenly spaced over them."""
    return idx[np.linspace(0, len(idx) - 1, min(len(idx), at_most)).astype(int)]


def channel_rotations(
    x: np.ndarray, labels: np.ndarray, max_samples: int, channels: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Every circular shift of the channels (an armband worn rotated), evenly thinned.

    x (n, F) with F a multiple of ``channels`` (feature-major blocks, default F = channels) ->
    (m, F) with m <= max_samples; each block is shifted alike.
    """
    channels = channels or x.shape[1]
    n = len(x)
    keep = np.linspace(0, n * channels - 1, min(n * channels, max_samples)).astype(int)
    shift, row = np.divmod(keep, n)  # row ``row`` of the copy turned by ``shift`` electrodes
    blocks = x[row].reshape(len(keep), -1, channels)
    turned = (np.arange(channels)[None, :] - shift[:, None]) % channels
    xs = np.take_along_axis(blocks, turned[:, None, :], axis=2).reshape(len(keep), -1)
    return xs, np.asarray(labels)[row]


def grow_forest(
    forest: RandomForestClassifier,
    x: np.ndarray,
    labels: np.ndarray,
    progress: Progress,
    label: str = "random forest",
    batch: int = 25,
    sample_weight: np.ndarray | None = None,
) -> RandomForestClassifier:
    """Fit ``forest`` ``batch`` trees at a time (warm start: the same trees as one fit),
    reporting the trees grown with an ETA; ``sample_weight`` (n,) weighs the rows."""
    total = forest.n_estimators
    steps = Steps(f"{label}, trees", total, progress)
    forest.set_params(warm_start=True)
    for n in range(min(batch, total), total + batch, batch):
        forest.set_params(n_estimators=min(n, total)).fit(x, labels, sample_weight)
        steps.tick(len(forest.estimators_) - steps.done)
    return forest.set_params(warm_start=False)


def block_scale(x: np.ndarray, channels: int | None = None) -> np.ndarray:
    """A divisor (F,) per feature block of x (n, F): the block's standard deviation over its
    channels, the same for every channel (so a rotation of the band is scaled alike). Trees
    treat feature differences under 1e-7 as ties: EMG in volts needs this."""
    channels = channels or x.shape[1]
    blocks = np.asarray(x, float).reshape(len(x), -1, channels)
    sd = blocks.std(axis=(0, 2))
    return np.repeat(np.where(sd > 0, sd, 1.0), channels)


def training_rows(
    x: np.ndarray, labels: np.ndarray, params: LearnerParams, channels: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The at most ``classifier_max_samples`` rows a classifier learns from, evenly spaced:
    over every rotation of the band when ``rotation_augment``."""
    if params.rotation_augment:
        return channel_rotations(x, labels, params.classifier_max_samples, channels)
    idx = evenly_spaced(np.arange(len(x)), params.classifier_max_samples)
    return x[idx], np.asarray(labels)[idx]


def fit_classifier(
    x: np.ndarray,
    labels: np.ndarray,
    params: LearnerParams,
    channels: int | None = None,
    progress: Progress = lambda _: None,
) -> PackedForest:
    """Random forest on features (n, F) of ``channels`` electrodes -> packed for safe, fast use.

    With ``rotation_augment`` it also learns every rotation of the band, so a model still
    recognises gestures after the armband was taken off and put back on turned.
    """
    x, labels = training_rows(x, labels, params, channels)
    scale = block_scale(x, channels)
    return PackedForest.from_sklearn(
        grow_forest(random_forest(params), x / scale, labels, progress), scale
    )


def random_forest(params: LearnerParams) -> RandomForestClassifier:
    """The unfitted random forest the settings describe: ``n_trees`` trees, each grown on a
    bootstrap of ``tree_max_samples`` of the rows (0.4: the same accuracy as all rows in
    less than half the time, and smaller trees to walk; bench/training_time.py)."""
    return RandomForestClassifier(
        n_estimators=params.n_trees,
        min_samples_leaf=params.min_samples_leaf,
        max_samples=params.tree_max_samples,
        n_jobs=-1,
        random_state=params.seed,
    )


ALPHA_LIMITS = (1e-8, 1e4)  # how far the search may widen the grid
GAMMA_LIMITS = (1e-5, 1e3)
MAX_WIDENINGS = 6


def kernel_ridge(alpha: float, gamma: float, center: bool = True):
    """Scaled RBF kernel ridge with these settings (unfitted); with ``center`` it learns the
    targets minus their training mean and adds the mean back."""
    pipe = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", alpha=alpha, gamma=gamma))
    if not center:
        return pipe
    return TransformedTargetRegressor(pipe, transformer=StandardScaler(with_std=False))


@dataclass(frozen=True)
class KrrChoice:
    """What the search found: alpha, gamma, their CV RMSE, every pair scored (mean RMSE over
    the folds) and a warning when a chosen value still lies on the searched grid's edge."""

    alpha: float
    gamma: float
    cv_rmse: float
    scores: dict[tuple[float, float], float]
    edge_warning: str | None


def _widen(values: list[float], best: float, limits: tuple[float, float]) -> float | None:
    """A new grid value past the edge ``best`` lies on (same ratio as its neighbour, at most
    to a limit), or None when ``best`` is inside, the axis is a fixed single value, or it is
    at a limit already."""
    if len(values) < 2 or values[0] < best < values[-1]:
        return None
    lo, hi = limits
    if best == values[0]:
        new = max(values[0] * values[0] / values[1], lo)
        return new if new < values[0] * (1 - 1e-9) else None
    new = min(values[-1] * values[-1] / values[-2], hi)
    return new if new > values[-1] * (1 + 1e-9) else None


def _pick(
    scores: dict[tuple[float, float], tuple[float, float]], centre: tuple[float, float]
) -> tuple[float, float]:
    """The pair to keep: of those within one standard error of the best CV RMSE (alpha and
    gamma trade off along a flat valley), the one nearest the grid's centre (log scale)."""
    best = min(scores, key=lambda k: scores[k][0])
    limit = scores[best][0] + scores[best][1]
    tied = [k for k, (mean, _) in scores.items() if mean <= limit]
    return min(
        tied,
        key=lambda k: np.hypot(np.log10(k[0] / centre[0]), np.log10(k[1] / centre[1])),
    )


def cv_blocks(sample_index: np.ndarray, rate_hz: float, params: LearnerParams) -> np.ndarray | None:
    """The ``cv_block_s`` stretch (n,) of each sample (its index in the recording), or None
    for contiguous folds (``cv_block_s`` 0, or too few stretches for the folds)."""
    if params.cv_block_s <= 0:
        return None
    blocks = np.asarray(sample_index) // max(1, round(params.cv_block_s * rate_hz))
    return blocks if len(np.unique(blocks)) >= params.cv_folds else None


def block_folds(blocks: np.ndarray, folds: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(train, test) indices of ``folds`` folds: the k-th stretch of ``blocks`` (n,) in time
    order goes to fold k mod ``folds``."""
    fold_of = np.unique(blocks, return_inverse=True)[1] % folds
    return [(np.flatnonzero(fold_of != k), np.flatnonzero(fold_of == k)) for k in range(folds)]


def search_kernel_ridge(
    x: np.ndarray,
    y: np.ndarray,
    params: LearnerParams,
    progress: Progress,
    blocks: np.ndarray | None = None,
) -> KrrChoice:
    """alpha and gamma of scaled RBF kernel ridge for x (n, F) -> y (n, m): the one target
    set of :func:`search_kernel_ridges`."""
    return search_kernel_ridges(x, {"y": y}, params, progress, blocks)["y"]


def search_kernel_ridges(
    x: np.ndarray,
    ys: dict[str, np.ndarray],
    params: LearnerParams,
    progress: Progress,
    blocks: np.ndarray | None = None,
) -> dict[str, KrrChoice]:
    """alpha and gamma of scaled RBF kernel ridge per target set (name -> y (n, m)) by
    ``cv_folds``-fold CV on x (n, F): folds of whole ``blocks`` (n,) dealt round-robin
    (:func:`cv_blocks`), or contiguous folds without; the ``krr_alphas`` x ``krr_gammas``
    grid, widened past an edge while a set's kept pair (:func:`_pick`) lies on it; an axis
    given one value stays fixed. Every set is scored from the same kernels and solves."""
    alphas, gammas = sorted(params.krr_alphas), sorted(params.krr_gammas)
    centre = (
        float(np.sqrt(alphas[0] * alphas[-1])),
        float(np.sqrt(gammas[0] * gammas[-1])),
    )
    if blocks is None:
        splits = list(KFold(params.cv_folds, shuffle=False).split(x))
    else:
        splits = block_folds(blocks, params.cv_folds)
    names = list(ys)
    sets = [np.asarray(ys[t], dtype=float).reshape(len(x), -1) for t in names]
    y = np.hstack(sets)
    ends = np.cumsum([s.shape[1] for s in sets])
    columns = {t: slice(end - s.shape[1], end) for t, s, end in zip(names, sets, ends, strict=True)}
    scores: dict[str, dict[tuple[float, float], tuple[float, float]]] = {t: {} for t in names}
    steps = Steps("kernel ridge search", len(alphas) * len(gammas) * params.cv_folds, progress)

    def score(pairs: list[tuple[float, float]]) -> None:
        """Mean and standard error over the folds of each set's RMSE at each pair; the kernel
        of a fold and gamma is computed once for all its alphas."""
        by_gamma: dict[float, list[float]] = {}
        for a, g in pairs:
            by_gamma.setdefault(g, []).append(a)
        fold_scores: dict[tuple[float, float], list[np.ndarray]] = {p: [] for p in pairs}
        for train, test in splits:
            scaler = StandardScaler().fit(x[train])
            z_train, z_test = scaler.transform(x[train]), scaler.transform(x[test])
            offset = y[train].mean(axis=0) if params.krr_center else 0.0
            for g, alphas_g in by_gamma.items():
                k_train = rbf_kernel(z_train, gamma=g)
                k_test = rbf_kernel(z_test, z_train, gamma=g)
                for a in alphas_g:
                    model = KernelRidge(alpha=a, kernel="precomputed")
                    model.fit(k_train, y[train] - offset)
                    error = model.predict(k_test) + offset - y[test]
                    fold_scores[(a, g)].append(np.mean(error**2, axis=0))
                    steps.tick()
        for pair, per_fold in fold_scores.items():
            squared = np.array(per_fold)  # (folds, columns)
            for t in names:
                values = np.sqrt(squared[:, columns[t]].mean(axis=1))
                se = np.std(values, ddof=1) / np.sqrt(len(values)) if len(values) > 1 else 0.0
                scores[t][pair] = (float(np.mean(values)), float(se))

    score([(a, g) for a in alphas for g in gammas])
    for _ in range(MAX_WIDENINGS):
        new_alphas, new_gammas = set(), set()
        for t in names:
            kept_a, kept_g = _pick(scores[t], centre)
            new_alphas.add(_widen(alphas, kept_a, ALPHA_LIMITS))
            new_gammas.add(_widen(gammas, kept_g, GAMMA_LIMITS))
        new_alphas.discard(None)
        new_gammas.discard(None)
        if not new_alphas and not new_gammas:
            break
        alphas = sorted({*alphas, *new_alphas})
        gammas = sorted({*gammas, *new_gammas})
        pairs = [(a, g) for a in alphas for g in gammas if (a, g) not in scores[names[0]]]
        progress(
            "best pair on the grid's edge: widening to "
            f"alpha {alphas[0]:.3g}..{alphas[-1]:.3g}, gamma {gammas[0]:.3g}..{gammas[-1]:.3g}"
        )
        steps.add(len(pairs) * params.cv_folds)
        score(pairs)
    return {t: _choice(scores[t], centre, alphas, gammas) for t in names}


def _choice(
    scores: dict[tuple[float, float], tuple[float, float]],
    centre: tuple[float, float],
    alphas: list[float],
    gammas: list[float],
) -> KrrChoice:
    """The kept pair of one target set's ``scores`` on the final grid, with its edge warning."""
    kept_a, kept_g = _pick(scores, centre)
    edges = [
        f"{name}={best:.3g} is at the edge of the searched {values[0]:.3g}..{values[-1]:.3g}"
        for name, best, values in (("alpha", kept_a, alphas), ("gamma", kept_g, gammas))
        if len(values) > 1 and best in (values[0], values[-1])
    ]
    warning = (
        "; ".join(edges) + " (the search's limit: a wider grid may fit better)" if edges else None
    )
    means = {k: v[0] for k, v in scores.items()}
    return KrrChoice(kept_a, kept_g, means[(kept_a, kept_g)], means, warning)


def krr_estimator(alpha: float, gamma: float, params: LearnerParams, n_samples: int):
    """The unfitted regressor of ``params.krr_solver`` with these settings, for ``n_samples``
    training samples: scaled RBF kernel ridge ("subsample" on its subsample, "exact" on every
    sample) or a Nystroem map with ridge ("nystroem", at most ``nystroem_components``)."""
    if params.krr_solver not in KRR_SOLVERS:
        raise ValueError(f"krr_solver {params.krr_solver!r} is not one of {KRR_SOLVERS}")
    if params.krr_solver in ("subsample", "exact"):
        return kernel_ridge(alpha, gamma, params.krr_center)
    return make_pipeline(
        StandardScaler(),
        Nystroem(
            gamma=gamma,
            n_components=min(params.nystroem_components, n_samples),
            random_state=params.seed,
        ),
        Ridge(alpha=alpha),
    )


def refit_regressor(
    choice: KrrChoice, x: np.ndarray, y: np.ndarray, params: LearnerParams, progress: Progress
) -> PackedKernelRidge:
    """The regressor to keep, on the ``krr_max_samples`` subsample x, y ("subsample") or on
    all normal samples ("exact", "nystroem")."""
    model = krr_estimator(choice.alpha, choice.gamma, params, len(x))
    if params.krr_solver != "subsample":
        progress(f"refitting {params.krr_solver} kernel ridge on all {len(x)} normal samples")
    return PackedKernelRidge.from_sklearn(model.fit(x, y))


def fit_kernel_ridge(
    x: np.ndarray,
    y: np.ndarray,
    mask: np.ndarray,
    params: LearnerParams,
    progress: Progress,
    rate_hz: float,
) -> tuple[PackedKernelRidge, dict[str, Any]]:
    """Kernel ridge from features x (n, F) of a ``rate_hz`` stream to targets y (n, m) on
    the ``mask`` samples: cross-validated on ``krr_cv_samples`` of them, fitted on
    ``krr_max_samples`` or refitted per ``krr_solver``. Returns the packed regressor and what
    was chosen (for a header)."""
    idx = evenly_spaced(np.flatnonzero(mask), params.krr_max_samples)
    cv = evenly_spaced(idx, params.krr_cv_samples)
    progress(
        f"kernel ridge: alpha, gamma by {params.cv_folds}-fold CV on {len(cv)} samples, fit on "
        f"{len(idx) if params.krr_solver == 'subsample' else mask.sum()} of {mask.sum()}"
    )
    choice = search_kernel_ridge(x[cv], y[cv], params, progress, cv_blocks(cv, rate_hz, params))
    progress(f"chose alpha={choice.alpha:.3g}, gamma={choice.gamma:.3g}")
    if choice.edge_warning:
        progress(f"warning: {choice.edge_warning}")
    full = params.krr_solver != "subsample"
    krr = refit_regressor(
        choice, x[mask] if full else x[idx], y[mask] if full else y[idx], params, progress
    )
    chosen = {
        "regression_samples": int(mask.sum() if full else len(idx)),
        "krr_solver": params.krr_solver,
        "krr_alpha": choice.alpha,
        "krr_gamma": choice.gamma,
        "cv_rmse": choice.cv_rmse,
        "krr_edge_warning": choice.edge_warning or "",
    }
    return krr, chosen


def training_summary(
    labels: np.ndarray | None, label_names: tuple[str, ...], n: int, rate_hz: float, t0: float
) -> dict[str, Any]:
    """What a model was trained on, for its file's header: samples, duration s, class counts,
    fit time s (``t0``: ``time.perf_counter()`` when the fit began), when (UTC, ISO 8601)."""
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
        "trained_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
