"""Opt-in online adaptation while teleoperating: each electrode's gain re-centred, slowly and
within bounds, so that its live amplitude level matches the training session's.

Unsupervised: it assumes the live mix of gestures resembles the training session's (its
level is the class-balanced mean of the session's log RMS per electrode), which a long stretch
of one gesture breaks; hence the bounds and the slowness, and off by default (`teleop run
decoder --adapt`; measured in docs/real_recordings.md, "Wearing the band again").
"""

from __future__ import annotations

import numpy as np

from services.decoder.donning import LOG_FLOOR

DEFAULT_TIME_CONSTANT_S = 60.0  # of the live level
DEFAULT_BOUND = np.log(2.0)  # a gain stays within x0.5 .. x2 (log units)
POWER_TIME_CONSTANT_S = 1.0  # of each electrode's power, before its log


class LevelTracker:
    """Each electrode's live amplitude level against the training session's: ``update(samples
    (k, C))``; ``change`` (C,): live minus session, log units. ``reference`` (C,): the session's
    level, mean log RMS per electrode; ``signal``: raw samples are centred by a running mean."""

    def __init__(
        self,
        reference: np.ndarray,
        rate_hz: float,
        signal: str = "raw",
        time_constant_s: float = DEFAULT_TIME_CONSTANT_S,
        every: int = 1,
    ) -> None:
        self.reference = np.asarray(reference, float)
        self.rate_hz, self.signal, self.time_constant_s = rate_hz, signal, time_constant_s
        self.every, self._calls = max(1, every), 0
        self.mean = np.zeros(len(self.reference))
        self.power: np.ndarray | None = None
        self.level = self.reference.copy()

    def update(self, samples: np.ndarray) -> None:
        """Take in a frame; with ``every`` n, only each n-th frame is looked at (standing for
        the n frames: the level is a mean over a minute, a live decoder's time is short)."""
        self._calls += 1
        if self._calls % self.every:
            return
        x = np.asarray(samples, float)
        a = min(1.0, self.every * len(x) / self.rate_hz / POWER_TIME_CONSTANT_S)
        if self.signal == "raw":
            self.mean += a * (x.mean(axis=0) - self.mean)
            x = x - self.mean
        power = np.mean(x**2, axis=0)
        if self.power is None:
            self.power = power
        self.power += a * (power - self.power)
        live = 0.5 * np.log(self.power + LOG_FLOOR**2)
        dt_s = self.every * len(x) / self.rate_hz
        self.level += min(1.0, dt_s / self.time_constant_s) * (live - self.level)

    @property
    def change(self) -> np.ndarray:
        return self.level - self.reference


class OnlineGain:
    """``apply(samples (k, C))`` -> the samples times each electrode's current gain, after
    updating the levels (:class:`LevelTracker`) from them: the gain undoes the level's change,
    within ``bound`` (log units)."""

    def __init__(self, levels: LevelTracker, bound: float = DEFAULT_BOUND) -> None:
        self.levels, self.bound = levels, bound
        self.log_gain = np.zeros(len(levels.reference))

    def apply(self, samples: np.ndarray) -> np.ndarray:
        self.levels.update(samples)
        self.log_gain = np.clip(-self.levels.change, -self.bound, self.bound)
        return np.asarray(samples, float) * np.exp(self.log_gain)


def session_level(profile: np.ndarray) -> np.ndarray:
    """The class-balanced level (C,) of a session's profile (classes, C) of mean log RMS."""
    return np.nanmean(profile, axis=0)
