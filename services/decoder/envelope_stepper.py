"""What the streaming EMG decoders share: turn each frame into features (the envelope unless
the method names other features), evaluate the method's packed forest and kernel ridge on the
newest one (one compiled call with the envelope: frame_models.py) and size their running
medians in frames once the frame length is known. Frames are checked against the method's
stream at the decoder service's boundary; a stepper trusts its input."""

from __future__ import annotations

import numpy as np

from services.decoder.filters import RunningMedian
from services.decoder.frame_models import FrameModels, FrameResult
from services.decoder.learning import LearnerParams, extractor, resolved_spec
from services.decoder.methods.base import Decoded

MEDIAN_WINDOW_S = 0.2  # the paper's median filter over the regressor's output


class EnvelopeStepper:
    """``step(samples (k, C), stalled)`` -> :meth:`decode` of the frame's newest feature
    sample (1, F), computed as the fitted ``method``'s were (its ``rate_hz_``, ``channels_``,
    ``signal_``, ``amplitude_floor_`` and learner settings: ``features``,
    ``regression_features``, the filter and windows), with the outputs of the method's
    ``forest_`` and ``krr_`` (packed models, the regressor on its own features) when it has
    them."""

    def __init__(self, method, median_window_s: float | None = None) -> None:
        """``median_window_s``: the running median's length (default: the method's own
        ``median_window_s``, else the paper's)."""
        if median_window_s is None:
            median_window_s = getattr(method, "median_window_s", MEDIAN_WINDOW_S)
        self.method = method
        self.rate_hz, self.channels = method.rate_hz_, method.channels_
        params = LearnerParams.of(method.get_params())
        signal = getattr(method, "signal_", "raw")
        floor = getattr(method, "amplitude_floor_", 1.0)

        def features(spec: str):
            return extractor(self.rate_hz, self.channels, params, spec, signal, floor)

        forest, krr = getattr(method, "forest_", None), getattr(method, "krr_", None)
        main = params.features if forest is not None or krr is None else params.regression_features
        own = krr is not None and resolved_spec(params.regression_features, signal) != (
            resolved_spec(main, signal)
        )
        self.models = FrameModels(
            features(main), forest, krr, features(params.regression_features) if own else None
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
