"""Method 3 (Matrone et al. 2012, as the paper adapts it to an armband): an empirical 2-D
regression from agonist/antagonist EMG. Pure.

Calibration is four maximum voluntary contraction (MVC) holds of the wrist (flexion, extension,
abduction = radial deviation, adduction = ulnar deviation) plus rest. Each motion gets one
electrode: the one whose envelope rises most above the antagonist's during that motion's hold
(the armband's stand-in for a sensor placed on the muscle), unless the user names the
electrodes. Its envelope is normalised between rest and that motion's MVC:

    a_m = clip((e[c_m] - rest[c_m]) / (mvc_m[c_m] - rest[c_m]), 0, 1)
    C1 = a_flexion - a_extension        C2 = a_abduction - a_adduction      (each in [-1, 1])

Mapping into T (position control, as Matrone drove the hand's first two postural synergies):
at rest the hand is half open, ``REST_PSI``; C1 moves it along the open-close synergy (flexion
closes: sigma down, epsilon up; extension opens) and C2 along spread (abduction spreads the
fingers, adduction brings them together):

    psi = REST_PSI + C1 * CLOSE_DIRECTION + C2 * SPREAD_DIRECTION     (alpha, sigma, epsilon)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from services.decoder.envelope_stepper import EnvelopeStepper, stream_of
from services.decoder.online import Decoded

MOTIONS = ("flexion", "extension", "abduction", "adduction")
ANTAGONIST = {"flexion": "extension", "extension": "flexion", "abduction": "adduction"}
ANTAGONIST["adduction"] = "abduction"
REST_PSI = np.array([0.5, 0.5, 0.3])
CLOSE_DIRECTION = np.array([0.0, -0.5, 0.3])
SPREAD_DIRECTION = np.array([0.5, 0.0, 0.0])
ACTIVE_LEVEL = 0.3  # a motion whose normalised level exceeds this is reported as the gesture


@dataclass
class MatroneModel:
    channels_used: np.ndarray  # (4,) electrode per motion, in MOTIONS order
    rest: np.ndarray  # (C,) envelope at rest
    mvc: np.ndarray  # (4, C) envelope at each motion's MVC
    rate_hz: float
    channels: int
    filter_window_s: float
    filter_cutoff_hz: float

    def levels(self, envelope: np.ndarray) -> np.ndarray:
        """Normalised activation of each motion's electrode (n, 4) in [0, 1]."""
        env = np.asarray(envelope, float)[..., self.channels_used]
        rest = self.rest[self.channels_used]
        span = self.mvc[np.arange(len(MOTIONS)), self.channels_used] - rest
        return np.clip((env - rest) / np.maximum(span, 1e-9), 0.0, 1.0)

    def project(self, envelope: np.ndarray) -> np.ndarray:
        """Envelope (n, C) -> (C1, C2) (n, 2), each in [-1, 1]."""
        a = self.levels(envelope)
        return np.stack([a[..., 0] - a[..., 1], a[..., 2] - a[..., 3]], axis=-1)

    @staticmethod
    def psi(c: np.ndarray) -> np.ndarray:
        """(C1, C2) (..., 2) -> psi (..., 3) in T."""
        c = np.asarray(c, float)
        return REST_PSI + c[..., :1] * CLOSE_DIRECTION + c[..., 1:2] * SPREAD_DIRECTION


def calibrate(
    envelope: np.ndarray,
    labels: np.ndarray,
    channels: tuple[int, int, int, int] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From envelope samples (n, C) labelled ``"rest"`` or a motion name (others ignored):
    (electrode per motion (4,), rest envelope (C,), MVC envelope per motion (4, C)), each level
    the median over its samples."""
    labels = np.asarray(labels)
    missing = [m for m in ("rest", *MOTIONS) if (labels == m).sum() < 10]
    if missing:
        raise ValueError(f"the matrone method needs holds of {', '.join(missing)}")
    rest = np.median(envelope[labels == "rest"], axis=0)
    mvc = np.stack([np.median(envelope[labels == m], axis=0) for m in MOTIONS])
    if channels is None:
        chosen = [
            int(np.argmax(mvc[k] - mvc[MOTIONS.index(ANTAGONIST[m])]))
            for k, m in enumerate(MOTIONS)
        ]
    else:
        chosen = [int(c) for c in channels]
        if len(chosen) != 4 or not all(0 <= c < envelope.shape[1] for c in chosen):
            raise ValueError(f"channels must be 4 electrode indices in [0, {envelope.shape[1]})")
    return np.array(chosen), rest, mvc


class OnlineMatroneDecoder(EnvelopeStepper):
    """Per frame: envelope -> (C1, C2) -> median over ``median_window_s`` -> psi."""

    def __init__(self, model: MatroneModel, median_window_s: float = 0.2) -> None:
        super().__init__(*stream_of(model), median_window_s)
        self.model = model

    def decode(self, env: np.ndarray) -> Decoded:
        assert self.median is not None
        c = self.median(self.model.project(env)[0])
        levels = self.model.levels(env)[0]
        k = int(np.argmax(levels))
        gesture = MOTIONS[k] if levels[k] > ACTIVE_LEVEL else "rest"
        return Decoded(self.model.psi(c), "normal", gesture)


VARIANCE_ROWS = {
    "rest": ("rest",),
    "flexion/extension": ("flexion", "extension"),
    "abduction/adduction": ("abduction", "adduction"),
}
# an axis follows its motion when its variance during that motion is this many times its
# variance at rest and during the other motion
FOLLOWS_OVER_REST = 10.0
FOLLOWS_OVER_OTHER = 2.0


def variance_check(c: np.ndarray, labels: np.ndarray, settle: int = 0) -> dict:
    """The paper's check: variance of C1 and C2 (c (n, 2)) at rest, during flexion/extension and
    during abduction/adduction (``labels`` per sample: "rest" or a motion name), and whether
    each axis follows its motion (C1 flexion/extension, C2 abduction/adduction). The first
    ``settle`` samples after every change of label (the envelope still moving) are left out."""
    labels = np.asarray(labels)
    change = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
    since = (
        np.arange(len(labels))
        - change[np.searchsorted(change, np.arange(len(labels)), "right") - 1]
    )
    rows = {}
    for row, names in VARIANCE_ROWS.items():
        mask = np.isin(labels, names) & (since >= settle)
        if mask.sum() < 10:
            raise ValueError(f"the recording has too few samples of {row}")
        rows[row] = {
            "samples": int(mask.sum()),
            "var_c1": float(np.var(c[mask, 0])),
            "var_c2": float(np.var(c[mask, 1])),
        }
    floor = 1e-12

    def follows(axis: str, own: str, other: str) -> bool:
        v = {r: max(rows[r][axis], floor) for r in rows}
        return v[own] >= FOLLOWS_OVER_REST * v["rest"] and v[own] >= FOLLOWS_OVER_OTHER * v[other]

    return {
        "rows": rows,
        "c1_follows_flexion_extension": follows(
            "var_c1", "flexion/extension", "abduction/adduction"
        ),
        "c2_follows_abduction_adduction": follows(
            "var_c2", "abduction/adduction", "flexion/extension"
        ),
    }
