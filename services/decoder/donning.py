"""The armband put on again: each class's per-electrode amplitude (a session's *profile*), the
band's rotation found by matching a new session's profile to the model's, each electrode's
change of gain (contact) once the rotation is undone, and both undone on the samples before
anything else sees them.

Convention: a band turned by ``k`` electrodes shows on its channel ``c`` what the model's
session showed on channel ``c - k`` (mod C): new samples are ``np.roll(old, k, axis=1)``, and
:func:`unrotate` turns them back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LOG_FLOOR = 1e-9  # added to an RMS before its log (a dead channel of zeros)
GAIN_BOUND = float(np.log(2.0))  # a re-estimated gain stays within x0.5 .. x2 (log units)


def channel_profile(emg: np.ndarray, labels: np.ndarray, classes: int, signal: str) -> np.ndarray:
    """Mean log RMS (log of the samples' units) of each electrode in each class: (classes, C),
    NaN rows for classes without samples. emg (n, C) of a ``signal`` stream ("raw": each
    channel's mean is removed first, so a DC offset is not taken for activity; "amplitude":
    as it is); labels (n,) class indices (< 0: none)."""
    emg = np.asarray(emg, float)
    if signal == "raw" and len(emg):
        emg = emg - emg.mean(axis=0)
    labels = np.asarray(labels)
    out = np.full((classes, emg.shape[1]), np.nan)
    for k in range(classes):
        rows = emg[labels == k]
        if len(rows):
            out[k] = np.log(np.sqrt(np.mean(rows**2, axis=0)) + LOG_FLOOR)
    return out


@dataclass(frozen=True)
class Rotation:
    """How far the band turned (electrodes, -(C-1)//2 .. C//2, positive: channel c now sees
    what c - k saw), the mismatch of every shift 0 .. C-1 (mean squared log-RMS difference of
    the profiles, each centred), and how clear the choice is (the second-best mismatch over
    the best: 1 is a tie)."""

    electrodes: int
    mismatch: tuple[float, ...]
    clarity: float

    def describe(self) -> str:
        turned = "not turned" if self.electrodes == 0 else f"turned {self.electrodes:+d} electrodes"
        return f"band {turned} (second-best shift fits {self.clarity:.1f}x worse)"


def estimate_rotation(reference: np.ndarray, profile: np.ndarray) -> Rotation:
    """The shift that best maps ``reference`` (classes, C) onto ``profile`` (classes, C),
    over the classes both have; each class row centred first (a change of overall gain is not
    a rotation). ValueError without a class in common."""
    both = ~np.isnan(reference).any(axis=1) & ~np.isnan(profile).any(axis=1)
    if not both.any():
        raise ValueError("the new recording has none of the classes of the model's session")
    ref = reference[both] - reference[both].mean(axis=1, keepdims=True)
    new = profile[both] - profile[both].mean(axis=1, keepdims=True)
    channels = ref.shape[1]
    mismatch = np.array([np.mean((np.roll(ref, k, axis=1) - new) ** 2) for k in range(channels)])
    order = np.argsort(mismatch)
    best = int(order[0])
    clarity = float(mismatch[order[1]] / max(mismatch[best], 1e-12)) if channels > 1 else 1.0
    electrodes = best if best <= channels // 2 else best - channels
    return Rotation(electrodes, tuple(float(m) for m in mismatch), clarity)


def unrotate(samples: np.ndarray, electrodes: int) -> np.ndarray:
    """Samples (k, C) of a band turned by ``electrodes`` as the model's session saw them."""
    return np.roll(samples, -electrodes, axis=1) if electrodes else samples


def gain_change(reference: np.ndarray, profile: np.ndarray) -> np.ndarray:
    """Each electrode's change of log gain (C,) from ``reference`` to ``profile`` (classes, C,
    the rotation already undone): the median over the classes both have, within
    ``GAIN_BOUND``."""
    both = ~np.isnan(reference).any(axis=1) & ~np.isnan(profile).any(axis=1)
    if not both.any():
        raise ValueError("the new recording has none of the classes of the model's session")
    change = np.median(profile[both] - reference[both], axis=0)
    return np.clip(change, -GAIN_BOUND, GAIN_BOUND)


def to_model_frame(samples: np.ndarray, electrodes: int, log_gain: np.ndarray) -> np.ndarray:
    """Samples (k, C) of a band turned by ``electrodes`` whose electrodes' gains changed by
    ``log_gain`` (C, in the model's order) as the model's session saw them."""
    back = unrotate(samples, electrodes)
    return back * np.exp(-log_gain) if np.any(log_gain) else back
