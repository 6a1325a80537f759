"""EMG features per sample, causal and stateful, the same offline and live. Pure (numpy).

* ``envelope`` (the default, the paper's): rectify, then the low-pass FIR of filters.py.
* Windowed time-domain features as in LibEMG (Eddy et al. 2023), each over the last
  ``window_s`` of samples, one value per channel: MAV (mean absolute value), RMS, WL (waveform
  length), ZC (zero crossings), SSC (slope sign changes, ``(x1 - x0)(x1 - x2) >= 0``), VAR,
  and the groups ``td`` (Hudgins: MAV, ZC, SSC, WL) and ``tdpsd`` (Khushaba: M0, M2, M4,
  SPARSI, IRF, WLF). A spec joins names with ``+`` (``mav+wl``). Columns are feature-major:
  all channels of the first feature, then the next.

Every windowed feature is a moving sum of per-sample terms, so a frame costs O(window) and a
whole recording O(samples) (cumulative sums), never O(samples x window). Before a window has
filled, the missing samples count as zeros, as the envelope filter starts from rest.
"""

from __future__ import annotations

import numpy as np

from services.decoder.compiled_tdpsd import tdpsd_window
from services.decoder.feature_specs import GROUPS, feature_names
from services.decoder.filters import EnvelopeFilter

EPS = np.spacing(1)  # LibEMG's floor inside log(x^2)


def moving_sum(q: np.ndarray, length: int, rows: int) -> np.ndarray:
    """Sums of ``length`` consecutive rows of q (m, C), for its last ``rows`` rows."""
    c = np.cumsum(np.vstack([np.zeros((1, q.shape[1])), q]), axis=0)
    end = np.arange(len(q) - rows, len(q)) + 1
    return c[end] - c[np.maximum(end - length, 0)]


def _log_abs(v: np.ndarray) -> np.ndarray:
    return np.log(np.maximum(np.abs(v), 1e-300))


class WindowFeatures:
    """Windowed features of a stream (n, C) -> (n, F * C), chunk by chunk."""

    def __init__(
        self, fs_hz: float, channels: int, names: tuple[str, ...], window_s: float = 0.2
    ) -> None:
        self.window = max(3, int(round(window_s * fs_hz)))
        self.channels, self.names = channels, names
        self.warm_up_samples = self.window
        self.delay_s = (self.window - 1) / 2 / fs_hz
        self.reset()

    @property
    def width(self) -> int:
        return len(self.names) * self.channels

    def reset(self) -> None:
        self.tail = np.zeros((self.window - 1, self.channels))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        s = self._push(x)
        sums = _Sums(s, self.window, len(x))
        return np.hstack([getattr(sums, name)() for name in self.names])

    def newest(self, x: np.ndarray) -> np.ndarray:
        """The features (1, F) of the newest sample of x (n, C) only, the state moved past
        all of x: what a live frame needs (TDPSD in one compiled call)."""
        s = self._push(x)
        if self.names == GROUPS["tdpsd"]:
            out = np.empty((1, self.width))
            tdpsd_window(np.ascontiguousarray(s[len(s) - self.window :]), out[0])
            return out
        sums = _Sums(s, self.window, 1)
        return np.hstack([getattr(sums, name)() for name in self.names])

    def _push(self, x: np.ndarray) -> np.ndarray:
        """The history and x (n, C) as one array; the history moves on past x."""
        x = np.asarray(x, float)
        if x.ndim != 2 or x.shape[1] != self.channels:
            raise ValueError(f"expected (n, {self.channels}) samples, got {x.shape}")
        s = np.vstack([self.tail, x])
        self.tail = s[len(s) - (self.window - 1) :]
        return s


