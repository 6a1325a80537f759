"""The built-in decoding methods as scikit-learn-style estimators (see methods.py)."""

from __future__ import annotations

import time
from dataclasses import asdict, fields
from typing import Any

import numpy as np

from common.calibration import human_map
from common.hand_model import load_hand
from common.recording import Recording
from services.decoder.filters import EnvelopeFilter
from services.decoder.glove import GloveDecoder
from services.decoder.hybrid import HybridModel, HybridParams, fit_classifier, fit_hybrid_targets
from services.decoder.matrone import MOTIONS, MatroneModel, OnlineMatroneDecoder, calibrate
from services.decoder.methods import DecoderMethod
from services.decoder.online import Decoded, OnlineHybridDecoder
from services.decoder.packed_models import PackedForest
from services.decoder.pca_method import OnlinePcaDecoder, PcaModel, fit_pca
from services.decoder.pose_force import (
    POSES,
    OnlinePoseForceDecoder,
    PoseForceModel,
    mvc_bounds,
)
from services.decoder.state_machine import StateMachineConfig

_D = HybridParams()


def _session(X, labels, label_names, rate_hz, glove=None) -> Recording:
    n = len(X)
    stamps = np.rint(np.arange(n) * 1e9 / rate_hz).astype(np.int64)
    labels = np.zeros(n, np.int8) if labels is None else np.asarray(labels, np.int8)
    g = np.zeros((0, 0)) if glove is None else np.asarray(glove, float)
    return Recording(
        np.asarray(X),
        stamps,
        labels,
        g,
        stamps[: len(g)],
        rate_hz,
        tuple(label_names) or ("normal",),
        None,
    )


def _training_summary(X, labels, label_names, rate_hz, t0: float) -> dict[str, Any]:
    """What a model was trained on, for its file's header."""
    labels = np.asarray(labels)
    names = list(label_names)
    counts = {names[k]: int((labels == k).sum()) for k in np.unique(labels) if 0 <= k < len(names)}
    return {
        "samples": int(len(X)),
        "duration_s": round(len(X) / rate_hz, 3),
        "class_counts": counts,
        "fit_time_s": round(time.perf_counter() - t0, 3),
    }


def _stream_header(method: DecoderMethod, m: Any) -> dict[str, Any]:
    """The stream and filter settings of model ``m`` and the training summary, for a header."""
    return {
        "rate_hz": m.rate_hz,
        "channels": m.channels,
        "filter_window_s": m.filter_window_s,
        "filter_cutoff_hz": m.filter_cutoff_hz,
        "training": getattr(method, "summary_", {}),
    }


def _stream_args(header: dict[str, Any]) -> tuple[float, int, float, float]:
    """(rate_hz, channels, filter_window_s, filter_cutoff_hz) back from a header."""
    return (
        float(header["rate_hz"]),
        int(header["channels"]),
        float(header["filter_window_s"]),
        float(header["filter_cutoff_hz"]),
    )


class _EnvelopeRegressionParams(DecoderMethod):
    """Parameters shared by the EMG methods: those of HybridParams."""

    def _keep(self, init_args: dict[str, Any]) -> None:
        """Store every ``__init__`` argument under its own name (the scikit-learn contract)."""
        for name, value in init_args.items():
            if name != "self":
                setattr(self, name, value)

    def _params(self) -> HybridParams:
        p = self.get_params()
        return HybridParams(**{f.name: p[f.name] for f in fields(HybridParams) if f.name in p})


class HybridMethod(_EnvelopeRegressionParams):
    """Method 1: gesture classifier + kernel ridge for sigma, epsilon + state machine."""

    name = "hybrid"
    input = "emg"
    targets = "subspace"

    def __init__(
        self,
        filter_window_s=_D.filter_window_s,
        filter_cutoff_hz=_D.filter_cutoff_hz,
        n_trees=_D.n_trees,
        min_samples_leaf=_D.min_samples_leaf,
        rotation_augment=_D.rotation_augment,
        classifier_max_samples=_D.classifier_max_samples,
        krr_max_samples=_D.krr_max_samples,
        krr_solver=_D.krr_solver,
        nystroem_components=_D.nystroem_components,
        cv_folds=_D.cv_folds,
        krr_alphas=_D.krr_alphas,
        krr_gammas=_D.krr_gammas,
        seed=_D.seed,
        gesture_only_psi=_D.gesture_only_psi,
    ):
        self._keep(locals())

    def fit(self, X, y=None, *, labels=None, label_names=(), rate_hz=200.0, progress=None):
        """X raw EMG (n, C); y psi targets (n, 3), or None for a gesture-only model (no glove);
        labels index ``label_names`` per sample."""
        if labels is None:
            raise ValueError("the hybrid method needs gesture labels")
        rec = _session(X, labels, label_names, rate_hz)
        self.model_ = fit_hybrid_targets(rec, y, self._params(), progress or (lambda _: None))
        return self

    def stepper(
        self, spread_rate=0.5, close_rate=0.3, min_gesture=0.15, median_window=0.2, **_: Any
    ) -> OnlineHybridDecoder:
        config = StateMachineConfig(
            spread_rate_per_s=spread_rate,
            close_rate_per_s=close_rate,
            min_gesture_s=min_gesture,
            settle_s=self.filter_window_s,
        )
        return OnlineHybridDecoder(self.model_, config, median_window)

    def to_arrays(self):
        return self.model_.to_artifact()

    @classmethod
    def from_arrays(cls, arrays, header):
        model = HybridModel.from_artifact(header, arrays)
        method = cls(**{k: v for k, v in asdict(model.params).items() if k in cls().get_params()})
        method.model_ = model
        return method


