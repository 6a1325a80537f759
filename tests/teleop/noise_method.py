"""A deliberately broken method for the study's tests: it reads the glove like dataglove
control and has the same card, but decodes every reading into a random point of T."""

import numpy as np

from common.method_card import MethodCard
from services.decoder.methods.base import Decoded, DecoderMethod, StreamSpec
from services.decoder.methods.pca import NATURAL_HAND

CARD = MethodCard(
    name="noise",
    title="noise",
    summary="a random psi for every glove reading, whatever the hand does",
    input="glove",
    targets="none",
    instructions=NATURAL_HAND,
)


class _Noise:
    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def step(self, angles, stalled=False):
        return Decoded(self.rng.uniform([0.0, -0.05, 0.0], [1.0, 0.95, 1.0]), "normal", "none")


class NoiseMethod(DecoderMethod):
    card = CARD
    layout = "human_cyberglove22"  # the glove it reads

    def __init__(self, seed=0):
        self.seed = seed

    def fit(self, X=None, y=None, **_):
        self.channels_ = 22
        return self

    def stream(self):
        return StreamSpec(channels=self.channels_, rate_hz=None)

    def stepper(self, **_):
        return _Noise(self.seed)

    def to_arrays(self):
        return {}, {}

    @classmethod
    def from_arrays(cls, arrays, header):
        return cls().fit()
