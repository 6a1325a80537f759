"""Method 3 (Matrone et al. 2012, as the paper adapts it to an armband): an empirical 2-D
regression from agonist/antagonist EMG.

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

import time
from typing import Any

import numpy as np

from common.method_card import Instructions, MethodCard
from services.decoder.frame_models import FrameResult
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import emg_features, training_summary, warm_up_samples
from services.decoder.methods.base import Decoded, DecoderMethod, estimator_params
from services.decoder.methods.envelope_stepper import MEDIAN_WINDOW_S, EnvelopeStepper

MOTIONS = ("flexion", "extension", "abduction", "adduction")
ANTAGONIST = {"flexion": "extension", "extension": "flexion", "abduction": "adduction"}
ANTAGONIST["adduction"] = "abduction"
REST_PSI = np.array([0.5, 0.5, 0.3])
CLOSE_DIRECTION = np.array([0.0, -0.5, 0.3])
SPREAD_DIRECTION = np.array([0.5, 0.0, 0.0])
ACTIVE_LEVEL = 0.3  # a motion whose normalised level exceeds this is reported as the gesture


_L = LearnerParams()
CARD = MethodCard(
    name="matrone",
    title="Method 3 (matrone)",
    summary="wrist flexion/extension and abduction/adduction EMG -> (C1, C2) -> T; check it "
    "suits the armband with `teleop variance-check`",
    input="emg",
    targets="labels",
    training_scenario="wrist",
    demo_scenario="wrist_grasp",
    instructions=Instructions(
        open=(("wrist extension", "open"),),
        close=(("wrist flexion", "firm"),),
        release=(("wrist extension", "free"),),
    ),
)


def levels(
    envelope: np.ndarray, channels_used: np.ndarray, rest: np.ndarray, mvc: np.ndarray
) -> np.ndarray:
    """Normalised activation of each motion's electrode (n, 4) in [0, 1]."""
    env = np.asarray(envelope, float)[..., channels_used]
    rest_level = rest[channels_used]
    span = mvc[np.arange(len(MOTIONS)), channels_used] - rest_level
    return np.clip((env - rest_level) / np.maximum(span, 1e-9), 0.0, 1.0)


def axes_of(a: np.ndarray) -> np.ndarray:
    """Motion levels (..., 4) -> (C1, C2) (..., 2), each in [-1, 1]."""
    return np.stack([a[..., 0] - a[..., 1], a[..., 2] - a[..., 3]], axis=-1)


def psi_of(c: np.ndarray) -> np.ndarray:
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


class MatroneMethod(DecoderMethod):
    """Method 3. Fitted: ``channels_used_`` (electrode per motion, MOTIONS order), ``rest_``
    (C,) and ``mvc_`` (4, C) envelope levels, ``rate_hz_``, ``channels_``, ``summary_``."""

    card = CARD

    def __init__(
        self,
        channels=None,
        filter_window_s=_L.filter_window_s,
        filter_cutoff_hz=_L.filter_cutoff_hz,
        median_window_s=MEDIAN_WINDOW_S,
    ):
        self.channels = channels
        self.filter_window_s = filter_window_s
        self.filter_cutoff_hz = filter_cutoff_hz
        self.median_window_s = median_window_s

    def fit(
        self,
        X,
        y=None,
        *,
        labels=None,
        label_names=(),
        rate_hz=200.0,
        progress=None,
        signal="raw",
    ):
        """X raw EMG (n, C); labels per sample: "normal" (or "rest") while the wrist rests, and
        the MVC holds of flexion, extension, abduction and adduction; other labels are ignored.
        ``channels`` (flexion, extension, abduction, adduction electrodes) overrides the choice."""
        if labels is None:
            raise ValueError("the matrone method needs labelled wrist holds")
        t0 = time.perf_counter()
        params = LearnerParams.of(self.get_params())
        X, labels = np.asarray(X), np.asarray(labels)
        env = emg_features(X, rate_hz, params)
        names = np.asarray(list(label_names) + ["?"])[
            np.where(labels >= 0, labels, len(label_names))
        ]
        names = np.where(names == "normal", "rest", names)
        names[: warm_up_samples(rate_hz, params)] = "?"
        chosen, self.rest_, self.mvc_ = calibrate(env, names, self.channels)
        (progress or (lambda _: None))(
            "electrodes " + ", ".join(f"{m} {c}" for m, c in zip(MOTIONS, chosen, strict=True))
        )
        self.channels_used_ = chosen
        self.rate_hz_, self.channels_ = float(rate_hz), int(X.shape[1])
        self.signal_ = signal
        self.summary_ = training_summary(labels, tuple(label_names), len(X), rate_hz, t0)
        return self

    def levels(self, envelope: np.ndarray) -> np.ndarray:
        """Normalised activation of each motion's electrode (n, 4) in [0, 1]."""
        return levels(envelope, self.channels_used_, self.rest_, self.mvc_)

    def project(self, envelope: np.ndarray) -> np.ndarray:
        """Envelope (n, C) -> (C1, C2) (n, 2), each in [-1, 1]."""
        return axes_of(self.levels(envelope))

    def stepper(self, median_window_s: float | None = None, **_: Any) -> MatroneStepper:
        return MatroneStepper(self, median_window_s)

    def to_arrays(self):
        arrays = {"channels_used": self.channels_used_, "rest": self.rest_, "mvc": self.mvc_}
        header = {
            **self.stream_header(),
        }
        return arrays, header

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**estimator_params(cls, header))
        method.channels_used_ = arrays["channels_used"].astype(int)
        method.rest_, method.mvc_ = arrays["rest"], arrays["mvc"]
        method.read_stream_header(header)
        return method


class MatroneStepper(EnvelopeStepper):
    """Per frame: envelope -> (C1, C2) -> median over ``median_window_s`` -> psi; the gesture
    is the most active motion above ACTIVE_LEVEL, else "rest"."""

    def __init__(self, method: MatroneMethod, median_window_s: float | None) -> None:
        super().__init__(method, median_window_s)

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        assert self.median is not None
        a = self.method.levels(frame.envelope)[0]
        c = self.median(axes_of(a))
        best = int(np.argmax(a))
        gesture = MOTIONS[best] if a[best] > ACTIVE_LEVEL else "rest"
        return Decoded(psi_of(c), "normal", gesture)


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
