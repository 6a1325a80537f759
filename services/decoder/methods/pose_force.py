"""Method 4 (Yoshikawa et al. 2007, as the paper adapts it): a pose classifier and a force
regressor.

Three grasp poses (power, precision, pinch) are told apart by a random forest on the EMG
envelope. The force regressor is empirical: per pose, the envelope level (mean over channels)
between that pose's minimum and maximum voluntary contraction maps to theta in [0, 1]. Each
pose has a trajectory in T from closed (theta 0) to open (theta 1): more contraction opens the
hand, and relaxing closes it, because contractions are hard to hold for long.

Online, the pose can only change while the operator contracts (theta above ``switch_theta``):
a relaxed forearm carries little pose information, and a hand that closed on an object must
not jump to another pose's shape when the classifier wavers.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from common.method_card import Instructions, MethodCard
from services.decoder.frame_models import FrameResult
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    emg_features,
    fit_classifier,
    training_summary,
    warm_up_samples,
)
from services.decoder.methods.base import Decoded, DecoderMethod, estimator_params
from services.decoder.methods.envelope_stepper import MEDIAN_WINDOW_S, EnvelopeStepper
from services.decoder.packed_models import PackedForest

POSES = ("power", "precision", "pinch")
# psi (alpha, sigma, epsilon) at theta = 0 (closed) and theta = 1 (open), per pose:
# power: fingers opposite the thumb, wrap with proximal and distal joints;
# precision: three-finger centric, fingertips; pinch: fingers 1 and 2 face each other.
TRAJECTORIES = {
    "power": ((0.0, -0.3, 0.6), (0.0, 0.9, 0.1)),
    "precision": ((0.67, 0.0, 0.25), (0.67, 0.9, 0.0)),
    "pinch": ((1.0, 0.0, 0.45), (1.0, 0.9, 0.05)),
}


_L = LearnerParams()
CARD = MethodCard(
    name="pose_force",
    title="Method 4 (pose_force)",
    summary="power / precision / pinch classifier and per-pose MVC force: more contraction "
    "opens the hand, relaxing closes it",
    input="emg",
    targets="labels",
    training_scenario="pose_training",
    demo_scenario="pose_grasp",
    instructions=Instructions(
        open=(("pose contract", "open"),),
        close=(("pose relax", "firm"),),
        release=(("pose contract", "free"),),
    ),
)


def level(envelope: np.ndarray) -> np.ndarray:
    """Contraction level of envelope samples (n, C): the mean over channels."""
    return np.asarray(envelope, float).mean(axis=-1)


def psi_of(pose: str, theta: float) -> np.ndarray:
    """psi (3,) of ``pose`` at opening ``theta`` in [0, 1] (0 closed, 1 open)."""
    closed, opened = (np.asarray(p, float) for p in TRAJECTORIES[pose])
    return closed + theta * (opened - closed)


def mvc_bounds(
    envelope: np.ndarray, labels: np.ndarray, n_poses: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per pose, the 5th and 95th percentile of the contraction level over its samples: the
    relaxed and the maximal holds of the calibration."""
    lv = level(envelope)
    low, high = np.zeros(n_poses), np.zeros(n_poses)
    for k in range(n_poses):
        values = lv[labels == k]
        if len(values) < 10:
            raise ValueError(f"pose {POSES[k] if k < len(POSES) else k} has too few samples")
        low[k], high[k] = np.percentile(values, [5, 95])
    return low, high


