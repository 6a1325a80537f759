"""Read a session from any supported file: MCAP (the project's format), CSV, NinaPro .mat.

* CSV: one Myo sample per row, comma-separated integers (as ``shared/data/libemg_myo``). A
  folder of ``R_<rep>_C_<class>_EMG.csv`` files is read in repetition, then class order, each
  sample labelled ``class_<class>``; no glove.
* NinaPro (DB5 and alike): a MATLAB file with ``emg`` (N x C), and optionally ``glove``
  (N x 22), ``restimulus`` and ``rerepetition``; labels are ``rest`` for stimulus 0 and
  ``stimulus_<n>`` otherwise. NinaPro's glove values are the CyberGlove's uncalibrated
  readings: they are taken as degrees here, so calibrate before using them as targets.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import scipy.io

from common.recording import Recording, RecordingError, load_mcap_recording

CSV_NAME = re.compile(r"^R_(\d+)_C_(\d+)_EMG\.csv$")
ALIASES = {"rest": "normal"}  # Method 1 calls rest "normal motion"


def class_map(spec: str) -> dict[str, str]:
    """``rest=2,spread=1,contraction=0`` -> {"class_2": "normal", "class_1": "spread", ...}."""
    out = {}
    for item in filter(None, spec.split(",")):
        name, sep, number = item.partition("=")
        if not sep or not number.strip().isdigit():
            raise ValueError(f"--classes item {item!r}: use NAME=NUMBER")
        out[f"class_{int(number)}"] = ALIASES.get(name.strip(), name.strip())
    return out


def relabel(rec: Recording, mapping: dict[str, str]) -> Recording:
    """Rename a recording's labels (CSV class numbers onto a method's classes); with a
    mapping, samples of classes it does not name become unlabelled (-1)."""
    if mapping:
        for i, name in enumerate(rec.label_names):
            if name not in mapping:
                rec.labels[rec.labels == i] = -1
        rec.label_names = tuple(mapping.get(n, n) for n in rec.label_names)
    return rec


def load_recording(path: str | Path, rate_hz: float = 200.0) -> Recording:
    """Read ``path`` by its type; ``rate_hz`` applies to CSV files (which carry no clock)."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"recording {path} does not exist")
    suffix = path.suffix.lower()
    if path.is_dir() or suffix == ".csv":
        return load_csv(path, rate_hz)
    if suffix == ".mat":
        return load_ninapro(path)
    if suffix == ".mcap":
        return load_mcap_recording(path)
    raise RecordingError(
        f"{path}: unknown recording type {suffix!r} (use .mcap, .csv, a CSV folder or .mat)"
    )


def _read_csv(path: Path) -> np.ndarray:
    try:
        data = np.loadtxt(path, delimiter=",", ndmin=2)
    except ValueError as exc:
        raise RecordingError(f"{path}: not a CSV of integers ({exc})") from exc
    if data.size == 0:
        raise RecordingError(f"{path} is empty")
    if np.any(data < -128) or np.any(data > 127) or np.any(data != np.round(data)):
        raise RecordingError(f"{path}: values are not int8 EMG samples")
    return data.astype(np.int8)


def load_csv(path: Path, rate_hz: float = 200.0) -> Recording:
    if path.is_dir():
        files = sorted(
            (int(m[1]), int(m[2]), f) for f in path.iterdir() if (m := CSV_NAME.match(f.name))
        )
        if not files:
            raise RecordingError(f"{path} has no R_<rep>_C_<class>_EMG.csv files")
        classes = sorted({c for _, c, _ in files})
        names = tuple(f"class_{c}" for c in classes)
        parts, labels, reps = [], [], []
        for rep, cls, f in files:
            data = _read_csv(f)
            parts.append(data)
            labels.append(np.full(len(data), classes.index(cls), np.int8))
            reps.append(np.full(len(data), rep, np.int16))
        emg, lab = np.concatenate(parts), np.concatenate(labels)
        meta = {
            "source": "csv",
            "files": [f.name for _, _, f in files],
            "repetitions": np.concatenate(reps).tolist(),
        }
    else:
        emg = _read_csv(path)
        m = CSV_NAME.match(path.name)
        names = (f"class_{m[2]}",) if m else ()
        lab = np.zeros(len(emg), np.int8) if m else np.full(len(emg), -1, np.int8)
        meta = {"source": "csv", "files": [path.name]}
    stamps = np.rint(np.arange(len(emg)) * 1e9 / rate_hz).astype(np.int64)
    return Recording(
        emg, stamps, lab, np.zeros((0, 0)), np.zeros(0, np.int64), rate_hz, names, None, meta
    )


def load_ninapro(path: Path, rate_hz: float = 200.0) -> Recording:
    try:
        mat = scipy.io.loadmat(path)
    except (ValueError, OSError, NotImplementedError, scipy.io.matlab.MatReadError) as exc:
        raise RecordingError(f"{path} is not a MATLAB file scipy can read: {exc}") from exc
    if "emg" not in mat:
        fields = sorted(k for k in mat if not k.startswith("__"))
        raise RecordingError(f"{path} has no 'emg' field (fields: {fields})")
    emg = np.asarray(mat["emg"], float)
    if emg.ndim != 2:
        raise RecordingError(f"{path}: 'emg' is not a samples x channels matrix")
    n = len(emg)
    if np.abs(emg).max() <= 1.0 + 1e-9 and np.abs(emg).max() > 0:
        emg = emg * 127.0  # some releases store EMG scaled to [-1, 1]
    emg = np.clip(np.rint(emg), -128, 127).astype(np.int8)
    stim = (
        np.asarray(mat.get("restimulus", mat.get("stimulus", np.zeros((n, 1))))).ravel().astype(int)
    )
    if len(stim) != n:
        raise RecordingError(f"{path}: 'restimulus' has {len(stim)} rows, 'emg' {n}")
    classes = sorted(set(stim.tolist()))
    names = tuple("rest" if c == 0 else f"stimulus_{c}" for c in classes)
    labels = np.array([classes.index(c) for c in stim], np.int8)
    stamps = np.rint(np.arange(n) * 1e9 / rate_hz).astype(np.int64)
    glove = np.zeros((0, 0))
    glove_t = np.zeros(0, np.int64)
    layout = None
    if "glove" in mat:
        glove = np.radians(np.asarray(mat["glove"], float))
        if len(glove) != n:
            raise RecordingError(f"{path}: 'glove' has {len(glove)} rows, 'emg' {n}")
        glove_t = stamps
        layout = "human_cyberglove22" if glove.shape[1] == 22 else f"glove{glove.shape[1]}"
    meta = {"source": "ninapro", "file": path.name}
    if "rerepetition" in mat:
        meta["repetitions"] = np.asarray(mat["rerepetition"]).ravel().astype(int).tolist()
    return Recording(emg, stamps, labels, glove, glove_t, rate_hz, names, layout, meta)
