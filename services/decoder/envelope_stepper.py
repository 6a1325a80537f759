"""What the streaming EMG decoders share: turn each frame into features (the envelope unless
the method names other features), evaluate the method's packed forest and kernel ridge on the
newest one (one compiled call with the envelope: frame_models.py) and size their running
medians in frames once the frame length is known. Frames are checked against the method's
stream at the decoder service's boundary; a stepper trusts its input."""

from __future__ import annotations

import numpy as np

from services.decoder.filters import RunningMedian
from services.decoder.frame_models import FrameModels, FrameResult
from services.decoder.learning import LearnerParams, extractor
from services.decoder.methods.base import Decoded

MEDIAN_WINDOW_S = 0.2  # the paper's median filter over the regressor's output


class EnvelopeStepper:
    """``step(samples (k, C), stalled)`` -> :meth:`decode` of the frame's newest feature
    sample (1, F), computed as the fitted ``method``'s were (its ``rate_hz_``, ``channels_``
    and learner settings: ``features``, ``filter_window_s``, ``filter_cutoff_hz``,
    ``feature_window_s``), with the outputs of the method's ``forest_`` and ``krr_`` (packed
    models) on it when it has them."""

    def __init__(self, method, median_window_s: float | None = None) -> None:
        """``median_window_s``: the running median's length (default: the method's own
        ``median_window_s``, else the paper's)."""
        if median_window_s is None:
            median_window_s = getattr(method, "median_window_s", MEDIAN_WINDOW_S)
        self.method = method
        self.rate_hz, self.channels = method.rate_hz_, method.channels_
        self.models = FrameModels(
            extractor(self.rate_hz, self.channels, LearnerParams.of(method.get_params())),
            getattr(method, "forest_", None),
            getattr(method, "krr_", None),
        )
        self.median_window_s = median_window_s
        self.median: RunningMedian | None = None
        self.frames_per_s = 0.0

    def step(self, samples: np.ndarray, stalled: bool = False) -> Decoded:
        samples = np.asarray(samples)
        if self.median is None:
            self.frames_per_s = self.rate_hz / len(samples)
            self.median = RunningMedian(round(self.median_window_s * self.frames_per_s))
        return self.decode(self.models(samples), len(samples), stalled)

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        """The decoded point from a frame of ``k`` samples: its newest feature sample and
        the models' outputs on it."""
        raise NotImplementedError
