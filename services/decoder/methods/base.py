"""The contract every decoding method meets, and the one way its models are saved and loaded.

A method is one module holding a :class:`~common.method_card.MethodCard` (``card``: the name,
the stream it decodes, its training and how an operator uses it) and a scikit-learn estimator:
``__init__`` only stores parameters (``get_params`` / ``set_params`` / ``clone`` come from
BaseEstimator), ``fit(X, y, ...)`` learns from arrays and keeps what it learnt in ``*_``
attributes, ``predict(X)`` decodes a whole array offline into psi (n, 3) exactly as live, and
``score`` rates it, so cross-validation and grid searches work on a whole method. On top:

* ``card.targets``: what ``fit`` wants in ``y``: "subspace" (psi per sample, from the glove),
  "joints" (the glove angles per sample), "labels" (nothing but the per-sample labels) or
  "none" (the method learns nothing);
* ``stepper(**options)``: the streaming decoder, ``step(samples (k, C), stalled) -> Decoded``;
  it trusts its input: the decoder service checks each frame against :meth:`stream` first;
  a method whose stepper uses ``stalled`` (the robot's finger stalls) sets ``reads_stalls``;
* ``to_arrays()`` / ``from_arrays()``: the fitted state as plain arrays and a JSON header;
  :meth:`save` writes them without pickle. A method whose artifacts would run code on load sets
  ``needs_trust``: :meth:`load` then refuses its files unless the user passes --trust.

Methods are found by name through common/method_registry.py.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator

from common.method_card import MethodCard
from common.method_registry import method_class
from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.artifact import ArtifactError, load_artifact, save_artifact


@dataclass(frozen=True)
class Decoded:
    psi: np.ndarray  # (3,) alpha, sigma, epsilon
    mode: str
    gesture: str
    joints_rad: np.ndarray | None = None  # a robot posture, for methods that map to joints
    robot_hand: str | None = None  # the robot hand model of joints_rad


@dataclass(frozen=True)
class StreamSpec:
    """What a fitted method needs of the frames it decodes."""

    channels: int
    rate_hz: float | None  # None: any rate
    units: str | None = None  # of the EMG it was trained on (counts, V, ...); None: any
    signal: str | None = None  # "raw" or "amplitude" (an envelope already); None: any


def nrmse(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """RMSE / (max - min) of the target, per column."""
    span = np.ptp(true, axis=0)
    return np.sqrt(np.mean((pred - true) ** 2, axis=0)) / np.where(span > 0, span, 1.0)


class DecoderMethod(BaseEstimator):
    card: ClassVar[MethodCard]
    needs_trust: ClassVar[bool] = False
    name: ClassVar[str]
    input: ClassVar[str]
    targets: ClassVar[str]
    scored_axes: ClassVar[tuple[int, ...]] = (0, 1, 2)  # axes of psi that ``score`` compares
    reads_stalls: ClassVar[bool] = False  # whether the stepper uses the robot's stall flags

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        card = cls.__dict__.get("card")
        if isinstance(card, MethodCard):
            cls.name, cls.input, cls.targets = card.name, card.input, card.targets

    def fit(
        self,
        X: np.ndarray,
        y: np.ndarray | None = None,
        *,
        labels: np.ndarray | None = None,
        label_names: tuple[str, ...] = (),
        rate_hz: float = 200.0,
        progress: Callable[[str], None] | None = None,
        signal: str = "raw",
    ) -> DecoderMethod:
        """X input (n, C); y per ``targets``; labels per sample; progress: a printer; signal:
        what an EMG method's samples are ("raw" EMG or an "amplitude")."""
        raise NotImplementedError

    def stepper(self, **options: Any):
        raise NotImplementedError

    def stream(self) -> StreamSpec | None:
        """The channels and rate a fitted method decodes (from ``channels_``, ``rate_hz_``);
        None when it takes any stream."""
        channels = getattr(self, "channels_", None)
        if channels is None:
            return None
        rate = getattr(self, "rate_hz_", None)
        return StreamSpec(
            int(channels),
            None if rate is None else float(rate),
            getattr(self, "units_", None),
            getattr(self, "signal_", None),
        )

    def stream_header(self) -> dict[str, Any]:
        """The fitted stream (rate Hz, channels, units, signal kind, the context features' log
        floor in those units) and training summary, for a model's header."""
        header = {
            "rate_hz": self.rate_hz_,
            "channels": self.channels_,
            "units": getattr(self, "units_", None),
            "training": self.summary_,
        }
        if hasattr(self, "signal_"):
            header["signal"] = self.signal_
            header["amplitude_floor"] = float(getattr(self, "amplitude_floor_", 1.0))
        return header

    def read_stream_header(self, header: dict[str, Any]) -> None:
        """Set ``rate_hz_``, ``channels_``, ``units_`` (None in older files), ``signal_`` and
        ``amplitude_floor_`` (raw and 1 in older files) and ``summary_`` back from a model's
        header."""
        self.rate_hz_, self.channels_ = float(header["rate_hz"]), int(header["channels"])
        self.units_ = header.get("units")
        self.signal_ = str(header.get("signal", "raw"))
        self.amplitude_floor_ = float(header.get("amplitude_floor", 1.0))
        if self.signal_ not in ("raw", "amplitude") or not self.amplitude_floor_ > 0:
            raise ValueError(
                f"the header's signal {self.signal_!r} or log floor {self.amplitude_floor_} "
                "is not one a model can have"
            )
        self.summary_ = header.get("training", {})

    def decode(self, X: np.ndarray, samples_per_frame: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """Decode X (n, C) offline, causally, frame by frame as live: psi (n, 3) and the
        gesture (or pose) named per sample (n,)."""
        step = self.stepper()
        psi = np.empty((len(X), 3))
        gesture = np.empty(len(X), dtype=object)
        for i in range(0, len(X), samples_per_frame):
            out = step.step(X[i : i + samples_per_frame], False)
            psi[i : i + samples_per_frame] = out.psi
            gesture[i : i + samples_per_frame] = out.gesture
        return psi, gesture

    def predict(self, X: np.ndarray, samples_per_frame: int = 2) -> np.ndarray:
        """Decode X (n, C) offline, causally, frame by frame: psi (n, 3)."""
        return self.decode(X, samples_per_frame)[0]

    def subspace_truth(self, y: np.ndarray) -> np.ndarray:
        """psi (n, 3) that targets ``y`` stand for (``score`` compares predictions with it)."""
        return np.asarray(y, float)

    def score(
        self,
        X: np.ndarray,
        y: np.ndarray | None = None,
        *,
        labels: np.ndarray | None = None,
        label_names: tuple[str, ...] = (),
    ) -> float:
        """Higher is better. With targets ``y``: 1 - the mean nRMSE of the decoded psi on
        ``scored_axes``; with ``labels`` instead: the fraction of labelled samples whose
        decoded gesture (or pose) is the label, over the labels the method names."""
        if y is not None:
            psi = self.predict(X)
            axes = list(self.scored_axes)
            return float(1.0 - nrmse(psi[:, axes], self.subspace_truth(y)[:, axes]).mean())
        if labels is None:
            raise ValueError(f"scoring method {self.name!r} needs targets y or labels")
        _, gesture = self.decode(X)
        names = np.asarray(list(label_names) + ["?"])
        truth = names[np.where(np.asarray(labels) >= 0, labels, len(label_names))]
        known = np.isin(truth, np.unique(gesture.astype(str)))
        if not known.any():
            raise ValueError("no labelled sample names a gesture this method reports")
        return float((gesture[known].astype(str) == truth[known]).mean())

    def to_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        raise NotImplementedError

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], header: dict[str, Any]) -> DecoderMethod:
        raise NotImplementedError

    def save(self, path: str | Path) -> Path:
        """Write the fitted method to ``path`` (.npz of plain arrays and a JSON header)."""
        arrays, header = self.to_arrays()
        cls = type(self)
        header = dict(
            header,
            estimator_params=_jsonable(self.get_params()),
            estimator=f"{cls.__module__}:{cls.__qualname__}",
            needs_trust=cls.needs_trust,
        )
        return save_artifact(path, cls.name, arrays, header)

    @classmethod
    def load(cls, path: str | Path, trust: bool = False) -> DecoderMethod:
        """A fitted method from a file :meth:`save` wrote; refuse files of other methods, and
        files of methods that need trust unless ``trust``."""
        if cls.needs_trust and not trust:
            raise ArtifactError(
                f"method {cls.name!r} loads its models by running code from the file; "
                "load only files you made or trust, and pass --trust"
            )
        header, arrays = load_artifact(path, cls.name)
        try:
            method = cls.from_arrays(arrays, header)
        except (KeyError, ValueError, TypeError, IndexError) as exc:
            raise ArtifactError(f"{path}: its header and arrays do not make a {cls.name} model "
                                f"({type(exc).__name__}: {exc})") from exc  # fmt: skip
        method.check_stream(path)
        return method

    def check_stream(self, path: str | Path) -> None:
        """Decode one frame of zeros of the stream the header claims (channels, rate): a
        header that claims another channel count than the arrays take is refused here, before
        any live frame. ArtifactError says so."""
        stream = self.stream()
        if stream is None:
            return
        if not 1 <= stream.channels <= 256 or not (stream.rate_hz is None or stream.rate_hz > 0):
            raise ArtifactError(f"{path}: its header claims {stream.channels} channels at "
                                f"{stream.rate_hz} Hz, which no stream has")  # fmt: skip
        try:
            frame = (2, stream.channels) if self.input == "emg" else stream.channels
            self.stepper().step(np.zeros(frame), False)
        except (ValueError, IndexError) as exc:
            raise ArtifactError(
                f"{path}: its header claims {stream.channels} channels, but its arrays do not "
                f"decode frames of {stream.channels} ({exc})"
            ) from exc


