"""A user's own decoding method, registered by import path: it always outputs the mean psi of
its training data, and stores it with pickle (so its files need --trust). One module: its card,
its estimator, its streaming step."""

import pickle

import numpy as np

from common.method_card import MethodCard
from services.decoder.methods.base import Decoded, DecoderMethod

CARD = MethodCard(
    name="constant",
    title="constant psi",
    summary="the mean psi of the training data, whatever the EMG",
    input="emg",
    targets="subspace",
)


class _Constant:
    def __init__(self, psi):
        self.psi = psi

    def step(self, samples, stalled=False):
        return Decoded(self.psi, "normal", "none")


class ConstantMethod(DecoderMethod):
    card = CARD
    needs_trust = True

    def __init__(self, scale=1.0):
        self.scale = scale

    def fit(self, X, y=None, **_):
        self.psi_ = np.asarray(y, float).mean(axis=0) * self.scale
        return self

    def stepper(self, **_):
        return _Constant(self.psi_)

    def to_arrays(self):
        return {"blob": np.frombuffer(pickle.dumps(self.psi_), np.uint8)}, {}

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**header["estimator_params"])
        method.psi_ = pickle.loads(arrays["blob"].tobytes())
        return method