class _Sums:
    """Moving sums over windows of ``window`` samples of s (m, C), for its last ``rows`` rows
    (the first window - 1 rows of s are history)."""

    def __init__(self, s: np.ndarray, window: int, rows: int) -> None:
        self.s, self.w, self.rows = s, window, rows
        self._cache: dict[str, tuple[np.ndarray, ...]] = {}

    def _sum(self, q: np.ndarray, length: int) -> np.ndarray:
        return moving_sum(q, length, self.rows)

    def mav(self) -> np.ndarray:
        return self._sum(np.abs(self.s), self.w) / self.w

    def rms(self) -> np.ndarray:
        return np.sqrt(np.maximum(self._sum(self.s**2, self.w), 0.0) / self.w)

    def var(self) -> np.ndarray:
        mean = self._sum(self.s, self.w) / self.w
        return np.maximum(self._sum(self.s**2, self.w) / self.w - mean**2, 0.0)

    def wl(self) -> np.ndarray:
        return self._sum(np.abs(np.diff(self.s, axis=0)), self.w - 1)

    def zc(self) -> np.ndarray:
        sign = np.sign(self.s)
        return self._sum((np.abs(np.diff(sign, axis=0)) == 2).astype(float), self.w - 1)

    def ssc(self) -> np.ndarray:
        s = self.s
        turn = ((s[1:-1] - s[:-2]) * (s[1:-1] - s[2:])) >= 0.0
        return self._sum(turn.astype(float), self.w - 2)

    # --- TDPSD (Khushaba et al. 2012), as LibEMG computes it
    def _moments(self, which: str) -> tuple[np.ndarray, ...]:
        """m0, m2, m4 (power-0.1 normalised), sum |d1|, sum |d2| of the signal ("ebp") or of
        its log-power ("efp")."""
        if which not in self._cache:
            v = self.s if which == "ebp" else np.log(self.s**2 + EPS)
            d1 = np.diff(v, axis=0)
            d2 = np.diff(d1, axis=0)
            n = self.w - 1

            def norm(m):
                return np.maximum(m, 0.0) ** 0.1 / 0.1

            m0 = norm(np.sqrt(np.maximum(self._sum(v**2, self.w), 0.0)) / n)
            m2 = norm(np.sqrt(np.maximum(self._sum(d1**2, self.w - 1), 0.0) / n))
            m4 = norm(np.sqrt(np.maximum(self._sum(d2**2, self.w - 2), 0.0) / n))
            self._cache[which] = (
                m0,
                m2,
                m4,
                self._sum(np.abs(d1), self.w - 1),
                self._sum(np.abs(d2), self.w - 2),
            )
        return self._cache[which]

    def _combined(self, closure) -> np.ndarray:
        ebp, efp = closure(*self._moments("ebp")), closure(*self._moments("efp"))
        den = efp * efp + ebp * ebp
        return np.where(den > 0, -2.0 * efp * ebp / np.where(den > 0, den, 1.0), 0.0)

    def m0(self) -> np.ndarray:
        return self._combined(lambda m0, m2, m4, a1, a2: _log_abs(m0))

    def m2(self) -> np.ndarray:
        return self._combined(lambda m0, m2, m4, a1, a2: _log_abs(m0 - m2))

    def m4(self) -> np.ndarray:
        return self._combined(lambda m0, m2, m4, a1, a2: _log_abs(m0 - m4))

    def sparsi(self) -> np.ndarray:
        return self._combined(
            lambda m0, m2, m4, a1, a2: _log_abs(
                np.sqrt(np.abs((m0 - m2) * (m0 - m4))) / np.maximum(m0, 1e-300)
            )
        )

    def irf(self) -> np.ndarray:
        return self._combined(
            lambda m0, m2, m4, a1, a2: _log_abs(m2 / np.maximum(np.sqrt(m0 * m4), 1e-300))
        )

    def wlf(self) -> np.ndarray:
        return self._combined(
            lambda m0, m2, m4, a1, a2: _log_abs(np.sqrt(a1 / np.maximum(a2, 1e-300)))
        )


class EnvelopeFeatures:
    """The envelope as a feature set: (n, C) -> (n, C)."""

    def __init__(self, fs_hz: float, channels: int, window_s: float, cutoff_hz: float) -> None:
        self.filter = EnvelopeFilter(fs_hz, channels, window_s, cutoff_hz)
        self.channels, self.width = channels, channels
        self.warm_up_samples = int(round(window_s * fs_hz))
        self.delay_s = self.filter.delay_s

    def reset(self) -> None:
        self.filter.reset()

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.filter(x)

    def newest(self, x: np.ndarray) -> np.ndarray:
        """The envelope (1, C) of the newest sample of x (n, C)."""
        return self.filter(x)[-1:]


def feature_extractor(
    spec: str,
    fs_hz: float,
    channels: int,
    filter_window_s: float,
    filter_cutoff_hz: float,
    feature_window_s: float,
) -> EnvelopeFeatures | WindowFeatures:
    """The stateful extractor a spec names: ``envelope`` (filter window s, cut-off Hz) or
    windowed features over ``feature_window_s``."""
    names = feature_names(spec)
    if names == ("envelope",):
        return EnvelopeFeatures(fs_hz, channels, filter_window_s, filter_cutoff_hz)
    return WindowFeatures(fs_hz, channels, names, feature_window_s)