class PcaMethod(_EnvelopeRegressionParams):
    """Method 2: kernel ridge into a PCA subspace of the glove, back-projected into T."""

    name = "pca"
    input = "emg"
    targets = "joints"

    def __init__(
        self,
        variance=0.9,
        human="human_cyberglove22",
        calibration=None,
        filter_window_s=_D.filter_window_s,
        filter_cutoff_hz=_D.filter_cutoff_hz,
        krr_max_samples=_D.krr_max_samples,
        krr_solver=_D.krr_solver,
        nystroem_components=_D.nystroem_components,
        cv_folds=_D.cv_folds,
        krr_alphas=_D.krr_alphas,
        krr_gammas=_D.krr_gammas,
        seed=_D.seed,
    ):
        self._keep(locals())

    def fit(self, X, y=None, *, labels=None, label_names=(), rate_hz=200.0, progress=None):
        """X raw EMG (n, C); y glove angles (n, J) rad of the ``human`` model."""
        if y is None:
            raise ValueError("the pca method needs glove angles (y)")
        rec = _session(X, labels, label_names, rate_hz, glove=y)
        hm = human_map(load_hand(self.human), self.calibration)
        self.model_ = fit_pca(rec, hm, self._params(), self.variance, progress or (lambda _: None))
        return self

    def stepper(self, median_window=0.2, **_: Any) -> OnlinePcaDecoder:
        return OnlinePcaDecoder(self.model_, median_window)

    def to_arrays(self):
        return self.model_.to_artifact()

    @classmethod
    def from_arrays(cls, arrays, header):
        model = PcaModel.from_artifact(header, arrays)
        known = cls().get_params()
        given = {**asdict(model.params), **header.get("estimator_params", {})}
        method = cls(**{k: v for k, v in given.items() if k in known})
        method.model_ = model
        return method


class _GloveStepper:
    def __init__(self, decoder: GloveDecoder) -> None:
        self.decoder = decoder

    def step(self, angles: np.ndarray, stalled: bool = False) -> Decoded:
        return Decoded(self.decoder.decode(np.asarray(angles).reshape(-1)), "normal", "none")


class GloveMethod(DecoderMethod):
    """Dataglove control: glove angles -> T through the (calibrated) human model."""

    name = "glove"
    input = "glove"
    targets = "none"

    def __init__(self, human="human_cyberglove22", calibration=None):
        self.human, self.calibration = human, calibration

    def fit(self, X=None, y=None, **_: Any):
        self.decoder_ = GloveDecoder(human_map(load_hand(self.human), self.calibration))
        return self

    def stepper(self, **_: Any) -> _GloveStepper:
        if not hasattr(self, "decoder_"):
            self.fit()
        return _GloveStepper(self.decoder_)

    def predict(self, X, samples_per_frame=1):
        return super().predict(X, samples_per_frame)

    def to_arrays(self):
        return {}, {}

    @classmethod
    def from_arrays(cls, arrays, header):
        return cls(**header.get("estimator_params", {})).fit()