def fit_recording(
    method: DecoderMethod,
    rec: Recording,
    human: SubspaceMap | None = None,
    progress: Callable[[str], None] | None = None,
) -> DecoderMethod:
    """Fit ``method`` on a recording, with y per its ``targets``: the glove projected into T
    through ``human`` ("subspace"), the glove angles ("joints") or none ("labels", or a
    recording without glove); an EMG method also keeps the recording's units (``units_``) and
    learns from its signal kind (raw EMG or an amplitude)."""
    y = None
    if rec.has_glove and method.targets == "subspace":
        if human is None:
            raise ValueError(f"method {method.name!r} needs the human model to project the glove")
        y = human.to_subspace(rec.glove_at_emg())
    elif rec.has_glove and method.targets == "joints":
        y = rec.glove_at_emg()
    method.fit(
        rec.emg,
        y,
        labels=rec.labels,
        label_names=rec.label_names,
        rate_hz=rec.rate_hz,
        progress=progress,
        **({"signal": rec.signal} if method.input == "emg" else {}),
    )
    if method.input == "emg":
        method.units_ = rec.units
    return method


def update_recording(
    method: DecoderMethod, rec: Recording, progress: Callable[[str], None] | None = None
) -> DecoderMethod:
    """A copy of the fitted ``method`` updated for a new donning from a short recording of
    it (labelled classes, e.g. `teleop collect --recalibrate`); ValueError when the method
    cannot be updated or the recording is of another stream."""
    update = getattr(method, "update", None)
    if update is None:
        raise ValueError(
            f"method {method.name!r} cannot be updated from a short recording: train it again"
        )
    units = getattr(method, "units_", None)
    if units is not None and rec.units != units:
        raise ValueError(f"the new recording's EMG is in {rec.units}, the model's in {units}")
    new = update(
        rec.emg,
        labels=rec.labels,
        label_names=rec.label_names,
        rate_hz=rec.rate_hz,
        progress=progress,
        signal=rec.signal,
    )
    new.units_ = units
    return new


def load_method(path: str | Path, spec: str, trust: bool = False) -> DecoderMethod:
    """Load a model file for the method ``spec`` names (see :meth:`DecoderMethod.load`)."""
    return method_class(spec).load(path, trust)


ADDED_LATER = {"context_hold_s": ()}
"""Parameters added after model files were written, with the value that reproduces what such
a file was trained with (a file without peak holds keeps its features' width)."""


def estimator_params(cls: type[DecoderMethod], header: dict[str, Any]) -> dict[str, Any]:
    """The estimator parameters a model file's header stores that ``cls`` still takes; one
    added since the file was written takes its old behaviour (:data:`ADDED_LATER`)."""
    known = cls().get_params()
    stored = {**ADDED_LATER, **header.get("params", {}), **header.get("estimator_params", {})}
    return {k: tuple(v) if isinstance(v, list) else v for k, v in stored.items() if k in known}


def _jsonable(params: dict[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in params.items()}
