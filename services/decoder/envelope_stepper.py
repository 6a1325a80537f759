"""What the streaming EMG decoders of Methods 2-4 share: check each frame, filter it into the
envelope, and size their running medians in frames once the frame length is known."""

from __future__ import annotations

import numpy as np

from services.decoder.filters import EnvelopeFilter, RunningMedian
from services.decoder.online import Decoded


def stream_of(model: object) -> tuple[float, int, float, float]:
    """(rate_hz, channels, filter_window_s, filter_cutoff_hz) of a fitted model."""
    m = model
    return (m.rate_hz, m.channels, m.filter_window_s, m.filter_cutoff_hz)  # type: ignore[attr-defined]


class EnvelopeStepper:
    """``step(samples (k, C))`` -> :meth:`decode` of the last envelope sample (1, C)."""

    def __init__(
        self,
        rate_hz: float,
        channels: int,
        window_s: float,
        cutoff_hz: float,
        median_window_s: float = 0.2,
    ) -> None:
        self.rate_hz, self.channels = rate_hz, channels
        self.filter = EnvelopeFilter(rate_hz, channels, window_s, cutoff_hz)
        self.median_window_s = median_window_s
        self.median: RunningMedian | None = None
        self.frames_per_s = 0.0

    def step(self, samples: np.ndarray, stalled: bool = False) -> Decoded:
        samples = np.asarray(samples)
        if samples.ndim != 2 or samples.shape[1] != self.channels:
            raise ValueError(
                f"frame has shape {samples.shape}, the model expects (k, {self.channels})"
            )
        if self.median is None:
            self.frames_per_s = self.rate_hz / len(samples)
            self.median = RunningMedian(round(self.median_window_s * self.frames_per_s))
        return self.decode(self.filter(samples)[-1:])

    def decode(self, envelope: np.ndarray) -> Decoded:
        raise NotImplementedError
