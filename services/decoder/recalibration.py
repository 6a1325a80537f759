"""A classifier model's memory of its training session, and its update from a short new one.

A model keeps an *anchor*: an evenly spaced sample of the features its forest learnt from
(float32) with their labels, each class's per-electrode amplitude (donning.channel_profile),
and the forest's mean confidence on held-out stretches of its own session. Updating it from a
few seconds of a new donning: the band's rotation is found by matching profiles, then each
electrode's change of gain (donning.py); both are undone on the new samples and on every live
frame after, so the regressors see the band as they learnt it; then the forest is grown again
on the anchor plus the new rows, the new rows weighted to count as much as the whole anchor.
On five subjects' re-worn days this was above the unadapted model on every subject and above a
model of the new seconds alone on all five; weights of 1x or 3x did about as well
(docs/real_recordings.md, "Wearing the band again"). Regressors are kept: a short prompted
recording has no glove to refit them on.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    Progress,
    block_folds,
    block_scale,
    evenly_spaced,
    grow_forest,
    random_forest,
    training_rows,
)
from services.decoder.packed_models import PackedForest

ANCHOR_ROWS = 4000  # feature rows a model keeps of its session
CONFIDENCE_FOLDS = 3
CONFIDENCE_BLOCK_S = 3.0  # stretches dealt round-robin into the confidence folds
# the folds' forests: smaller than the model's (1.5 s instead of 9 s on a 2-minute session;
# their confidence a point lower: a little later to advise, never earlier)
CONFIDENCE_ROWS = 5000
CONFIDENCE_TREES = 50


@dataclass(frozen=True)
class SessionAnchor:
    """x (m, F) float32 features and y (m,) class indices of the training session; profile
    (classes, C) mean log RMS per class and electrode; confidence: the forest's mean top class
    probability on held-out stretches of the session (0..1); rotation: electrodes the band has
    turned since and log_gain how each electrode's gain changed (both undone on every frame
    before decoding)."""

    x: np.ndarray
    y: np.ndarray
    profile: np.ndarray
    confidence: float
    rotation: int = 0
    log_gain: np.ndarray | None = None  # (C,) each electrode's change of gain since, log

    @property
    def gain(self) -> np.ndarray:
        """The change of log gain (C,) undone on every frame (zeros before any update)."""
        return np.zeros(self.profile.shape[1]) if self.log_gain is None else self.log_gain

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "anchor_x": self.x.astype(np.float32),
            "anchor_y": self.y.astype(np.int16),
            "anchor_profile": self.profile,
            "anchor_confidence": np.array(self.confidence),
            "anchor_rotation": np.array(self.rotation, np.int16),
            "anchor_log_gain": self.gain,
        }

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> SessionAnchor | None:
        """The anchor of a model file, None in files written before anchors existed."""
        if "anchor_x" not in arrays:
            return None
        x, y = np.asarray(arrays["anchor_x"]), np.asarray(arrays["anchor_y"])
        profile = np.asarray(arrays["anchor_profile"], float)
        if x.ndim != 2 or y.shape != (len(x),) or profile.ndim != 2:
            raise ValueError("the model's session anchor arrays do not fit together")
        return cls(
            x,
            y,
            profile,
            float(arrays["anchor_confidence"]),
            int(arrays["anchor_rotation"]),
            np.asarray(arrays["anchor_log_gain"], float) if "anchor_log_gain" in arrays else None,
        )


def held_out_confidence(
    x: np.ndarray,
    labels: np.ndarray,
    params: LearnerParams,
    channels: int,
    rate_hz: float,
    progress: Progress = lambda _: None,
) -> float:
    """Mean top class probability of forests like the model's (``CONFIDENCE_TREES`` trees on
    ``CONFIDENCE_ROWS`` rows), each scored on stretches of ``CONFIDENCE_BLOCK_S`` it did not
    learn from (``CONFIDENCE_FOLDS`` folds dealt round-robin); x (n, F) features in time order,
    labels (n,). What a live session of the same donning should show, or a little less."""
    blocks = np.arange(len(x)) // max(1, round(CONFIDENCE_BLOCK_S * rate_hz))
    params = replace(params, classifier_max_samples=CONFIDENCE_ROWS, n_trees=CONFIDENCE_TREES)
    scores = []
    for k, (train, test) in enumerate(block_folds(blocks, CONFIDENCE_FOLDS)):
        if len(np.unique(labels[train])) < 2 or not len(test):
            continue
        progress(f"held-out confidence, fold {k + 1}/{CONFIDENCE_FOLDS}")
        rows, ys = training_rows(x[train], labels[train], params, channels)
        scale = block_scale(rows, channels)
        forest = random_forest(params).fit(rows / scale, ys)
        scores.append(float(forest.predict_proba(x[test] / scale).max(axis=1).mean()))
    return float(np.mean(scores)) if scores else 1.0


def anchor_rows(x: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The at most ``ANCHOR_ROWS`` evenly spaced rows of x (n, F), labels (n,) a model keeps."""
    idx = evenly_spaced(np.arange(len(x)), ANCHOR_ROWS)
    return np.asarray(x[idx], np.float32), np.asarray(labels)[idx]


def updated_forest(
    anchor: SessionAnchor,
    x_new: np.ndarray,
    y_new: np.ndarray,
    params: LearnerParams,
    channels: int,
    progress: Progress = lambda _: None,
) -> tuple[PackedForest, dict]:
    """A forest grown on the anchor and the new rows x_new (n, F) (features of the new
    session with its rotation undone), labels y_new (n,); the new rows weighted to count as
    much as the anchor. Returns it and what was done (for a header)."""
    old_x, old_y = training_rows(anchor.x.astype(float), anchor.y, params, channels)
    new_x, new_y = training_rows(x_new, y_new, replace(params, rotation_augment=False), channels)
    weight = len(old_x) / max(1, len(new_x))
    x = np.vstack([old_x, new_x])
    y = np.concatenate([old_y, new_y])
    w = np.concatenate([np.ones(len(old_x)), np.full(len(new_x), weight)])
    scale = block_scale(x, channels)
    progress(
        f"random forest on {len(old_x)} kept rows + {len(new_x)} new ones (weight {weight:.2g})"
    )
    forest = grow_forest(random_forest(params), x / scale, y, progress, sample_weight=w)
    return PackedForest.from_sklearn(forest, scale), {
        "kept_rows": len(old_x),
        "new_rows": len(new_x),
        "new_row_weight": round(weight, 4),
    }
