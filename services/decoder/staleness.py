"""Noticing live that a model no longer fits the band: the classifier's confidence on the
live stream against what it had on held-out stretches of its own session.

A re-worn or shifted band gives the forest inputs unlike any it learnt from, and its top class
probability drops: on five subjects of a long-term armband dataset (8 motions, trained on day
1), held-out trials of day 1 showed 1.01-1.24 times the model's own held-out figure
(recalibration.held_out_confidence, of smaller forests), the shifted days 0.81-0.94. The
monitor averages the top probability over the last ``window_s`` of frames and advises a
recalibration once that mean stays under ``ratio`` times the session's figure; it clears with
a little hysteresis.
"""

from __future__ import annotations

from dataclasses import dataclass

DEFAULT_WINDOW_S = 20.0
DEFAULT_RATIO = 0.95  # chosen on the long-term dataset (docs/real_recordings.md)
CLEAR_MARGIN = 0.02  # the ratio must come back this far above to clear the advice


@dataclass(frozen=True)
class Staleness:
    """state: "watching" (less than a window seen), "ok" or "advised"; confidence: the live
    window's mean top class probability; reference: the session's held-out one."""

    state: str
    confidence: float
    reference: float
    seen_s: float

    def describe(self) -> str:
        figures = f"confidence {self.confidence:.2f}, {self.reference:.2f} on its own session"
        if self.state == "advised":
            return f"recalibration advised ({figures}): teleop collect --recalibrate"
        if self.state == "watching":
            return f"watching ({self.seen_s:.0f} s seen)"
        return f"ok ({figures})"


class StalenessMonitor:
    """Feed each frame's top class probability and length (s); :meth:`status` says whether
    a recalibration is advisable. The window is an exponential mean with time constant
    ``window_s`` (bias-corrected while it fills)."""

    def __init__(
        self, reference: float, window_s: float = DEFAULT_WINDOW_S, ratio: float = DEFAULT_RATIO
    ) -> None:
        if not 0 < reference <= 1 or window_s <= 0 or not 0 < ratio <= 1:
            raise ValueError(
                f"staleness monitor: reference {reference} must be in (0, 1], window "
                f"{window_s} s > 0, ratio {ratio} in (0, 1]"
            )
        self.reference, self.window_s, self.ratio = reference, window_s, ratio
        self._mean = 0.0
        self._weight = 0.0
        self.seen_s = 0.0
        self.advised = False

    def add(self, top_probability: float, dt_s: float) -> None:
        a = min(1.0, dt_s / self.window_s)
        self._mean += a * (top_probability - self._mean)
        self._weight += a * (1.0 - self._weight)
        self.seen_s += dt_s
        if self.seen_s < self.window_s:
            return
        level = self.confidence / self.reference
        if self.advised:
            self.advised = level < self.ratio + CLEAR_MARGIN
        else:
            self.advised = level < self.ratio

    @property
    def confidence(self) -> float:
        return self._mean / self._weight if self._weight > 0 else 1.0

    def status(self) -> Staleness:
        state = "advised" if self.advised else "ok"
        if self.seen_s < self.window_s:
            state = "watching"
        return Staleness(state, self.confidence, self.reference, self.seen_s)
