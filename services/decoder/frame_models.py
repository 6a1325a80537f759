"""A live EMG frame's envelope and a method's packed models on its newest sample, in one
compiled call (``compiled.frame_step``).

Why one call: on a machine where other processes run between two frames 10 ms apart, every
separate numpy or numba call of a frame pays for its code and data coming back into the
caches (~30 us each on the 2-core test machine against ~1-2 us back to back,
``bench/decoder_frame_cost.py``), far more than the arithmetic. Frames longer than the
filter's small-chunk limit, and windowed features, take the separate calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from services.decoder.compiled import frame_step
from services.decoder.features import EnvelopeFeatures
from services.decoder.filters import SMALL_CHUNK
from services.decoder.packed_models import PackedForest, PackedKernelRidge


@dataclass
class FrameResult:
    """envelope: the newest feature sample (1, F); proba: the forest's class probabilities
    (classes,), None without a forest; regression: the kernel ridge's outputs (targets,),
    None without one."""

    envelope: np.ndarray
    proba: np.ndarray | None
    regression: np.ndarray | None


class FrameModels:
    """``extractor`` (the method's stateful features) then ``forest`` and ``krr`` on the
    newest feature sample of each frame; ``regression_extractor``, when given, computes the
    regressor's own features. ValueError if a model takes another feature count than its
    extractor gives (a model file whose header lies about its channels)."""

    def __init__(
        self,
        extractor,
        forest: PackedForest | None,
        krr: PackedKernelRidge | None,
        regression_extractor=None,
    ) -> None:
        width = extractor.width
        regression_width = (regression_extractor or extractor).width
        if forest is not None and forest.features != width:
            raise ValueError(f"the forest takes {forest.features} features, not {width}")
        if krr is not None and krr.support.shape[1] != regression_width:
            raise ValueError(
                f"the regressor takes {krr.support.shape[1]} features, not {regression_width}"
            )
        self.extractor, self.forest, self.krr = extractor, forest, krr
        self.regression_extractor = regression_extractor
        self.fused = isinstance(extractor, EnvelopeFeatures) and regression_extractor is None
        classes = 0 if forest is None else forest.value.shape[2]
        targets = 0 if krr is None else krr.intercept.shape[0]
        self._proba = np.zeros((1, classes))
        self._regression = np.zeros((1, targets))
        if forest is not None:
            self._walk = forest.walk_arrays()
        else:
            nodes = np.zeros((0, 1, 4), np.int32)
            self._walk = (np.ones(1), nodes, nodes.view(np.float32), np.zeros((0, 1, 0)))
        if krr is not None:
            self._kernel = krr.kernel_arrays()
        else:
            self._kernel = (np.zeros(1), np.ones(1), np.zeros((1, 0)), np.zeros(0), 1.0,
                            np.zeros((0, 0)), np.zeros(0))  # fmt: skip

    def __call__(self, samples: np.ndarray) -> FrameResult:
        """samples (k, C) raw EMG, checked by the caller -> :class:`FrameResult`."""
        if not self.fused or len(samples) > SMALL_CHUNK:
            envelope = self.extractor.newest(samples)
            regression_x = envelope
            if self.regression_extractor is not None:
                regression_x = self.regression_extractor.newest(samples)
            return FrameResult(
                envelope,
                None if self.forest is None else self.forest.predict_proba(envelope)[0],
                None if self.krr is None else self.krr.predict(regression_x)[0],
            )
        f = self.extractor.filter
        if samples.ndim != 2 or samples.shape[1] != f.channels:
            raise ValueError(f"expected (k, {f.channels}) samples, got {samples.shape}")
        envelope = np.empty(samples.shape)
        frame_step(np.asarray(samples, float), f.history, f.b_rev, envelope, *self._walk,
                   self._proba, *self._kernel, self._regression)  # fmt: skip
        return FrameResult(
            envelope[-1:],
            None if self.forest is None else self._proba[0].copy(),
            None if self.krr is None else self._regression[0].copy(),
        )
