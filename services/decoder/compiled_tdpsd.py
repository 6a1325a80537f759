"""Khushaba's TDPSD features (features.py, as LibEMG computes them) of one window, compiled
with numba: a live frame needs only its newest window, and the numpy version's ~100 array
calls cost ~3 ms a frame where the arithmetic costs microseconds. Cached on disk like
compiled.py. tests/services/decoder/test_features.py checks it equals the numpy version."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

EPS = np.spacing(1)


@njit(cache=True, nogil=True)
def _moments(window: np.ndarray, c: int, log_power: bool) -> tuple:
    """m0, m2, m4 (power-0.1 normalised) and sum |d1|, sum |d2| of channel ``c`` of the
    window (w, C): of the signal, or of its log-power when ``log_power``."""
    w = window.shape[0]
    s0 = s2 = s4 = a1 = a2 = 0.0
    prev = prev_d1 = 0.0
    for i in range(w):
        x = window[i, c]
        v = math.log(x * x + EPS) if log_power else x
        s0 += v * v
        if i >= 1:
            d1 = v - prev
            s2 += d1 * d1
            a1 += abs(d1)
            if i >= 2:
                d2 = d1 - prev_d1
                s4 += d2 * d2
                a2 += abs(d2)
            prev_d1 = d1
        prev = v
    n = w - 1
    m0 = (math.sqrt(s0) / n) ** 0.1 / 0.1
    m2 = math.sqrt(s2 / n) ** 0.1 / 0.1
    m4 = math.sqrt(s4 / n) ** 0.1 / 0.1
    return m0, m2, m4, a1, a2


@njit(cache=True, nogil=True)
def _log_abs(v: float) -> float:
    return math.log(max(abs(v), 1e-300))


@njit(cache=True, nogil=True)
def _features(m0: float, m2: float, m4: float, a1: float, a2: float, out: np.ndarray) -> None:
    """The six TDPSD quantities of one domain's moments, before the two domains combine."""
    out[0] = _log_abs(m0)
    out[1] = _log_abs(m0 - m2)
    out[2] = _log_abs(m0 - m4)
    out[3] = _log_abs(math.sqrt(abs((m0 - m2) * (m0 - m4))) / max(m0, 1e-300))
    out[4] = _log_abs(m2 / max(math.sqrt(m0 * m4), 1e-300))
    out[5] = _log_abs(math.sqrt(a1 / max(a2, 1e-300)))


@njit(cache=True, nogil=True)
def tdpsd_window(window: np.ndarray, out: np.ndarray) -> None:
    """TDPSD of the window (w, C) -> out (6 C,), feature-major (M0 of every channel, then
    M2, M4, SPARSI, IRF, WLF)."""
    channels = window.shape[1]
    ebp = np.empty(6)
    efp = np.empty(6)
    for c in range(channels):
        m0, m2, m4, a1, a2 = _moments(window, c, False)
        _features(m0, m2, m4, a1, a2, ebp)
        m0, m2, m4, a1, a2 = _moments(window, c, True)
        _features(m0, m2, m4, a1, a2, efp)
        for k in range(6):
            den = efp[k] * efp[k] + ebp[k] * ebp[k]
            out[k * channels + c] = -2.0 * efp[k] * ebp[k] / den if den > 0 else 0.0
