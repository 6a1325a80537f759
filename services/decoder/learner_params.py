"""The settings of the learning blocks (learning.py), importing nothing heavy so a command's
parser can show their defaults at once: :class:`LearnerParams`, the paper's Method 1 as
:data:`PAPER` and the kernel ridge solvers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

KRR_SOLVERS = ("subsample", "nystroem", "exact")


@dataclass(frozen=True)
class LearnerParams:
    """Settings of the shared learning blocks; each method exposes those it uses as its own
    estimator parameters. Filter window s, cut-off Hz; ``features`` a spec of features.py
    with its ``feature_window_s``."""

    filter_window_s: float = 0.5
    filter_cutoff_hz: float = 2.0
    features: str = "envelope"
    feature_window_s: float = 0.2
    regression_features: str = "context"
    context_time_constants_s: tuple[float, ...] = (0.05, 0.1, 0.2, 0.5, 1.0)
    context_hold_s: tuple[float, ...] = (3.0,)  # peak holds' fall time, s (context_features)
    amplitude_window_s: float = 0.1
    log_floor_fraction: float = 0.01
    n_trees: int = 100
    min_samples_leaf: int = 5
    tree_max_samples: float | None = 0.4  # rows each tree draws, a fraction (None: all)
    rotation_augment: bool = False
    classifier_max_samples: int = 20_000
    krr_max_samples: int = 4000
    krr_cv_samples: int = 1000
    krr_center: bool = True
    krr_solver: str = "subsample"
    nystroem_components: int = 1000
    cv_folds: int = 5
    cv_block_s: float = 10.0
    krr_alphas: tuple[float, ...] = (1e-2, 1e-1, 1.0)
    krr_gammas: tuple[float, ...] = (0.003, 0.01, 0.03, 0.1)
    seed: int = 0

    @classmethod
    def of(cls, params: dict[str, Any]) -> LearnerParams:
        """The learner settings among an estimator's ``get_params()`` (defaults elsewhere)."""
        known = cls.__dataclass_fields__
        return cls(
            **{k: tuple(v) if isinstance(v, list) else v for k, v in params.items() if k in known}
        )


PAPER = LearnerParams(
    features="envelope",
    regression_features="envelope",
    rotation_augment=True,
    krr_max_samples=2000,
    krr_cv_samples=700,
    krr_center=False,
    cv_block_s=0.0,
    krr_alphas=(1e-3, 1e-2, 1e-1, 1.0),
    krr_gammas=(0.03, 0.1, 0.3, 1.0),
)
"""The paper's Method 1 exactly: the envelope for the classifier and the regressor, every
rotation of the band in the classifier's training, uncentred KRR on 2,000 samples."""
PAPER_SETTINGS = {
    name: getattr(PAPER, name)
    for name in PAPER.__dataclass_fields__
    if getattr(PAPER, name) != getattr(LearnerParams(), name)
}
