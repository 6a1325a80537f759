"""A small file in NinaPro DB1's layout (MATLAB v5: ``emg`` 10 RMS electrodes at 100 Hz,
``glove`` 22 raw CyberGlove sensors, ``restimulus``, ``rerepetition``), made from a simple
forearm: each movement flexes a few glove sensors over ~2 s and drives a few electrodes'
amplitude with it. Not real data: for tests that must run without ../shared."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

RATE_HZ = 100.0


def db1_like(
    path: Path, movements: int = 4, repetitions: int = 6, seed: int = 0, emg_noise: float = 0.2
) -> Path:
    """Write the file: per movement, ``repetitions`` of 2 s movement and 1.5 s rest, each
    electrode's amplitude times (1 + ``emg_noise`` N(0, 1))**2."""
    rng = np.random.default_rng(seed)
    move, rest = int(2.0 * RATE_HZ), int(1.5 * RATE_HZ)
    mixing = rng.uniform(0.0, 1.0, (movements, 10)) ** 3  # activation -> electrode amplitude
    fingers = rng.uniform(0.2, 1.0, (movements, 22)) * (rng.random((movements, 22)) < 0.4)
    act, stim, reps = [], [], []
    for m in range(movements):
        for r in range(1, repetitions + 1):
            bump = np.sin(np.linspace(0.0, np.pi, move)) ** 2 * rng.uniform(0.7, 1.0)
            a = np.zeros((move + rest, movements))
            a[:move, m] = bump
            act.append(a)
            stim.append(np.r_[np.full(move, m + 1), np.zeros(rest, int)])
            reps.append(np.r_[np.full(move, r), np.zeros(rest, int)])
    activation = np.concatenate(act)
    n = len(activation)
    # the glove lags the muscles by ~100 ms; the electrodes' RMS is never below their noise
    lagged = np.vstack([np.zeros((10, movements)), activation[:-10]])
    glove = 60.0 + 120.0 * lagged @ fingers + rng.normal(0.0, 1.0, (n, 22))
    emg = 0.02 + activation @ mixing * (1.0 + emg_noise * rng.standard_normal((n, 10))) ** 2
    scipy.io.savemat(
        path,
        {
            "emg": emg,
            "glove": np.clip(glove, 1, 255),
            "restimulus": np.concatenate(stim)[:, None],
            "rerepetition": np.concatenate(reps)[:, None],
        },
    )
    return path