class PoseForceMethod(_EnvelopeRegressionParams):
    """Method 4: pose classifier (power, precision, pinch) + per-pose MVC force -> theta."""

    name = "pose_force"
    input = "emg"
    targets = "labels"

    def __init__(
        self,
        filter_window_s=_D.filter_window_s,
        filter_cutoff_hz=_D.filter_cutoff_hz,
        n_trees=_D.n_trees,
        min_samples_leaf=_D.min_samples_leaf,
        rotation_augment=_D.rotation_augment,
        classifier_max_samples=_D.classifier_max_samples,
        seed=_D.seed,
    ):
        self._keep(locals())

    def fit(self, X, y=None, *, labels=None, label_names=(), rate_hz=200.0, progress=None):
        """X raw EMG (n, C); labels per sample naming the pose held (power, precision, pinch),
        relaxed and at maximum contraction; other labels are ignored."""
        missing = [p for p in POSES if p not in label_names]
        if labels is None or missing:
            raise ValueError(f"the pose_force method needs labelled holds of {', '.join(missing)}")
        t0 = time.perf_counter()
        params = self._params()
        X = np.asarray(X)
        env = EnvelopeFilter(rate_hz, X.shape[1], params.filter_window_s, params.filter_cutoff_hz)(
            X
        )
        names = np.asarray(label_names)[np.clip(labels, 0, None)]
        pose = np.array([POSES.index(n) if n in POSES else -1 for n in names])
        pose[np.asarray(labels) < 0] = -1
        pose[: int(params.filter_window_s * rate_hz)] = -1
        keep = pose >= 0
        (progress or (lambda _: None))(f"pose classifier on {keep.sum()} samples")
        low, high = mvc_bounds(env[keep], pose[keep], len(POSES))
        self.model_ = PoseForceModel(
            fit_classifier(env[keep], pose[keep], params),
            POSES,
            low,
            high,
            rate_hz,
            X.shape[1],
            params.filter_window_s,
            params.filter_cutoff_hz,
        )
        self.summary_ = _training_summary(X, labels, label_names, rate_hz, t0)
        return self

    def stepper(
        self, median_window=0.2, vote=0.3, switch_theta=0.3, **_: Any
    ) -> OnlinePoseForceDecoder:
        return OnlinePoseForceDecoder(self.model_, median_window, vote, switch_theta)

    def to_arrays(self):
        m = self.model_
        arrays = {**m.forest.arrays(), "mvc_low": m.mvc_low, "mvc_high": m.mvc_high}
        return arrays, {"poses": list(m.poses), **_stream_header(self, m)}

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**header.get("estimator_params", {}))
        method.model_ = PoseForceModel(
            PackedForest(arrays),
            tuple(header["poses"]),
            arrays["mvc_low"],
            arrays["mvc_high"],
            *_stream_args(header),
        )
        method.summary_ = header.get("training", {})
        return method


class MatroneMethod(_EnvelopeRegressionParams):
    """Method 3: agonist/antagonist wrist EMG -> (C1, C2) -> T (see matrone.py)."""

    name = "matrone"
    input = "emg"
    targets = "labels"

    def __init__(
        self,
        channels=None,
        filter_window_s=_D.filter_window_s,
        filter_cutoff_hz=_D.filter_cutoff_hz,
    ):
        self._keep(locals())

    def fit(self, X, y=None, *, labels=None, label_names=(), rate_hz=200.0, progress=None):
        """X raw EMG (n, C); labels per sample: "normal" (or "rest") while the wrist rests, and
        the MVC holds of flexion, extension, abduction and adduction; other labels are ignored.
        ``channels`` (flexion, extension, abduction, adduction electrodes) overrides the choice."""
        if labels is None:
            raise ValueError("the matrone method needs labelled wrist holds")
        t0 = time.perf_counter()
        X = np.asarray(X)
        env = EnvelopeFilter(rate_hz, X.shape[1], self.filter_window_s, self.filter_cutoff_hz)(X)
        names = np.asarray(list(label_names) + ["?"])[
            np.where(labels >= 0, labels, len(label_names))
        ]
        names = np.where(names == "normal", "rest", names)
        names[: int(self.filter_window_s * rate_hz)] = "?"
        chosen, rest, mvc = calibrate(env, names, self.channels)
        (progress or (lambda _: None))(
            "electrodes " + ", ".join(f"{m} {c}" for m, c in zip(MOTIONS, chosen, strict=True))
        )
        self.model_ = MatroneModel(
            chosen, rest, mvc, rate_hz, X.shape[1], self.filter_window_s, self.filter_cutoff_hz
        )
        self.summary_ = _training_summary(X, labels, label_names, rate_hz, t0)
        return self

    def stepper(self, median_window=0.2, **_: Any) -> OnlineMatroneDecoder:
        return OnlineMatroneDecoder(self.model_, median_window)

    def to_arrays(self):
        m = self.model_
        arrays = {"channels_used": m.channels_used, "rest": m.rest, "mvc": m.mvc}
        return arrays, _stream_header(self, m)

    @classmethod
    def from_arrays(cls, arrays, header):
        method = cls(**header.get("estimator_params", {}))
        method.model_ = MatroneModel(
            arrays["channels_used"].astype(int),
            arrays["rest"],
            arrays["mvc"],
            *_stream_args(header),
        )
        method.summary_ = header.get("training", {})
        return method
