"""The streaming Method 1 decoder: envelope filter -> classifier + regressor -> median -> state
machine. Pure: it sees arrays, never the network."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from services.decoder.filters import RunningMedian
from services.decoder.hybrid import HybridModel
from services.decoder.state_machine import HybridStateMachine, StateMachineConfig


@dataclass(frozen=True)
class Decoded:
    psi: np.ndarray  # (3,) alpha, sigma, epsilon
    mode: str
    gesture: str


class OnlineHybridDecoder:
    """One call per EMG frame of k samples; ``median_window_s`` smooths the regressor."""

    def __init__(
        self,
        model: HybridModel,
        config: StateMachineConfig | None = None,
        median_window_s: float = 0.2,
    ) -> None:
        self.model = model
        self.filter = model.make_filter()
        if config is None:
            config = StateMachineConfig(settle_s=model.params.filter_window_s)
        self.machine = HybridStateMachine(config)
        self.median_window_s = median_window_s
        self._median: RunningMedian | None = None

    def step(self, samples: np.ndarray, stalled: bool) -> Decoded:
        """samples (k, channels) raw int8 EMG; ``stalled``: the robot's fingers are stalled."""
        samples = np.asarray(samples)
        if samples.ndim != 2 or samples.shape[1] != self.model.channels:
            raise ValueError(
                f"frame has shape {samples.shape}, the model expects (k, {self.model.channels})"
            )
        k = samples.shape[0]
        if self._median is None:
            frames_per_s = self.model.rate_hz / k
            self._median = RunningMedian(round(self.median_window_s * frames_per_s))
        features = self.filter(samples)[-1:]
        gesture = self.model.predict_gesture(features)[0]
        regression = self._median(self.model.predict_regression(features)[0])
        psi = self.machine.step(gesture, regression, stalled, k / self.model.rate_hz)
        return Decoded(psi, self.machine.mode, gesture)
