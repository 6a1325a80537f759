"""Per-finger stall detection (the rule measured in docs/architecture.md, pybullet). Pure: arrays
in, flags out.

A joint is stalled when it barely moves, its motor pushes with at least half its force limit,
and it is still short of its target. A finger is stalled when one of its joints has been stalled
for ``hold_s`` seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StallRule:
    max_velocity_rad_s: float = 0.05
    min_effort_fraction: float = 0.5
    min_error_rad: float = 0.05
    hold_s: float = 0.05


class StallDetector:
    """``fingers`` maps a finger name to the indices of its joints in the state arrays."""

    def __init__(
        self, force_limits: np.ndarray, fingers: dict[str, list[int]], rule: StallRule | None = None
    ) -> None:
        self.rule = rule or StallRule()
        self.limits = np.asarray(force_limits, float)
        self.fingers = dict(fingers)
        self._stalled_for = np.zeros(len(self.limits))

    def joint_stalled(
        self, pos: np.ndarray, vel: np.ndarray, effort: np.ndarray, target: np.ndarray
    ) -> np.ndarray:
        r = self.rule
        return (
            (np.abs(vel) < r.max_velocity_rad_s)
            & (np.abs(effort) > r.min_effort_fraction * self.limits)
            & (np.abs(target - pos) > r.min_error_rad)
        )

    def update(
        self, pos: np.ndarray, vel: np.ndarray, effort: np.ndarray, target: np.ndarray, dt: float
    ) -> dict[str, bool]:
        now = self.joint_stalled(pos, vel, effort, target)
        self._stalled_for = np.where(now, self._stalled_for + dt, 0.0)
        held = self._stalled_for >= self.rule.hold_s - 1e-9
        return {f: bool(held[idx].any()) for f, idx in self.fingers.items()}
