"""One interface for every decoding method, and how the decoder finds one by name.

A method is a scikit-learn estimator: ``__init__`` only stores its parameters (``get_params``
and ``set_params`` come from BaseEstimator), ``fit(X, y, ...)`` learns from arrays and
``predict(X)`` decodes a whole array offline into psi (n, 3). On top of that it declares

* ``name``, and ``input``: the stream the decoder service feeds it, "emg" or "glove";
* ``targets``: what ``fit`` wants in ``y`` — "subspace" (psi per sample, from the glove),
  "joints" (the glove angles per sample), "labels" (nothing but the per-sample labels) or
  "none" (the method learns nothing);
* ``stepper(**options)``: a streaming decoder, ``step(samples (k, C), stalled) -> Decoded``;
* ``to_arrays()`` / ``from_arrays()``: the fitted state as plain arrays and a JSON header, saved
  by :func:`save_method` without pickle. A method whose artifacts would run code on load sets
  ``needs_trust``: :func:`load_method` then refuses its files unless the user passes --trust.

A method is found by a built-in name, by an entry point in the ``teleop.decoders`` group of an
installed package, or by an import path ``package.module:Class``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator

from services.decoder.artifact import ArtifactError, load_artifact, save_artifact

ENTRY_POINT_GROUP = "teleop.decoders"
BUILTIN = {
    "hybrid": "services.decoder.builtin_methods:HybridMethod",
    "pca": "services.decoder.builtin_methods:PcaMethod",
    "matrone": "services.decoder.builtin_methods:MatroneMethod",
    "glove": "services.decoder.builtin_methods:GloveMethod",
    "pose_force": "services.decoder.builtin_methods:PoseForceMethod",
}


class DecoderMethod(BaseEstimator):
    name: ClassVar[str] = ""
    input: ClassVar[str] = "emg"
    targets: ClassVar[str] = "subspace"
    needs_trust: ClassVar[bool] = False

    def fit(
        self,
        X: np.ndarray,
        y: np.ndarray | None = None,
        *,
        labels: np.ndarray | None = None,
        label_names: tuple[str, ...] = (),
        rate_hz: float = 200.0,
        progress: Callable[[str], None] | None = None,
    ) -> DecoderMethod:
        """X raw input (n, C); y per ``targets``; labels per sample; progress: a printer."""
        raise NotImplementedError

    def stepper(self, **options: Any):
        raise NotImplementedError

    def predict(self, X: np.ndarray, samples_per_frame: int = 2) -> np.ndarray:
        """Decode X (n, C) offline, causally, frame by frame: psi (n, 3)."""
        step = self.stepper()
        out = np.empty((len(X), 3))
        for i in range(0, len(X), samples_per_frame):
            out[i : i + samples_per_frame] = step.step(X[i : i + samples_per_frame], False).psi
        return out

    def to_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        raise NotImplementedError

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], header: dict[str, Any]) -> DecoderMethod:
        raise NotImplementedError


def method_class(spec: str) -> type[DecoderMethod]:
    """A method by built-in name, entry point name, or ``package.module:Class``."""
    target = BUILTIN.get(spec)
    if target is None:
        found = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == spec]
        if found:
            cls = found[0].load()
            return _checked(cls, spec)
        if ":" not in spec:
            names = sorted(set(BUILTIN) | {ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)})
            raise ValueError(
                f"unknown method {spec!r}: use one of {', '.join(names)} or package.module:Class"
            )
        target = spec
    module, _, attr = target.partition(":")
    try:
        cls = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot import method {target!r}: {exc}") from exc
    return _checked(cls, spec)


def _checked(cls: Any, spec: str) -> type[DecoderMethod]:
    if not (isinstance(cls, type) and issubclass(cls, DecoderMethod)):
        raise ValueError(f"{spec!r} is not a DecoderMethod subclass")
    return cls


def save_method(method: DecoderMethod, path: str | Path) -> Path:
    arrays, header = method.to_arrays()
    cls = type(method)
    header = dict(
        header,
        estimator_params=_jsonable(method.get_params()),
        estimator=f"{cls.__module__}:{cls.__qualname__}",
        needs_trust=cls.needs_trust,
    )
    return save_artifact(path, cls.name, arrays, header)


def load_method(path: str | Path, spec: str, trust: bool = False) -> DecoderMethod:
    """Load a model file for method ``spec``; refuse files of other methods, and files of
    methods that need trust unless ``trust``."""
    cls = method_class(spec)
    if cls.needs_trust and not trust:
        raise ArtifactError(
            f"method {cls.name!r} loads its models by running code from the file; "
            "load only files you made or trust, and pass --trust"
        )
    header, arrays = load_artifact(path, cls.name)
    return cls.from_arrays(arrays, header)


def _jsonable(params: dict[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in params.items()}
