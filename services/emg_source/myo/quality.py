"""EMG signal quality over a sliding window: stuck or saturated channels, measured rate. Pure."""

from __future__ import annotations

from collections import deque

import numpy as np


class SignalQuality:
    """Keeps the last ``window_s`` seconds of samples (nominal ``rate_hz``) with arrival times."""

    def __init__(self, channels: int, rate_hz: float, window_s: float = 1.0) -> None:
        self.window_s = window_s
        self._samples: deque[np.ndarray] = deque(maxlen=int(rate_hz * window_s * 2))
        self._times: deque[float] = deque(maxlen=int(rate_hz * window_s * 2))
        self.channels = channels

    def add(self, samples: np.ndarray, t_s: float) -> None:
        for row in np.atleast_2d(samples):
            self._samples.append(row)
            self._times.append(t_s)

    def report(self, now_s: float) -> dict[str, str | float]:
        recent = [
            s for s, t in zip(self._samples, self._times, strict=True) if now_s - t <= self.window_s
        ]
        if not recent:
            return {"rate_hz": 0.0, "stuck_channels": "", "saturated_channels": ""}
        x = np.stack(recent).astype(int)
        stuck = np.flatnonzero(x.std(axis=0) == 0) if len(x) > 10 else []
        saturated = np.flatnonzero(((x >= 127) | (x <= -128)).mean(axis=0) > 0.05)
        return {
            "rate_hz": round(len(x) / self.window_s, 1),
            "stuck_channels": ",".join(str(c) for c in stuck),
            "saturated_channels": ",".join(str(c) for c in saturated),
        }
