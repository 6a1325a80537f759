"""The project's session recording file (``.npz``, no pickled objects).

Arrays:

* ``emg`` (N, C) int8 and ``emg_stamp_ns`` (N,) int64: every EMG sample with its source stamp.
* ``labels`` (N,) int8: gesture label per EMG sample (index into ``label_names``; -1 unknown).
* ``glove_rad`` (M, J) float32 and ``glove_stamp_ns`` (M,) int64: glove angles, radians, in the
  order of the ``glove_layout`` hand model (M may be 0).
* ``meta``: a JSON string with ``format`` ("teleop-recording"), ``version``, ``rate_hz``,
  ``channels``, ``label_names``, ``glove_layout``, ``source`` and free-form provenance.

Written by the synthetic training protocol and read by ``teleop train``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from common.npz_files import read_npz

FORMAT = "teleop-recording"
VERSION = 1


class RecordingError(ValueError):
    """A recording file that cannot be read; the message says why."""


@dataclass
class Recording:
    emg: np.ndarray
    emg_stamp_ns: np.ndarray
    labels: np.ndarray
    glove_rad: np.ndarray
    glove_stamp_ns: np.ndarray
    rate_hz: float
    label_names: tuple[str, ...]
    glove_layout: str | None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return len(self.emg) / self.rate_hz

    def glove_at_emg(self) -> np.ndarray:
        """Glove angles (N, J) linearly interpolated at the EMG sample stamps."""
        if len(self.glove_rad) < 2:
            raise RecordingError("the recording has no glove data")
        t = (self.emg_stamp_ns - self.glove_stamp_ns[0]) / 1e9
        tg = (self.glove_stamp_ns - self.glove_stamp_ns[0]) / 1e9
        return np.stack([np.interp(t, tg, g) for g in self.glove_rad.T], axis=1)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        meta = dict(self.meta)
        meta.update(
            format=FORMAT,
            version=VERSION,
            rate_hz=self.rate_hz,
            channels=int(self.emg.shape[1]),
            label_names=list(self.label_names),
            glove_layout=self.glove_layout,
        )
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as fh:
            np.savez_compressed(
                fh,
                emg=self.emg.astype(np.int8),
                emg_stamp_ns=self.emg_stamp_ns.astype(np.int64),
                labels=self.labels.astype(np.int8),
                glove_rad=self.glove_rad.astype(np.float32),
                glove_stamp_ns=self.glove_stamp_ns.astype(np.int64),
                meta=np.array(json.dumps(meta)),
            )
        return path


def load_recording(path: str | Path) -> Recording:
    path = Path(path)
    arrays = read_npz(path, "recording", RecordingError)
    need = ("emg", "emg_stamp_ns", "labels", "glove_rad", "glove_stamp_ns", "meta")
    missing = [k for k in need if k not in arrays]
    if missing:
        raise RecordingError(f"recording {path} lacks arrays {missing}")
    try:
        meta = json.loads(str(arrays["meta"]))
    except json.JSONDecodeError as exc:
        raise RecordingError(f"recording {path}: meta is not JSON ({exc})") from exc
    if meta.get("format") != FORMAT or meta.get("version") != VERSION:
        raise RecordingError(
            f"recording {path} is format {meta.get('format')!r} v{meta.get('version')},"
            f" expected {FORMAT!r} v{VERSION}"
        )
    emg, labels = arrays["emg"], arrays["labels"]
    if emg.ndim != 2 or len(labels) != len(emg) or len(arrays["emg_stamp_ns"]) != len(emg):
        raise RecordingError(f"recording {path}: emg, emg_stamp_ns and labels differ in length")
    glove = arrays["glove_rad"]
    if len(glove) != len(arrays["glove_stamp_ns"]):
        raise RecordingError(f"recording {path}: glove_rad and glove_stamp_ns differ in length")
    return Recording(
        emg=emg,
        emg_stamp_ns=arrays["emg_stamp_ns"],
        labels=labels,
        glove_rad=glove.astype(float),
        glove_stamp_ns=arrays["glove_stamp_ns"],
        rate_hz=float(meta["rate_hz"]),
        label_names=tuple(meta["label_names"]),
        glove_layout=meta.get("glove_layout"),
        meta=meta,
    )
