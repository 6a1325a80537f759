"""Method 1, the paper's method: a random-forest gesture classifier (normal / spread /
contraction), RBF kernel ridge for sigma and epsilon, a 200 ms median filter and the spread /
closing state machine (services/decoder/state_machine.py).

Fitting: the classifier's features are ``features`` ("auto": TDPSD on raw EMG), the
regressor's ``regression_features`` (the log-amplitude context, learning.py); targets are the
glove angles projected into T; the classifier learns from all data, the regressor only from
normal motion. ``HybridMethod(**PAPER_SETTINGS)`` (``--paper``) is the paper's method exactly:
the low-passed envelope for both, rotations of the band, uncentred KRR. Without glove targets
the model is gesture-only: sigma and epsilon stay at ``gesture_only_psi`` outside the gestures.
"""

from __future__ import annotations

import time
from dataclasses import fields
from datetime import datetime, timezone
from typing import Any

import numpy as np

from common.method_card import Instructions, MethodCard
from services.decoder.donning import (
    channel_profile,
    estimate_rotation,
    gain_change,
    to_model_frame,
    unrotate,
)
from services.decoder.frame_models import FrameResult
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    amplitude_floor,
    emg_features,
    extractor,
    fit_classifier,
    fit_kernel_ridge,
    regression_mask,
    training_summary,
    warm_up_samples,
)
from services.decoder.methods.base import Decoded, DecoderMethod, estimator_params
from services.decoder.methods.envelope_stepper import MEDIAN_WINDOW_S, EnvelopeStepper
from services.decoder.packed_models import PackedForest, PackedKernelRidge
from services.decoder.recalibration import (
    SessionAnchor,
    anchor_rows,
    held_out_confidence,
    updated_forest,
)
from services.decoder.state_machine import HybridStateMachine, StateMachineConfig

_L = LearnerParams()
CARD = MethodCard(
    name="hybrid",
    title="Method 1 (hybrid)",
    summary="gesture classifier + kernel ridge for sigma, epsilon + the spread/closing state "
    "machine (the paper's method); listens to the robot's finger stalls",
    input="emg",
    targets="subspace",
    training_scenario="training",
    demo_scenario="grasp",
    instructions=Instructions(
        open=(("hand open", "open"),),
        close=(("spread", "spread"), ("contract", "moment"), ("relax", "firm")),
        release=(("contract", "moment"), ("relax", "free")),
    ),
)


