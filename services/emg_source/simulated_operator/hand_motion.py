"""Operator hand motion: a latent (spread, size, curl) in [0, 1]^3 turned into glove angles.

Each latent axis blends the operator's own calibration poses (from the human hand model):
spread between ``l_shape`` and ``spread``, size between ``fist`` (0) and ``l_shape`` (1), curl
between ``distal_extended`` (0) and ``curl`` (1), each only on the joints of that axis.
"""

from __future__ import annotations

import numpy as np

from common.hand_model import HandModel

LATENT_AXES = ("spread", "size", "curl")


def operator_poses(model: HandModel, operator: int) -> dict[str, np.ndarray]:
    """The five calibration poses as operator ``operator`` really makes them (rad).

    Operator 0 makes exactly the model's nominal poses; every other operator differs by a few
    degrees per joint and flexes more or less deeply, so calibrating them matters.
    """
    if not model.calibration_rad:
        raise ValueError(f"hand model {model.name} has no calibration poses")
    if operator == 0:
        return {k: v.copy() for k, v in model.calibration_rad.items()}
    rng = np.random.default_rng(20_000 + operator)
    depth = rng.uniform(0.8, 1.15)
    out = {}
    for name, q in model.calibration_rad.items():
        q = q * (depth if name in ("fist", "curl") else 1.0)
        out[name] = model.clip(q + np.radians(rng.normal(0.0, 6.0, size=q.shape)))
    return out


class PoseModel:
    """Latent (..., 3) in [0, 1] -> joint angles (..., N) rad, blending an operator's poses."""

    def __init__(self, model: HandModel, poses: dict[str, np.ndarray] | None = None) -> None:
        p = poses or model.calibration_rad
        if not p:
            raise ValueError(f"hand model {model.name} has no calibration poses")
        self.poses = p
        self.model = model
        lo = np.stack([p["l_shape"], p["fist"], p["distal_extended"]])
        hi = np.stack([p["spread"], p["l_shape"], p["curl"]])
        self.masks = (model.A != 0).T.astype(float)  # (3, N)
        self.lo = lo * self.masks
        self.hi = hi * self.masks
        self.base = p["distal_extended"] * (1.0 - self.masks.sum(axis=0).clip(0, 1))

    def angles(self, latent: np.ndarray) -> np.ndarray:
        lat = np.asarray(latent, float)[..., :, None]
        blended = (self.lo + lat * (self.hi - self.lo)).sum(axis=-2)
        return self.model.clip(self.base + blended)


class SmoothNoise:
    """Unit-variance Gaussian noise low-passed at ``cutoff_hz`` (stateful, chunk-invariant)."""

    def __init__(self, dims: int, cutoff_hz: float, fs_hz: float, rng: np.random.Generator):
        from scipy import signal  # here, not at import: it costs ~1.5 s that --help needs not

        self._lfilter = signal.lfilter
        self.b, self.a = signal.butter(2, cutoff_hz, fs=fs_hz)
        impulse = signal.lfilter(self.b, self.a, np.r_[1.0, np.zeros(int(20 * fs_hz / cutoff_hz))])
        self.gain = 1.0 / np.sqrt(np.sum(impulse**2))
        self.zi = np.zeros((max(len(self.a), len(self.b)) - 1, dims))
        self.rng = rng
        self.dims = dims
        warm = self.rng.standard_normal((int(5 * fs_hz / cutoff_hz), dims))
        _, self.zi = signal.lfilter(self.b, self.a, warm, axis=0, zi=self.zi)

    def draw(self, n: int) -> np.ndarray:
        white = self.rng.standard_normal((n, self.dims))
        out, self.zi = self._lfilter(self.b, self.a, white, axis=0, zi=self.zi)
        return out * self.gain
