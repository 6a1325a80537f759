"""What the streaming EMG decoders share: turn each frame into features (the envelope unless
the method names other features), evaluate the method's packed forest and kernel ridge on the
newest one (one compiled call with the envelope: frame_models.py) and size their running
medians in frames once the frame length is known. Frames are checked against the method's
stream at the decoder service's boundary; a stepper trusts its input."""

from __future__ import annotations

import numpy as np

from services.decoder.donning import unrotate
from services.decoder.filters import RunningMedian
from services.decoder.frame_models import FrameModels, FrameResult
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import extractor, resolved_spec
from services.decoder.methods.base import Decoded
from services.decoder.online_adaptation import LevelTracker, OnlineGain, session_level
from services.decoder.staleness import StalenessMonitor

MEDIAN_WINDOW_S = 0.2  # the paper's median filter over the regressor's output
LEVEL_EVERY_FRAMES = 10  # frames per look of the input level watch (shown, not decoded with)


class EnvelopeStepper:
    """``step(samples (k, C), stalled)`` -> :meth:`decode` of the frame's newest feature
    sample (1, F), computed as the fitted ``method``'s were (its ``rate_hz_``, ``channels_``,
    ``signal_``, ``amplitude_floor_`` and learner settings: ``features``,
    ``regression_features``, the filter and windows), with the outputs of the method's
    ``forest_`` and ``krr_`` (packed models, the regressor on its own features) when it has
    them. A model that keeps its session (``anchor_``) has the band's rotation and gains undone
    on every frame first (then, opt-in, each electrode's gain re-centred: ``online``), its
    forest's confidence watched (``staleness``, staleness.py) and each electrode's live level
    tracked against the session's (``levels``)."""

    def __init__(self, method, median_window_s: float | None = None, adapt: bool = False) -> None:
        """``median_window_s``: the running median's length (default: the method's own
        ``median_window_s``, else the paper's); ``adapt``: re-centre each electrode's gain
        online (online_adaptation.py; needs a model that keeps its session)."""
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
        anchor = getattr(method, "anchor_", None)
        self.rotation = 0 if anchor is None else anchor.rotation
        log_gain = np.zeros(self.channels) if anchor is None else anchor.gain
        self.gain_scale = np.exp(-log_gain) if np.any(log_gain) else None  # undoes the change
        self.staleness = None
        if anchor is not None and forest is not None:
            self.staleness = StalenessMonitor(anchor.confidence)
        self.levels: LevelTracker | None = None  # the live input against the session's
        if anchor is not None:
            self.levels = LevelTracker(session_level(anchor.profile), self.rate_hz, signal,
                                       every=1 if adapt else LEVEL_EVERY_FRAMES)  # fmt: skip
        self.online: OnlineGain | None = None
        if adapt:
            if self.levels is None:
                raise ValueError(
                    "online adaptation needs a model that keeps its training session (one "
                    "trained by this version of teleop train)"
                )
            self.online = OnlineGain(self.levels)

    def step(self, samples: np.ndarray, stalled: bool = False) -> Decoded:
        samples = np.asarray(samples)
        if self.median is None:
            self.frames_per_s = self.rate_hz / len(samples)
            self.median = RunningMedian(round(self.median_window_s * self.frames_per_s))
        samples = unrotate(samples, self.rotation)
        if self.gain_scale is not None:
            samples = samples * self.gain_scale
        if self.online is not None:
            samples = self.online.apply(samples)
        elif self.levels is not None:
            self.levels.update(samples)
        frame = self.models(samples)
        if self.staleness is not None and frame.proba is not None:
            self.staleness.add(float(frame.proba.max()), len(samples) / self.rate_hz)
        return self.decode(frame, len(samples), stalled)

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        """The decoded point from a frame of ``k`` samples: its newest feature sample and
        the models' outputs on it."""
        raise NotImplementedError
