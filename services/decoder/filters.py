"""Causal, stateful filters for streaming EMG (scipy.signal), cheap per live frame."""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import signal

from services.decoder.compiled import envelope_frame, median_push

SMALL_CHUNK = 32  # chunks up to this many samples are filtered by one compiled pass


class EnvelopeFilter:
    """Rectify, then low-pass with a ``window_s`` FIR (Hamming, ``cutoff_hz``): the EMG envelope.

    Causal and stateful: processing a stream in chunks gives the result of processing it at
    once (to rounding). The linear-phase FIR delays the envelope by ``window_s / 2``. The state
    is the last taps - 1 rectified samples; a live frame of k samples costs k x taps
    multiply-adds per channel in one compiled call (k <= 32), or k windows of taps; a chunk
    longer than the filter one ``scipy.signal.lfilter`` pass.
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
        self.b_rev = np.ascontiguousarray(self.b[::-1])
        self.reset()

    def reset(self) -> None:
        self.history = np.zeros((len(self.b) - 1, self.channels))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """x (n, channels) raw EMG -> (n, channels) envelope, in the input's units."""
        x = np.asarray(x, float)
        if x.ndim != 2 or x.shape[1] != self.channels:
            raise ValueError(f"expected (n, {self.channels}) samples, got {x.shape}")
        if len(x) <= SMALL_CHUNK:
            y = np.empty_like(x)
            envelope_frame(x, self.history, self.b_rev, y)
            return y
        x = np.abs(x)
        s = np.concatenate([self.history, x])
        taps = len(self.b)
        if len(x) <= taps:  # each output from its own window: O(k x taps), not O(taps^2)
            y = sliding_window_view(s, taps, axis=0) @ self.b[::-1]
        else:
            y = signal.lfilter(self.b, [1.0], s, axis=0)[taps - 1 :]
        self.history = s[len(x) :]
        return y


class RunningMedian:
    """Median of the last ``size`` vectors (causal), kept in a ring of rows."""

    def __init__(self, size: int) -> None:
        self.size = max(1, int(size))
        self.reset()

    def reset(self) -> None:
        self._ring: np.ndarray | None = None
        self._count = 0

    def __call__(self, value: np.ndarray) -> np.ndarray:
        """value (d,) -> the median (d,) of it and the ``size - 1`` before it."""
        value = np.asarray(value, float)
        if self._ring is None:
            self._ring = np.empty((self.size, len(value)))
        out = np.empty(len(value))
        median_push(self._ring, self._count, value, out)
        self._count += 1
        return out
