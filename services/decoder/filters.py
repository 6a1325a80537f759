"""Causal, stateful filters for streaming EMG (scipy.signal)."""

from __future__ import annotations

from collections import deque

import numpy as np
from scipy import signal


class EnvelopeFilter:
    """Rectify, then low-pass with a ``window_s`` FIR (Hamming, ``cutoff_hz``): the EMG envelope.

    Causal and stateful: processing a stream in chunks gives exactly the result of processing it
    at once. The linear-phase FIR delays the envelope by ``window_s / 2``.
    """

    def __init__(
        self, fs_hz: float, channels: int, window_s: float = 0.5, cutoff_hz: float = 2.0
    ) -> None:
        taps = max(3, int(round(window_s * fs_hz)) | 1)
        if not 0 < cutoff_hz < fs_hz / 2:
            raise ValueError(f"cutoff {cutoff_hz} Hz must lie in (0, {fs_hz / 2}) Hz")
        self.b = signal.firwin(taps, cutoff_hz, fs=fs_hz)
        self.fs_hz = fs_hz
        self.channels = channels
        self.delay_s = (taps - 1) / 2 / fs_hz
        self.reset()

    def reset(self) -> None:
        self.zi = np.zeros((len(self.b) - 1, self.channels))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """x (n, channels) raw EMG -> (n, channels) envelope, in the input's units."""
        x = np.abs(np.asarray(x, float))
        if x.ndim != 2 or x.shape[1] != self.channels:
            raise ValueError(f"expected (n, {self.channels}) samples, got {x.shape}")
        y, self.zi = signal.lfilter(self.b, [1.0], x, axis=0, zi=self.zi)
        return y


class RunningMedian:
    """Median of the last ``size`` vectors (causal)."""

    def __init__(self, size: int) -> None:
        self.size = max(1, int(size))
        self._buf: deque[np.ndarray] = deque(maxlen=self.size)

    def reset(self) -> None:
        self._buf.clear()

    def __call__(self, value: np.ndarray) -> np.ndarray:
        self._buf.append(np.asarray(value, float))
        return np.median(np.stack(self._buf), axis=0)
