"""Opt-in online adaptation while teleoperating: each electrode's gain re-centred, slowly and
within bounds, so that its live amplitude level matches the training session's.

Unsupervised: it assumes the live mix of gestures resembles the training session's (its
level is the class-balanced mean of the session's log RMS per electrode), which a long stretch
of one gesture breaks; hence the bounds and the slowness, and off by default (`teleop run
decoder --adapt`; measured in README, "Wearing the band again").
"""

from __future__ import annotations

import numpy as np

from services.decoder.donning import LOG_FLOOR

DEFAULT_TIME_CONSTANT_S = 60.0  # of the live level
DEFAULT_BOUND = np.log(2.0)  # a gain stays within x0.5 .. x2 (log units)
POWER_TIME_CONSTANT_S = 1.0  # of each electrode's power, before its log


class OnlineGain:
    """``apply(samples (k, C))`` -> the samples times each electrode's current gain, after
    updating the gains from them. ``reference`` (C,): the training session's level, mean log
    RMS per electrode; ``signal``: raw samples are centred by a running mean first."""

    def __init__(
        self,
        reference: np.ndarray,
        rate_hz: float,
        signal: str = "raw",
        time_constant_s: float = DEFAULT_TIME_CONSTANT_S,
        bound: float = DEFAULT_BOUND,
    ) -> None:
        self.reference = np.asarray(reference, float)
        self.rate_hz, self.signal = rate_hz, signal
        self.time_constant_s, self.bound = time_constant_s, bound
        channels = len(self.reference)
        self.mean = np.zeros(channels)
        self.power: np.ndarray | None = None
        self.level = self.reference.copy()
        self.log_gain = np.zeros(channels)

    def apply(self, samples: np.ndarray) -> np.ndarray:
        x = np.asarray(samples, float)
        dt = len(x) / self.rate_hz
        if self.signal == "raw":
            self.mean += min(1.0, dt / POWER_TIME_CONSTANT_S) * (x.mean(axis=0) - self.mean)
            x_c = x - self.mean
        else:
            x_c = x
        power = np.mean(x_c**2, axis=0)
        if self.power is None:
            self.power = power
        self.power += min(1.0, dt / POWER_TIME_CONSTANT_S) * (power - self.power)
        live = 0.5 * np.log(self.power + LOG_FLOOR**2)
        self.level += min(1.0, dt / self.time_constant_s) * (live - self.level)
        self.log_gain = np.clip(self.reference - self.level, -self.bound, self.bound)
        return x * np.exp(self.log_gain)


def session_level(profile: np.ndarray) -> np.ndarray:
    """The class-balanced level (C,) of a session's profile (classes, C) of mean log RMS."""
    return np.nanmean(profile, axis=0)
