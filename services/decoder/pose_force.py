"""Method 4 (Yoshikawa et al. 2007, as the paper adapts it): a pose classifier and a force
regressor. Pure.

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

from dataclasses import dataclass

import numpy as np

from services.decoder.envelope_stepper import EnvelopeStepper, stream_of
from services.decoder.online import Decoded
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


def level(envelope: np.ndarray) -> np.ndarray:
    """Contraction level of envelope samples (n, C): the mean over channels."""
    return np.asarray(envelope, float).mean(axis=-1)


@dataclass
class PoseForceModel:
    forest: PackedForest
    poses: tuple[str, ...]  # class index -> pose name
    mvc_low: np.ndarray  # per pose: envelope level at minimum voluntary contraction
    mvc_high: np.ndarray  # per pose: at maximum voluntary contraction
    rate_hz: float
    channels: int
    filter_window_s: float
    filter_cutoff_hz: float

    def theta(self, pose_index: int, envelope_level: float) -> float:
        lo, hi = self.mvc_low[pose_index], self.mvc_high[pose_index]
        return float(np.clip((envelope_level - lo) / max(hi - lo, 1e-9), 0.0, 1.0))

    def psi(self, pose: str, theta: float) -> np.ndarray:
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


class OnlinePoseForceDecoder(EnvelopeStepper):
    """Per frame: envelope -> pose (majority over ``vote_s``, changed only while theta exceeds
    ``switch_theta``) and theta (median over ``median_window_s``) -> psi."""

    def __init__(
        self,
        model: PoseForceModel,
        median_window_s: float = 0.2,
        vote_s: float = 0.3,
        switch_theta: float = 0.3,
    ):
        super().__init__(*stream_of(model), median_window_s)
        self.model = model
        self.vote_s, self.switch_theta = vote_s, switch_theta
        self._votes: list[int] = []
        self._pose: int | None = None

    def decode(self, env: np.ndarray) -> Decoded:
        assert self.median is not None
        vote_n = max(1, round(self.vote_s * self.frames_per_s))
        self._votes = (self._votes + [int(self.model.forest.predict(env)[0])])[-vote_n:]
        voted = int(np.bincount(self._votes).argmax())
        lv = float(level(env)[0])
        if self._pose is None or self.model.theta(voted, lv) > self.switch_theta:
            self._pose = voted
        pose = self.model.poses[self._pose]
        theta = float(self.median(np.array([self.model.theta(self._pose, lv)]))[0])
        return Decoded(self.model.psi(pose, theta), "normal", pose)
