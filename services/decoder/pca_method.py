"""Method 2 (paper, section V): regression into a PCA subspace of the glove angles.

PCA on the training glove angles keeps the components that explain ``variance`` (90 %) of
their variance; an RBF kernel ridge (the same cross-validated regressor as Method 1) maps the
EMG envelope to the PCA coordinates; live, the prediction is median-filtered, projected back
to the 22 human joint angles and into T through the human model, so it publishes psi like any
other decoder. The basis changes with the training data, so no classifier can be combined
with it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.decomposition import PCA

from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.artifact import load_artifact, save_artifact
from services.decoder.envelope_stepper import EnvelopeStepper
from services.decoder.hybrid import (
    HybridParams,
    envelope_features,
    fit_regressor,
    params_from_header,
    refit_regressor,
    regression_mask,
)
from services.decoder.online import Decoded
from services.decoder.packed_models import PackedKernelRidge

METHOD = "pca"


@dataclass
class PcaModel:
    mean_rad: np.ndarray  # (J,)
    components: np.ndarray  # (k, J)
    krr: PackedKernelRidge
    human_origin_rad: np.ndarray
    human_a: np.ndarray
    human_ranges_rad: np.ndarray
    rate_hz: float
    channels: int
    params: HybridParams
    summary: dict[str, Any] = field(default_factory=dict)

    def to_subspace(self, coords: np.ndarray) -> np.ndarray:
        """PCA coordinates (..., k) -> psi (..., 3) through the human model."""
        q = self.mean_rad + np.asarray(coords) @ self.components
        scale = np.divide(
            1.0, self.human_ranges_rad, out=np.zeros(3), where=self.human_ranges_rad > 0
        )
        return ((q - self.human_origin_rad) @ self.human_a) * scale

    def to_artifact(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        arrays = {
            "pca_mean": self.mean_rad,
            "pca_components": self.components,
            "human_origin": self.human_origin_rad,
            "human_a": self.human_a,
            "human_ranges": self.human_ranges_rad,
            **self.krr.arrays(),
        }
        header = {
            "params": asdict(self.params),
            "rate_hz": self.rate_hz,
            "channels": self.channels,
            "training": self.summary,
        }
        return arrays, header

    def save(self, path: str | Path) -> Path:
        arrays, header = self.to_artifact()
        return save_artifact(path, METHOD, arrays, header)

    @classmethod
    def load(cls, path: str | Path) -> PcaModel:
        header, arrays = load_artifact(path, METHOD)
        return cls.from_artifact(header, arrays)

    @classmethod
    def from_artifact(cls, header: dict[str, Any], a: dict[str, np.ndarray]) -> PcaModel:
        params = params_from_header(header)
        return cls(
            a["pca_mean"],
            a["pca_components"],
            PackedKernelRidge(a),
            a["human_origin"],
            a["human_a"],
            a["human_ranges"],
            float(header["rate_hz"]),
            int(header["channels"]),
            params,
            header.get("training", {}),
        )


def fit_pca(
    rec: Recording,
    human: SubspaceMap,
    params: HybridParams | None = None,
    variance: float = 0.9,
    progress: Callable[[str], None] = lambda _: None,
) -> PcaModel:
    """Fit Method 2 on the normal-motion samples of a recording with glove data."""
    params = params or HybridParams()
    t0 = time.perf_counter()
    x = envelope_features(rec, params)
    glove = rec.glove_at_emg()
    normal = rec.label_names.index("normal") if "normal" in rec.label_names else -1
    mask = regression_mask(rec, params, normal) if normal >= 0 else np.ones(len(x), bool)
    mask[: int(params.filter_window_s * rec.rate_hz)] = False
    pca = PCA(n_components=variance, svd_solver="full").fit(glove[mask])
    coords = pca.transform(glove)
    progress(
        f"PCA keeps {pca.n_components_} components ({pca.explained_variance_ratio_.sum():.1%})"
    )
    idx = np.flatnonzero(mask)
    idx = idx[np.linspace(0, len(idx) - 1, min(len(idx), params.krr_max_samples)).astype(int)]
    progress(f"kernel ridge to the PCA coordinates on {len(idx)} of {mask.sum()} samples")
    search = fit_regressor(x[idx], coords[idx], params)
    krr = refit_regressor(search, x[mask], coords[mask], params, progress)
    best = search.best_params_
    return PcaModel(
        mean_rad=pca.mean_,
        components=pca.components_,
        krr=krr,
        human_origin_rad=human.model.origin_rad,
        human_a=human.model.A,
        human_ranges_rad=human.ranges_rad,
        rate_hz=rec.rate_hz,
        channels=int(rec.emg.shape[1]),
        params=replace(params),
        summary={
            "samples": int(len(rec.emg)),
            "components": int(pca.n_components_),
            "explained_variance": float(pca.explained_variance_ratio_.sum()),
            "krr_alpha": best["kernelridge__alpha"],
            "krr_gamma": best["kernelridge__gamma"],
            "cv_rmse": float(-search.best_score_),
            "fit_time_s": time.perf_counter() - t0,
            "human_model": human.model.name,
            "recording_meta": rec.meta,
        },
    )


class OnlinePcaDecoder(EnvelopeStepper):
    """One call per EMG frame: envelope -> KRR -> median -> back-projection -> psi."""

    def __init__(self, model: PcaModel, median_window_s: float = 0.2) -> None:
        p = model.params
        super().__init__(
            model.rate_hz, model.channels, p.filter_window_s, p.filter_cutoff_hz, median_window_s
        )
        self.model = model

    def decode(self, envelope: np.ndarray) -> Decoded:
        assert self.median is not None
        coords = self.median(self.model.krr.predict(envelope)[0])
        return Decoded(self.model.to_subspace(coords), "normal", "none")
