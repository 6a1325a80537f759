"""Method 2 (paper, section V): regression into a PCA subspace of the glove angles.

PCA on the training glove angles keeps the components that explain ``variance`` (90 %) of
their variance; an RBF kernel ridge (the same cross-validated regressor as Method 1) maps the
EMG's ``regression_features`` (the log-amplitude context; "envelope" with ``--paper``) to the
PCA coordinates; live, the prediction is median-filtered, projected back
to the human joint angles and into T through the human model (common/subspace.py PcaBasis), so
it publishes psi like any other decoder. The basis changes with the training data, so no
classifier can be combined with it.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from sklearn.decomposition import PCA

from common.calibration import human_map
from common.hand_model import load_hand
from common.method_card import Instructions, MethodCard
from common.subspace import PcaBasis, SubspaceMap
from services.decoder.frame_models import FrameResult
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    amplitude_floor,
    emg_features,
    fit_kernel_ridge,
    regression_mask,
    training_summary,
    warm_up_samples,
)
from services.decoder.methods.base import Decoded, DecoderMethod, estimator_params
from services.decoder.methods.envelope_stepper import MEDIAN_WINDOW_S, EnvelopeStepper
from services.decoder.packed_models import PackedKernelRidge

_L = LearnerParams()
# the robot hand follows the operator's: open it, close it on the object, open it
NATURAL_HAND = Instructions(
    open=(("hand open", "open"),),
    close=(("hand close", "firm"),),
    release=(("hand open", "free"),),
)
CARD = MethodCard(
    name="pca",
    title="Method 2 (pca)",
    summary="kernel ridge from EMG into a PCA subspace of the glove angles, back-projected into T",
    input="emg",
    targets="joints",
    training_scenario="training",
    demo_scenario="natural_grasp",
    instructions=NATURAL_HAND,
)


class PcaMethod(DecoderMethod):
    """Method 2. Fitted: ``basis_`` (PcaBasis), ``krr_``, ``rate_hz_``, ``channels_``,
    ``summary_``."""

    card = CARD

    def __init__(
        self,
        variance=0.9,
        human="human_cyberglove22",
        calibration=None,
        filter_window_s=_L.filter_window_s,
        filter_cutoff_hz=_L.filter_cutoff_hz,
        median_window_s=MEDIAN_WINDOW_S,
        regression_features=_L.regression_features,
        feature_window_s=_L.feature_window_s,
        context_time_constants_s=_L.context_time_constants_s,
        context_hold_s=_L.context_hold_s,
        amplitude_window_s=_L.amplitude_window_s,
        log_floor_fraction=_L.log_floor_fraction,
        krr_max_samples=_L.krr_max_samples,
        krr_cv_samples=_L.krr_cv_samples,
        krr_center=_L.krr_center,
        krr_solver=_L.krr_solver,
        nystroem_components=_L.nystroem_components,
        cv_folds=_L.cv_folds,
        cv_block_s=_L.cv_block_s,
        krr_alphas=_L.krr_alphas,
        krr_gammas=_L.krr_gammas,
        seed=_L.seed,
    ):
        self.variance = variance
        self.human = human
        self.calibration = calibration
        self.filter_window_s = filter_window_s
        self.filter_cutoff_hz = filter_cutoff_hz
        self.median_window_s = median_window_s
        self.regression_features = regression_features
        self.feature_window_s = feature_window_s
        self.context_time_constants_s = context_time_constants_s
        self.context_hold_s = context_hold_s
        self.amplitude_window_s = amplitude_window_s
        self.log_floor_fraction = log_floor_fraction
        self.krr_max_samples = krr_max_samples
        self.krr_cv_samples = krr_cv_samples
        self.krr_center = krr_center
        self.krr_solver = krr_solver
        self.nystroem_components = nystroem_components
        self.cv_folds = cv_folds
        self.cv_block_s = cv_block_s
        self.krr_alphas = krr_alphas
        self.krr_gammas = krr_gammas
        self.seed = seed

    def _human(self) -> SubspaceMap:
        return human_map(load_hand(self.human), self.calibration)

    def fit(
        self,
        X,
        y=None,
        *,
        labels=None,
        label_names=(),
        rate_hz=200.0,
        progress=None,
        signal="raw",
    ):
        """X EMG (n, C) of a ``signal`` stream (raw or amplitude); y glove angles (n, J) rad of
        the ``human`` model; labels, when given, keep the regression to normal motion."""
        if y is None:
            raise ValueError("the pca method needs glove angles (y)")
        progress = progress or (lambda _: None)
        t0 = time.perf_counter()
        params = LearnerParams.of(self.get_params())
        human = self._human()
        X, glove = np.asarray(X), np.asarray(y, float)
        spec = params.regression_features
        floor = amplitude_floor(X, rate_hz, params, signal)
        x = emg_features(X, rate_hz, params, spec, signal, floor)
        label_names = tuple(label_names)
        if labels is not None and "normal" in label_names:
            mask = regression_mask(labels, label_names.index("normal"), rate_hz, params, signal)
        else:
            mask = np.ones(len(x), bool)
        mask[: warm_up_samples(rate_hz, params, spec, signal)] = False
        pca = PCA(n_components=self.variance, svd_solver="full").fit(glove[mask])
        progress(
            f"PCA keeps {pca.n_components_} components ({pca.explained_variance_ratio_.sum():.1%})"
        )
        self.krr_, chosen = fit_kernel_ridge(
            x, pca.transform(glove), mask, params, progress, rate_hz
        )
        self.basis_ = PcaBasis.of(pca.mean_, pca.components_, human)
        self.rate_hz_, self.channels_ = float(rate_hz), int(X.shape[1])
        self.signal_, self.amplitude_floor_ = signal, floor
        self.summary_ = {
            **training_summary(labels, label_names, len(X), rate_hz, t0),
            "components": int(pca.n_components_),
            "explained_variance": float(pca.explained_variance_ratio_.sum()),
            **chosen,
            "human_model": human.model.name,
        }
        return self

    def subspace_truth(self, y: np.ndarray) -> np.ndarray:
        return self._human().to_subspace(np.asarray(y, float))

    def stepper(self, median_window_s: float | None = None, **_: Any) -> PcaStepper:
        return PcaStepper(self, median_window_s)

    def to_arrays(self):
        b = self.basis_
        arrays = {
            "pca_mean": b.mean_rad,
            "pca_components": b.components,
            "human_origin": b.origin_rad,
            "human_a": b.a,
            "human_ranges": b.ranges_rad,
            **self.krr_.arrays(),
        }
        header = self.stream_header()
        return arrays, header

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**estimator_params(cls, header))
        method.basis_ = PcaBasis(
            arrays["pca_mean"],
            arrays["pca_components"],
            arrays["human_origin"],
            arrays["human_a"],
            arrays["human_ranges"],
        )
        method.krr_ = PackedKernelRidge(arrays)
        method.read_stream_header(header)
        return method


class PcaStepper(EnvelopeStepper):
    """One call per EMG frame: envelope -> KRR -> median -> back-projection -> psi."""

    def __init__(self, method: PcaMethod, median_window_s: float | None) -> None:
        super().__init__(method, median_window_s)

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        assert self.median is not None
        coords = self.median(frame.regression)
        return Decoded(self.method.basis_.to_subspace(coords), "normal", "none")
