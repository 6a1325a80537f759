"""Teleoperation subspace T (docs/architecture.md): psi = (alpha, sigma, epsilon).

Into T: ``psi = ((q - o) @ A) / R``; out of T: ``q = clip(((psi * R) @ A.T) + o)``, with R the
per-axis range (rad) of the hand. psi is normalised: it spans about 1 per axis, and that
normalised point is the contract between every decoder and every hand. A PCA basis of the
human hand's joint angles (Method 2) maps into T through the same projection.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from common.hand_model import HandModel


def project(
    q_rad: np.ndarray, origin_rad: np.ndarray, a: np.ndarray, ranges_rad: np.ndarray
) -> np.ndarray:
    """Joint angles (..., N) rad -> normalised psi (..., 3): ((q - o) @ A) / R; an axis of
    range 0 gives 0."""
    raw = (np.asarray(q_rad, float) - origin_rad) @ a
    scale = np.divide(1.0, ranges_rad, out=np.zeros(3), where=np.asarray(ranges_rad) > 0)
    return raw * scale


def _span(values: np.ndarray) -> float:
    """Range of values tracked from 0: |max(0, ...)| + |min(0, ...)|."""
    return float(max(0.0, values.max()) - min(0.0, values.min()))


def robot_ranges(model: HandModel) -> np.ndarray:
    """Per-axis range R_r (rad): every min/max combination of an axis' joints, projected."""
    out = np.zeros(3)
    for col in range(3):
        joints = np.flatnonzero(model.A[:, col])
        if joints.size == 0:
            continue
        values = []
        for corner in itertools.product((0, 1), repeat=joints.size):
            q = model.origin_rad.copy()
            for j, hi in zip(joints, corner, strict=True):
                q[j] = model.upper_rad[j] if hi else model.lower_rad[j]
            values.append((q - model.origin_rad) @ model.A[:, col])
        out[col] = _span(np.asarray(values))
    return out


def calibration_ranges(model: HandModel, poses: dict[str, np.ndarray]) -> np.ndarray:
    """Per-axis range R_h (rad) from the five calibration poses, relative to the pose-5 origin.

    The calibration values are projected with the *new* origin (the distal_extended pose), not
    the model's previous one: the public code's bug.
    """
    origin = poses["distal_extended"]
    raw = {k: (v - origin) @ model.A for k, v in poses.items()}
    spread = np.array([raw["l_shape"][0], raw["spread"][0]])
    size = np.array([raw["l_shape"][1], raw["fist"][1]])
    curl = np.array([raw["curl"][2], raw["distal_extended"][2]])
    return np.array([_span(spread), _span(size), _span(curl)])


@dataclass(frozen=True)
class SubspaceMap:
    """A hand model with its per-axis ranges: maps joint angles (rad) to psi and back."""

    model: HandModel
    ranges_rad: np.ndarray

    @classmethod
    def for_hand(cls, model: HandModel) -> SubspaceMap:
        if model.kind == "human":
            if not model.calibration_rad:
                raise ValueError(f"human model {model.name} has no calibration poses")
            return cls(model, calibration_ranges(model, model.calibration_rad))
        return cls(model, robot_ranges(model))

    def to_subspace(self, q_rad: np.ndarray) -> np.ndarray:
        """Joint angles (..., N) rad -> normalised psi (..., 3); an unused axis gives 0."""
        return project(q_rad, self.model.origin_rad, self.model.A, self.ranges_rad)

    def from_subspace(self, psi: np.ndarray) -> np.ndarray:
        """Normalised psi (..., 3) -> joint angles (..., N) rad, clipped to the joint limits."""
        q = (np.asarray(psi, float) * self.ranges_rad) @ self.model.A.T + self.model.origin_rad
        return self.model.clip(q)


@dataclass(frozen=True)
class PcaBasis:
    """A PCA basis of a human hand's joint angles and that hand's projection into T (Method
    2): coordinates (..., k) -> joint angles ``mean + c @ components`` (rad) -> psi. Holds the
    projection's arrays, so a saved basis needs no hand model or calibration to load."""

    mean_rad: np.ndarray  # (J,)
    components: np.ndarray  # (k, J)
    origin_rad: np.ndarray  # (J,)
    a: np.ndarray  # (J, 3)
    ranges_rad: np.ndarray  # (3,)

    @classmethod
    def of(cls, mean_rad: np.ndarray, components: np.ndarray, human: SubspaceMap) -> PcaBasis:
        return cls(mean_rad, components, human.model.origin_rad, human.model.A, human.ranges_rad)

    def to_joints(self, coords: np.ndarray) -> np.ndarray:
        """PCA coordinates (..., k) -> joint angles (..., J) rad."""
        return self.mean_rad + np.asarray(coords) @ self.components

    def to_subspace(self, coords: np.ndarray) -> np.ndarray:
        """PCA coordinates (..., k) -> normalised psi (..., 3)."""
        return project(self.to_joints(coords), self.origin_rad, self.a, self.ranges_rad)