class PoseForceMethod(DecoderMethod):
    """Method 4. Fitted: ``forest_`` (pose classifier), ``poses_``, ``mvc_low_`` and
    ``mvc_high_`` (contraction level per pose), ``rate_hz_``, ``channels_``, ``summary_``."""

    card = CARD

    def __init__(
        self,
        filter_window_s=_L.filter_window_s,
        filter_cutoff_hz=_L.filter_cutoff_hz,
        median_window_s=MEDIAN_WINDOW_S,
        n_trees=_L.n_trees,
        min_samples_leaf=_L.min_samples_leaf,
        tree_max_samples=_L.tree_max_samples,
        rotation_augment=_L.rotation_augment,
        classifier_max_samples=_L.classifier_max_samples,
        seed=_L.seed,
    ):
        self.filter_window_s = filter_window_s
        self.filter_cutoff_hz = filter_cutoff_hz
        self.median_window_s = median_window_s
        self.n_trees = n_trees
        self.min_samples_leaf = min_samples_leaf
        self.tree_max_samples = tree_max_samples
        self.rotation_augment = rotation_augment
        self.classifier_max_samples = classifier_max_samples
        self.seed = seed

    def fit(
        self,
        X,
        y=None,
        *,
        labels=None,
        label_names=(),
        rate_hz=200.0,
        progress=None,
        signal="raw",
    ):
        """X raw EMG (n, C); labels per sample naming the pose held (power, precision, pinch),
        relaxed and at maximum contraction; other labels are ignored."""
        missing = [p for p in POSES if p not in label_names]
        if labels is None or missing:
            raise ValueError(f"the pose_force method needs labelled holds of {', '.join(missing)}")
        t0 = time.perf_counter()
        progress = progress or (lambda _: None)
        params = LearnerParams.of(self.get_params())
        X, labels = np.asarray(X), np.asarray(labels)
        env = emg_features(X, rate_hz, params)
        names = np.asarray(label_names)[np.clip(labels, 0, None)]
        pose = np.array([POSES.index(n) if n in POSES else -1 for n in names])
        pose[labels < 0] = -1
        pose[: warm_up_samples(rate_hz, params)] = -1
        keep = pose >= 0
        progress(f"pose classifier on {keep.sum()} samples")
        self.mvc_low_, self.mvc_high_ = mvc_bounds(env[keep], pose[keep], len(POSES))
        self.forest_ = fit_classifier(env[keep], pose[keep], params, progress=progress)
        self.poses_ = POSES
        self.rate_hz_, self.channels_ = float(rate_hz), int(X.shape[1])
        self.signal_ = signal
        self.summary_ = training_summary(labels, tuple(label_names), len(X), rate_hz, t0)
        return self

    def theta(self, pose_index: int, envelope_level: float) -> float:
        """Opening in [0, 1] of pose ``pose_index`` at contraction level ``envelope_level``."""
        lo, hi = float(self.mvc_low_[pose_index]), float(self.mvc_high_[pose_index])
        return min(max((envelope_level - lo) / max(hi - lo, 1e-9), 0.0), 1.0)

    def stepper(
        self,
        median_window_s: float | None = None,
        vote_s: float = 0.3,
        switch_theta: float = 0.3,
        **_: Any,
    ) -> PoseForceStepper:
        return PoseForceStepper(self, median_window_s, vote_s, switch_theta)

    def to_arrays(self):
        arrays = {**self.forest_.arrays(), "mvc_low": self.mvc_low_, "mvc_high": self.mvc_high_}
        header = {
            "poses": list(self.poses_),
            **self.stream_header(),
        }
        return arrays, header

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**estimator_params(cls, header))
        method.forest_ = PackedForest(arrays)
        method.poses_ = tuple(header["poses"])
        method.mvc_low_, method.mvc_high_ = arrays["mvc_low"], arrays["mvc_high"]
        method.read_stream_header(header)
        return method


class PoseForceStepper(EnvelopeStepper):
    """Per frame: envelope -> pose (majority over ``vote_s``, changed only while theta exceeds
    ``switch_theta``) and theta (median over ``median_window_s``) -> psi."""

    def __init__(
        self,
        method: PoseForceMethod,
        median_window_s: float | None,
        vote_s: float,
        switch_theta: float,
    ):
        super().__init__(method, median_window_s)
        self.vote_s, self.switch_theta = vote_s, switch_theta
        self._votes: list[int] = []
        self._pose: int | None = None

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        assert self.median is not None and frame.proba is not None
        m = self.method
        vote_n = max(1, round(self.vote_s * self.frames_per_s))
        self._votes = (self._votes + [m.forest_.class_of(frame.proba)])[-vote_n:]
        voted = int(np.bincount(self._votes).argmax())
        lv = float(level(frame.envelope)[0])
        if self._pose is None or m.theta(voted, lv) > self.switch_theta:
            self._pose = voted
        theta = float(self.median(np.array([m.theta(self._pose, lv)]))[0])
        pose = m.poses_[self._pose]
        return Decoded(psi_of(pose, theta), "normal", pose)
