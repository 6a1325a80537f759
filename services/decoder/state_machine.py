"""Method 1's state machine over T (paper, section IV-B). Pure: no I/O.

* normal: alpha holds, sigma and epsilon follow the (median-filtered) regressor.
* spread (while the spread gesture lasts): sigma and epsilon freeze, alpha moves at rate Delta
  and bounces between its limits.
* closing (after a contraction onset): alpha and epsilon freeze, the regressor's sigma is
  ignored and sigma ramps at rate gamma towards the closed end of its range until the fingers
  stall; holding: stalled, sigma holds (closing resumes if the stall clears). A second
  contraction onset returns to normal.

In the normalised subspace a larger sigma is a larger (more open) hand, so closing moves sigma
*down*; the paper's "sigma increases" refers to closing, whatever the sign convention.
Gestures count only after persisting ``min_gesture_s`` (debounce against classifier flicker).
The regressor reacts to a gesture's EMG before the classifier does (the classifier needs the
envelope to rise further, then the debounce), so while any gesture is seen sigma and epsilon
hold, and on a gesture's onset they return to their values ``freeze_lookback_s`` before it.
After a spread, or after a second contraction, they keep holding for ``settle_s`` (the EMG
envelope still carries the gesture for about one filter window; the regressor is not trained on
those samples either).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

NORMAL, SPREAD, CONTRACTION = "normal", "spread", "contraction"


@dataclass(frozen=True)
class StateMachineConfig:
    spread_rate_per_s: float = 0.5  # Delta, normalised T units per second
    close_rate_per_s: float = 0.3  # gamma, normalised T units per second
    min_gesture_s: float = 0.15
    freeze_lookback_s: float = 0.25
    settle_s: float = 0.5
    alpha_limits: tuple[float, float] = (0.0, 1.0)
    sigma_limits: tuple[float, float] = (-0.05, 1.0)
    epsilon_limits: tuple[float, float] = (0.0, 1.0)

    def __post_init__(self) -> None:
        if self.spread_rate_per_s <= 0 or self.close_rate_per_s <= 0:
            raise ValueError("Delta and gamma must be positive rates (per second)")
        for lo, hi in (self.alpha_limits, self.sigma_limits, self.epsilon_limits):
            if not lo < hi:
                raise ValueError(f"limits ({lo}, {hi}) are not increasing")


class HybridStateMachine:
    """Turns (gesture, regression, stall) per frame into psi = (alpha, sigma, epsilon)."""

    def __init__(self, config: StateMachineConfig | None = None) -> None:
        self.config = config or StateMachineConfig()
        self.mode = "normal"
        self.psi: np.ndarray | None = None
        self._direction = 1.0
        self._candidate = NORMAL
        self._candidate_s = 0.0
        self._confirmed = NORMAL
        self._history: deque[tuple[float, float, float]] = deque()
        self._clock = 0.0
        self._free_since = 0.0

    def _debounce(self, gesture: str, dt: float) -> tuple[str, bool]:
        """Return the confirmed gesture and whether a contraction just began."""
        if gesture == self._candidate:
            self._candidate_s += dt
        else:
            self._candidate, self._candidate_s = gesture, dt
        previous = self._confirmed
        if self._candidate_s >= self.config.min_gesture_s - 1e-9:
            self._confirmed = self._candidate
        onset = self._confirmed == CONTRACTION and previous != CONTRACTION
        return self._confirmed, onset

    def step(self, gesture: str, regression: np.ndarray, stalled: bool, dt: float) -> np.ndarray:
        """gesture: classifier label; regression: (sigma, epsilon); dt: frame period (s)."""
        c = self.config
        sigma_in, epsilon_in = float(regression[0]), float(regression[1])
        if self.psi is None:
            self.psi = np.array([c.alpha_limits[0], sigma_in, epsilon_in], float)
        confirmed, onset = self._debounce(gesture, dt)
        self._clock += dt
        alpha, sigma, epsilon = self.psi.tolist()
        was_free = self.mode == "normal"
        if onset:
            self.mode = "normal" if self.mode in ("closing", "holding") else "closing"
        elif self.mode in ("normal", "spread"):
            self.mode = "spread" if confirmed == SPREAD else "normal"
        if self.mode == "closing" and stalled:
            self.mode = "holding"
        elif self.mode == "holding" and not stalled:
            self.mode = "closing"

        if was_free and self.mode != "normal":
            sigma, epsilon = self._before(self._clock - self.config.freeze_lookback_s)
        if not was_free and self.mode == "normal":
            self._free_since = self._clock
        settled = self._clock - self._free_since >= self.config.settle_s - 1e-9
        if self.mode == "normal" and gesture == NORMAL and settled:
            sigma, epsilon = sigma_in, epsilon_in
        elif self.mode == "spread":
            lo, hi = c.alpha_limits
            alpha += self._direction * c.spread_rate_per_s * dt
            if alpha >= hi or alpha <= lo:
                alpha = min(max(alpha, lo), hi)
                self._direction = -1.0 if alpha >= hi else 1.0
        elif self.mode == "closing":
            sigma -= c.close_rate_per_s * dt
        sigma = min(max(sigma, c.sigma_limits[0]), c.sigma_limits[1])
        epsilon = min(max(epsilon, c.epsilon_limits[0]), c.epsilon_limits[1])
        self.psi = np.array((alpha, sigma, epsilon))
        self._remember(sigma, epsilon)
        return self.psi.copy()

    def _remember(self, sigma: float, epsilon: float) -> None:
        self._history.append((self._clock, sigma, epsilon))
        horizon = self._clock - self.config.freeze_lookback_s - self.config.min_gesture_s - 1.0
        while self._history and self._history[0][0] < horizon:
            self._history.popleft()

    def _before(self, t: float) -> tuple[float, float]:
        """(sigma, epsilon) as they were at time t (the oldest kept if t is older)."""
        chosen = self._history[0] if self._history else (0.0, self.psi[1], self.psi[2])
        for entry in self._history:
            if entry[0] > t:
                break
            chosen = entry
        return chosen[1], chosen[2]
