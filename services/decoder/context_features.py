"""The regressors' default features: log amplitude with a short history. Pure (numpy, scipy).

Three causal stages per channel:

1. **Amplitude.** Raw EMG is rectified and low-passed (the envelope filter of filters.py);
   a source whose samples already are an amplitude (``signal`` "amplitude": NinaPro DB1's
   Otto Bock electrodes output an RMS) is only smoothed by a moving average of
   ``amplitude_window_s``, never rectified again.
2. **Log.** ``z = log(a + floor)``: muscle force grows roughly with the log of the EMG
   amplitude, and the log turns a person's or a day's electrode gain into an offset that the
   scaler removes. ``floor`` (in the amplitude's units) keeps the quiet baseline finite; it is
   fitted on the training data (:func:`fitted_floor`) and stored in the model.
3. **History.** Exponential moving averages of z with time constants ``time_constants_s``:
   how the activation evolved over the last seconds, which a single sample cannot tell (a
   finger flexed a second ago and now held looks like rest in its amplitude).
4. **Peak hold.** Per ``hold_s``: the highest z of the past, falling by one (the amplitude by
   a factor e) every ``hold_s`` seconds, ``h[t] = max(z[t], h[t-1] - 1 / (hold_s fs))``: which
   muscles the last contraction used, kept through the relaxation after it, when the averages
   have already fallen to rest. A relaxed hand's posture depends on the movement it comes
   from (on DB1 the movement before a rest explains 73-95 % of how the rests' postures
   differ), which the quiet EMG of the rest cannot tell.

Columns are feature-major blocks of ``channels``: z, then each average, then each hold (the
layout armband rotations and block scaling expect). On NinaPro DB1 (4 subjects, Method 1 KRR,
ratio to the mean predictor) the stages took the median from 0.69x to about 0.53x
(docs/real_recordings.md).
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from services.decoder.features import moving_sum
from services.decoder.filters import EnvelopeFilter

SIGNALS = ("raw", "amplitude")
SMALL_FRAME = 32  # frames up to this many samples step the averages sample by sample


def check_signal(kind: str) -> str:
    """``kind`` if it is a known signal kind; ValueError naming them otherwise."""
    if kind not in SIGNALS:
        raise ValueError(f"signal {kind!r} is not one of {', '.join(SIGNALS)}")
    return kind


class MovingAverage:
    """Causal mean of the last ``window`` samples (n, C), stateful; missing history is 0."""

    def __init__(self, window: int, channels: int) -> None:
        self.window, self.channels = max(1, int(window)), channels
        self.reset()

    def reset(self) -> None:
        self.tail = np.zeros((self.window - 1, self.channels))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        s = np.vstack([self.tail, x])
        self.tail = s[len(s) - (self.window - 1) :]
        return moving_sum(s, self.window, len(x)) / self.window


class ContextFeatures:
    """Log amplitude and its moving averages: (n, C) -> (n, (1 + T) C), chunk by chunk."""

    def __init__(
        self,
        fs_hz: float,
        channels: int,
        signal_kind: str,
        floor: float,
        time_constants_s: tuple[float, ...],
        amplitude_window_s: float,
        filter_window_s: float,
        filter_cutoff_hz: float,
        hold_s: tuple[float, ...] = (),
    ) -> None:
        """``floor`` in the amplitude's units (> 0); time constants and holds s; windows s;
        cut-off Hz."""
        if not floor > 0:
            raise ValueError(f"the log floor must be positive, not {floor}")
        if any(not t > 0 for t in time_constants_s):
            raise ValueError(f"time constants must be positive seconds, not {time_constants_s}")
        if any(not t > 0 for t in hold_s):
            raise ValueError(f"peak holds must be positive seconds, not {hold_s}")
        self.channels, self.floor = channels, float(floor)
        self.amplitude = amplitude_stage(
            fs_hz, channels, signal_kind, amplitude_window_s, filter_window_s, filter_cutoff_hz
        )
        self.warm_up_samples = amplitude_warm_up(
            fs_hz, signal_kind, amplitude_window_s, filter_window_s
        )
        self.delay_s = (self.warm_up_samples - 1) / 2 / fs_hz
        # e[t] = e[t-1] + k (z[t] - e[t-1]): the exact discretisation of a time constant
        self.gain = 1.0 - np.exp(-1.0 / (np.asarray(time_constants_s, float) * fs_hz))
        self.fall = 1.0 / (np.asarray(hold_s, float) * fs_hz)  # (H,) per sample
        self.width = (1 + len(self.gain) + len(self.fall)) * channels
        self.reset()

    def reset(self) -> None:
        self.amplitude.reset()
        self.state: np.ndarray | None = None  # (T, C) the averages, set by the first sample
        self.held: np.ndarray | None = None  # (H, C) the holds, set by the first sample

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, float)
        if x.ndim != 2 or x.shape[1] != self.channels:
            raise ValueError(f"expected (n, {self.channels}) samples, got {x.shape}")
        if not len(x):
            return np.empty((0, self.width))
        z = np.log(np.maximum(self.amplitude(x), 0.0) + self.floor)
        if self.state is None:
            self.state = np.repeat(z[:1], len(self.gain), axis=0)
            self.held = np.repeat(z[:1], len(self.fall), axis=0)
        return np.hstack([z, *self._averages(z), *self._holds(z)])

    def newest(self, x: np.ndarray) -> np.ndarray:
        """The features (1, F) of the newest sample of x (n, C), the state moved past x."""
        return self(x)[-1:]

    def _averages(self, z: np.ndarray) -> list[np.ndarray]:
        assert self.state is not None
        if len(z) <= SMALL_FRAME:
            out = np.empty((len(self.gain), len(z), self.channels))
            k = self.gain[:, None]
            for i, row in enumerate(z):
                self.state += k * (row - self.state)
                out[:, i] = self.state
            return list(out)
        averages = []
        for j, k in enumerate(self.gain):
            zi = ((1.0 - k) * self.state[j])[None, :]
            y, _ = signal.lfilter([k], [1.0, k - 1.0], z, axis=0, zi=zi)
            averages.append(y)
            self.state[j] = y[-1]
        return averages

    def _holds(self, z: np.ndarray) -> list[np.ndarray]:
        """h[t] = max over s <= t of z[s] - fall (t - s), the hold before z included: a
        running maximum of z[s] + fall s, exact for a chunk of any length."""
        assert self.held is not None
        steps = np.arange(1, len(z) + 1)[:, None]
        holds = []
        for j, fall in enumerate(self.fall):
            rising = np.maximum.accumulate(z + fall * steps, axis=0)
            h = np.maximum(rising, self.held[j]) - fall * steps
            holds.append(h)
            self.held[j] = h[-1]
        return holds


def amplitude_stage(
    fs_hz: float,
    channels: int,
    signal_kind: str,
    amplitude_window_s: float,
    filter_window_s: float,
    filter_cutoff_hz: float,
) -> EnvelopeFilter | MovingAverage:
    """The stateful amplitude of a ``signal_kind`` stream: the envelope of raw EMG, a moving
    average of an amplitude."""
    if check_signal(signal_kind) == "raw":
        return EnvelopeFilter(fs_hz, channels, filter_window_s, filter_cutoff_hz)
    return MovingAverage(round(amplitude_window_s * fs_hz), channels)


def amplitude_warm_up(
    fs_hz: float, signal_kind: str, amplitude_window_s: float, filter_window_s: float
) -> int:
    """Samples before the amplitude stage has a full window."""
    window_s = filter_window_s if signal_kind == "raw" else amplitude_window_s
    return max(1, int(round(window_s * fs_hz)))


def fitted_floor(amplitude: np.ndarray, fraction: float) -> float:
    """The log floor for amplitudes (n, C): ``fraction`` of the channels' median 99th
    percentile (one value for all channels, so a rotated band sees the same floor)."""
    high = np.percentile(np.maximum(amplitude, 0.0), 99, axis=0)
    floor = fraction * float(np.median(high))
    return floor if floor > 0 else 1.0
