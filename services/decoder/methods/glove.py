"""Dataglove control (Meeker et al. 2018): glove angles -> psi through the (calibrated) human
model. It learns nothing: ``fit`` only builds the projection from its parameters."""

from __future__ import annotations

from typing import Any

import numpy as np

from common.calibration import human_map
from common.hand_model import HandModel, load_hand
from common.method_card import MethodCard
from services.decoder.methods.base import Decoded, DecoderMethod, StreamSpec, estimator_params
from services.decoder.methods.pca import NATURAL_HAND

CARD = MethodCard(
    name="glove",
    title="dataglove",
    summary="dataglove control: the glove's angles projected into T (no model to train)",
    input="glove",
    targets="none",
    demo_scenario="natural_grasp",
    instructions=NATURAL_HAND,
)


class GloveInput(DecoderMethod):
    """What every method reading the glove and learning nothing shares: the stream is the
    glove's layout (any rate), one reading a frame, and a model file holds only parameters.
    Subclasses give :meth:`glove_model` (the fitted human model)."""

    def glove_model(self) -> HandModel:
        raise NotImplementedError

    @property
    def layout(self) -> str:
        """The glove layout (human model name) this method reads."""
        return self.glove_model().name

    def stream(self) -> StreamSpec:
        return StreamSpec(channels=self.glove_model().dof, rate_hz=None)

    def predict(self, X, samples_per_frame=1):
        return super().predict(X, samples_per_frame)

    def to_arrays(self):
        return {}, {}

    @classmethod
    def from_arrays(cls, arrays, header):
        return cls(**estimator_params(cls, header)).fit()


class GloveMethod(GloveInput):
    """Dataglove control. Fitted: ``human_map_`` (the human model's SubspaceMap)."""

    card = CARD

    def __init__(self, human="human_cyberglove22", calibration=None):
        self.human = human
        self.calibration = calibration

    def fit(self, X=None, y=None, **_: Any) -> GloveMethod:
        hm = human_map(load_hand(self.human), self.calibration)
        if hm.model.kind != "human":
            raise ValueError(f"{hm.model.name} is not a human hand model")
        self.human_map_ = hm
        return self

    def glove_model(self) -> HandModel:
        return self.human_map_.model

    def stepper(self, **_: Any) -> GloveStepper:
        if not hasattr(self, "human_map_"):
            self.fit()
        return GloveStepper(self)


class GloveStepper:
    """One glove reading (J,) or (1, J) rad per step -> psi."""

    def __init__(self, method: GloveMethod) -> None:
        self.method = method

    def step(self, angles: np.ndarray, stalled: bool = False) -> Decoded:
        return Decoded(self.method.human_map_.to_subspace(np.reshape(angles, -1)), "normal", "none")