class HybridMethod(DecoderMethod):
    """Method 1. Fitted: ``forest_``, ``krr_``, ``label_names_``, ``rate_hz_``, ``channels_``,
    ``summary_``, ``anchor_`` (what it keeps of its session, None in older files), ``updates_``
    (each recalibration since its training: what was found and done)."""

    card = CARD
    scored_axes = (1, 2)  # sigma, epsilon: the regressor's; alpha moves only by gestures
    reads_stalls = True  # closing stops on the robot's finger stalls

    def __init__(
        self,
        filter_window_s=_L.filter_window_s,
        filter_cutoff_hz=_L.filter_cutoff_hz,
        median_window_s=MEDIAN_WINDOW_S,
        features="auto",
        feature_window_s=_L.feature_window_s,
        regression_features=_L.regression_features,
        context_time_constants_s=_L.context_time_constants_s,
        context_hold_s=_L.context_hold_s,
        amplitude_window_s=_L.amplitude_window_s,
        log_floor_fraction=_L.log_floor_fraction,
        n_trees=_L.n_trees,
        min_samples_leaf=_L.min_samples_leaf,
        tree_max_samples=_L.tree_max_samples,
        rotation_augment=_L.rotation_augment,
        classifier_max_samples=_L.classifier_max_samples,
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
        gesture_only_psi=(0.6, 0.2),
    ):
        self.filter_window_s = filter_window_s
        self.filter_cutoff_hz = filter_cutoff_hz
        self.median_window_s = median_window_s
        self.features = features
        self.feature_window_s = feature_window_s
        self.regression_features = regression_features
        self.context_time_constants_s = context_time_constants_s
        self.context_hold_s = context_hold_s
        self.amplitude_window_s = amplitude_window_s
        self.log_floor_fraction = log_floor_fraction
        self.n_trees = n_trees
        self.min_samples_leaf = min_samples_leaf
        self.tree_max_samples = tree_max_samples
        self.rotation_augment = rotation_augment
        self.classifier_max_samples = classifier_max_samples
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
        self.gesture_only_psi = gesture_only_psi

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
        """X EMG (n, C) of a ``signal`` stream (raw or amplitude); y psi targets (n, 3), or
        None for a gesture-only model (no glove); labels (n,) index ``label_names``, which
        must hold "normal"."""
        progress = progress or (lambda _: None)
        label_names = tuple(label_names)
        if labels is None:
            raise ValueError("the hybrid method needs gesture labels")
        if "normal" not in label_names:
            raise ValueError(f"recording labels {label_names} have no 'normal' class")
        t0 = time.perf_counter()
        params = LearnerParams.of(self.get_params())
        X, labels = np.asarray(X), np.asarray(labels)
        floor = amplitude_floor(X, rate_hz, params, signal)
        x = emg_features(X, rate_hz, params, params.features, signal, floor)
        labelled = labels >= 0
        labelled[: warm_up_samples(rate_hz, params, None, signal)] = False
        classes = np.unique(labels[labelled])
        if len(classes) < 2:
            found = ", ".join(label_names[c] for c in classes) or "no labelled samples"
            raise ValueError(f"the hybrid classifier needs at least two classes; found {found}")
        progress(f"random forest on {labelled.sum()} samples, {len(classes)} classes")
        self.forest_ = fit_classifier(x[labelled], labels[labelled], params, X.shape[1], progress)
        keep_x, keep_y = anchor_rows(x[labelled], labels[labelled])
        self.anchor_ = SessionAnchor(
            keep_x,
            keep_y,
            channel_profile(X[labelled], labels[labelled], len(label_names), signal),
            held_out_confidence(
                x[labelled], labels[labelled], params, X.shape[1], rate_hz, progress
            ),
        )
        summary = training_summary(labels, label_names, len(X), rate_hz, t0)
        if y is None:
            psi = self.gesture_only_psi
            progress(f"no glove data: a gesture-only model, sigma, epsilon = {psi}")
            width = extractor(rate_hz, X.shape[1], params, params.regression_features, signal).width
            self.krr_ = PackedKernelRidge.constant(self.gesture_only_psi, width)
            chosen: dict[str, Any] = {"regression_samples": 0}
        else:
            mask = regression_mask(labels, label_names.index("normal"), rate_hz, params, signal)
            if mask.sum() < 50:
                raise ValueError("the recording has too little normal motion to fit the regressor")
            xr = emg_features(X, rate_hz, params, params.regression_features, signal, floor)
            self.krr_, chosen = fit_kernel_ridge(
                xr, np.asarray(y, float)[:, 1:], mask, params, progress, rate_hz
            )
        self.label_names_ = label_names
        self.updates_: list[dict[str, Any]] = []
        self.rate_hz_, self.channels_ = float(rate_hz), int(X.shape[1])
        self.signal_, self.amplitude_floor_ = signal, floor
        self.summary_ = {
            **summary,
            **chosen,
            "gesture_only": y is None,
            "fit_time_s": round(time.perf_counter() - t0, 3),
        }
        return self

    def update(
        self,
        X,
        *,
        labels,
        label_names=(),
        rate_hz=200.0,
        progress=None,
        signal="raw",
    ) -> HybridMethod:
        """A copy of this model for a new donning, from a short recording of it: X EMG (n, C),
        labels (n,) of ``label_names`` (the prompted classes, some of the model's). The band's
        rotation and each electrode's change of gain are found and undone, the classifier grown
        again on its session's kept rows and the new ones (recalibration.py); the regressor is
        kept."""
        progress = progress or (lambda _: None)
        if self.anchor_ is None:
            raise ValueError(
                "this model keeps no rows of its training session (written before updates "
                "existed): train it again once, then it can be updated"
            )
        if (float(rate_hz), int(np.shape(X)[1]), signal) != (
            self.rate_hz_,
            self.channels_,
            self.signal_,
        ):
            raise ValueError(
                f"the new recording is {np.shape(X)[1]} channels of {signal} EMG at {rate_hz} "
                f"Hz, the model {self.channels_} of {self.signal_} at {self.rate_hz_} Hz"
            )
        mapping = {i: self.label_names_.index(n) for i, n in enumerate(label_names) if n in
                   self.label_names_}  # fmt: skip
        unknown = sorted(set(label_names) - set(self.label_names_))
        if unknown:
            raise ValueError(
                f"the new recording's classes {unknown} are not the model's "
                f"({', '.join(self.label_names_)})"
            )
        t0 = time.perf_counter()
        params = LearnerParams.of(self.get_params())
        X = np.asarray(X, float)
        y = np.array([mapping.get(int(v), -1) for v in np.asarray(labels)])
        labelled = y >= 0
        labelled[: warm_up_samples(rate_hz, params, None, signal)] = False
        if len(np.unique(y[labelled])) < 2:
            raise ValueError("the new recording needs at least two of the model's classes")
        profile = channel_profile(X[labelled], y[labelled], len(self.label_names_), signal)
        rotation = estimate_rotation(self.anchor_.profile, profile)
        progress(rotation.describe())
        back = unrotate(X, rotation.electrodes)
        log_gain = gain_change(
            self.anchor_.profile,
            channel_profile(back[labelled], y[labelled], len(self.label_names_), signal),
        )
        progress(f"electrode gains changed x{', x'.join(f'{g:.2f}' for g in np.exp(log_gain))}")
        turned = to_model_frame(X, rotation.electrodes, log_gain)
        x = emg_features(turned, rate_hz, params, params.features, signal, self.amplitude_floor_)
        new = HybridMethod(**self.get_params())
        new.forest_, done = updated_forest(
            self.anchor_, x[labelled], y[labelled], params, self.channels_, progress
        )
        new.krr_, new.label_names_ = self.krr_, self.label_names_
        new.rate_hz_, new.channels_ = self.rate_hz_, self.channels_
        new.signal_, new.amplitude_floor_ = self.signal_, self.amplitude_floor_
        new.anchor_ = SessionAnchor(
            self.anchor_.x, self.anchor_.y, self.anchor_.profile, self.anchor_.confidence,
            rotation.electrodes, log_gain,
        )  # fmt: skip
        new.summary_ = dict(self.summary_)
        new.updates_ = [
            *self.updates_,
            {
                "rotation_electrodes": rotation.electrodes,
                "rotation_clarity": round(rotation.clarity, 3),
                "electrode_gains": np.exp(log_gain).round(3).tolist(),
                "seconds": round(len(X) / rate_hz, 3),
                "classes": sorted({self.label_names_[k] for k in np.unique(y[labelled])}),
                **done,
                "fit_time_s": round(time.perf_counter() - t0, 3),
                "at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            },
        ]
        return new

    def calibrated_at(self) -> datetime | None:
        """When the model last met its band: its newest update, else its training (None in
        files that do not say)."""
        at = (self.updates_[-1] if self.updates_ else self.summary_).get(
            "at" if self.updates_ else "trained_at"
        )
        return datetime.fromisoformat(at) if isinstance(at, str) else None

    def stepper(
        self, median_window_s: float | None = None, adapt: bool = False, **options: Any
    ) -> HybridStepper:
        """``options``: StateMachineConfig fields (spread_rate_per_s, close_rate_per_s,
        min_gesture_s, ...); the envelope's settling time is the filter window. ``adapt``:
        the opt-in online gain adaptation (online_adaptation.py)."""
        known = {f.name for f in fields(StateMachineConfig)}
        given = {k: v for k, v in options.items() if k in known}
        config = StateMachineConfig(**{"settle_s": self.filter_window_s, **given})
        return HybridStepper(self, config, median_window_s, adapt)

    def to_arrays(self):
        header = {
            "label_names": list(self.label_names_),
            **self.stream_header(),
        }
        header["updates"] = self.updates_
        anchor = {} if self.anchor_ is None else self.anchor_.arrays()
        return {**self.forest_.arrays(), **self.krr_.arrays(), **anchor}, header

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**estimator_params(cls, header))
        method.forest_ = PackedForest(arrays)
        method.krr_ = PackedKernelRidge(arrays)
        method.label_names_ = tuple(header["label_names"])
        method.anchor_ = SessionAnchor.from_arrays(arrays)
        method.updates_ = list(header.get("updates", []))
        method.read_stream_header(header)
        return method


class HybridStepper(EnvelopeStepper):
    """One call per EMG frame: envelope -> gesture + (sigma, epsilon) -> median -> state
    machine -> psi."""

    def __init__(
        self,
        method: HybridMethod,
        config: StateMachineConfig,
        median_window_s: float | None,
        adapt: bool = False,
    ) -> None:
        super().__init__(method, median_window_s, adapt)
        self.machine = HybridStateMachine(config)

    def decode(self, frame: FrameResult, k: int, stalled: bool) -> Decoded:
        assert self.median is not None and frame.proba is not None
        m = self.method
        gesture = m.label_names_[m.forest_.class_of(frame.proba)]
        regression = self.median(frame.regression)
        psi = self.machine.step(gesture, regression, stalled, k / self.rate_hz)
        return Decoded(psi, self.machine.mode, gesture)
