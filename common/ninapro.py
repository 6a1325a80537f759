"""NinaPro MATLAB files read by each database's documented conventions (ninapro.hevs.ch).

Every file holds ``emg`` (samples x electrodes), ``restimulus`` / ``stimulus`` (the movement, 0
rest), ``rerepetition`` / ``repetition`` and, in most databases, ``glove`` (the CyberGlove's raw,
uncalibrated sensor readings, "proportional to the joint angles"). The databases differ in
amplifier, rate, units and layout; :data:`DATABASES` lists them. A file does not say which
database it belongs to: give ``db``, or the reader tells it from the electrode count and the
sample values and refuses a file it cannot place.

The glove becomes radians through a per-sensor linear calibration (a glove calibration file, or
the rough default that spreads the raw range over the human model's joint limits: calibrate
before using it as targets).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from common.glove_calibration import GloveCalibration
from common.hand_model import HandModel
from common.recording import Recording, RecordingError


@dataclass(frozen=True)
class Database:
    """One NinaPro database: amplifier, EMG rate Hz, electrodes, sample type and units, glove
    sensors (0: none), named channel groups (0-based, end exclusive)."""

    amplifier: str
    rate_hz: float
    electrodes: int
    sample_type: str
    units: str
    glove_sensors: int
    note: str = ""
    groups: dict[str, tuple[int, int]] = field(default_factory=dict)
    signal: str = "raw"  # "amplitude": the electrodes output an envelope


DATABASES: dict[int, Database] = {
    1: Database(
        "10 Otto Bock MyoBock 13E200",
        100.0,
        10,
        "float64",
        "V",
        22,
        "the electrodes output an RMS-rectified EMG (an amplitude, not raw EMG)",
        signal="amplitude",
    ),
    2: Database("12 Delsys Trigno", 2000.0, 12, "float64", "V", 22),
    3: Database(
        "12 Delsys Trigno (amputees)",
        2000.0,
        12,
        "float64",
        "V",
        22,
        "subjects 6 and 7 have 10 electrodes: their unused columns are zero",
    ),
    4: Database("12 Cometa Wave Plus", 2000.0, 12, "float64", "V", 22),
    5: Database(
        "two Thalmic Myo armbands",
        200.0,
        16,
        "int8",
        "counts",
        22,
        "channels 0-7: the Myo near the elbow; 8-15: the second Myo, turned 22.5 degrees",
        {"myo1": (0, 8), "myo2": (8, 16)},
    ),
    6: Database("14 Delsys Trigno (repeatability)", 2000.0, 14, "float64", "V", 0),
    7: Database("12 Delsys Trigno IM", 2000.0, 12, "float64", "V", 18),
    8: Database("16 Delsys Trigno", 1111.0, 16, "float64", "V", 18),
}
GLOVE_22 = "human_cyberglove22"


def guess_database(emg: np.ndarray, glove_sensors: int) -> int | None:
    """The database a file is from, by its electrodes, sample values and glove; None when
    ambiguous (12 electrodes with a 22-sensor glove: DB2, DB3 and DB4 share every convention
    this reader uses, so DB2 stands for them)."""
    electrodes = emg.shape[1]
    integral = bool(np.all(emg == np.round(emg))) and np.abs(emg).max() <= 128
    candidates = [
        n
        for n, db in DATABASES.items()
        if db.electrodes == electrodes
        and (db.sample_type == "int8") == integral
        and glove_sensors in (0, db.glove_sensors)
    ]
    rates = {DATABASES[n].rate_hz for n in candidates}
    return min(candidates) if len(rates) == 1 and candidates else None


def rest_joins_its_repetition(reps: np.ndarray) -> np.ndarray:
    """NinaPro marks rest as repetition 0: each rest sample joins the repetition before it
    (the leading rest the first one), so a split by repetition keeps rest on both sides."""
    reps = np.asarray(reps, int)
    moving = np.flatnonzero(reps > 0)
    last = np.maximum.accumulate(np.where(reps > 0, np.arange(len(reps)), -1))
    return np.where(last >= 0, reps[np.maximum(last, 0)], reps[moving[0]])


def _column(mat: dict, names: tuple[str, ...], n: int, path: Path) -> np.ndarray | None:
    for name in names:
        if name in mat:
            values = np.asarray(mat[name]).ravel()
            if len(values) != n:
                raise RecordingError(f"{path}: {name!r} has {len(values)} rows, 'emg' {n}")
            return values.astype(int)
    return None


def load_ninapro(
    path: Path,
    db: int | None = None,
    human: HandModel | None = None,
    glove_calibration: Path | None = None,
) -> Recording:
    """A NinaPro file as a Recording; ``human`` is the 22-sensor glove's hand model (without
    it the glove is left out)."""
    import scipy.io  # half a second: only for reading a .mat file, not for every importer

    try:
        mat = scipy.io.loadmat(path)
    except NotImplementedError as exc:
        raise RecordingError(
            f"{path} is a MATLAB v7.3 (HDF5) file, which scipy cannot read: save it again "
            "with `save(..., '-v7')` in MATLAB"
        ) from exc
    except (ValueError, OSError, scipy.io.matlab.MatReadError) as exc:
        raise RecordingError(f"{path} is not a MATLAB file scipy can read: {exc}") from exc
    if "emg" not in mat:
        fields = sorted(k for k in mat if not k.startswith("__"))
        hint = " (NinaPro DB9 holds glove data only)" if "glove" in mat else ""
        raise RecordingError(f"{path} has no 'emg' field{hint} (fields: {fields})")
    emg = np.asarray(mat["emg"], float)
    if emg.ndim != 2 or emg.shape[0] < 2:
        raise RecordingError(f"{path}: 'emg' is not a samples x channels matrix")
    if not np.all(np.isfinite(emg)):
        raise RecordingError(f"{path}: 'emg' holds NaN or infinite values")
    glove_raw = np.asarray(mat["glove"], float) if "glove" in mat else None
    sensors = 0 if glove_raw is None else glove_raw.shape[1]
    number = db if db is not None else guess_database(emg, sensors)
    if number is None:
        known = ", ".join(
            f"DB{n} {d.electrodes} electrodes at {d.rate_hz:g} Hz" for n, d in DATABASES.items()
        )
        raise RecordingError(
            f"{path}: cannot tell which NinaPro database has {emg.shape[1]} electrodes of these "
            f"values (known: {known}); pass --ninapro-db N"
        )
    if number not in DATABASES:
        known = ", ".join(f"DB{n}" for n in DATABASES)
        raise RecordingError(f"NinaPro DB{number} is not supported (known: {known})")
    spec = DATABASES[number]
    if emg.shape[1] != spec.electrodes:
        raise RecordingError(
            f"{path}: 'emg' has {emg.shape[1]} columns, NinaPro DB{number} {spec.electrodes}"
        )
    if spec.sample_type == "int8" and not (
        np.all(emg == np.round(emg)) and emg.min() >= -128 and emg.max() <= 127
    ):
        raise RecordingError(f"{path}: DB{number} EMG should be int8 Myo samples; these are not")
    n = len(emg)
    stim = _column(mat, ("restimulus", "stimulus"), n, path)
    stim = np.zeros(n, int) if stim is None else stim
    classes = sorted(set(stim.tolist()))
    names = tuple("rest" if c == 0 else f"stimulus_{c}" for c in classes)
    labels = np.searchsorted(classes, stim).astype(np.int16)
    stamps = np.rint(np.arange(n) * 1e9 / spec.rate_hz).astype(np.int64)
    notices = [f"NinaPro DB{number}: {spec.amplifier}, {spec.rate_hz:g} Hz, {spec.units}"]
    if spec.note:
        notices.append(f"DB{number}: {spec.note}")
    glove, glove_t, layout = np.zeros((0, 0)), np.zeros(0, np.int64), None
    if glove_raw is not None:
        if len(glove_raw) != n:
            raise RecordingError(f"{path}: 'glove' has {len(glove_raw)} rows, 'emg' {n}")
        if sensors == 22 and human is not None and human.dof == 22:
            if str(glove_calibration) == "recording":
                cal = GloveCalibration.from_readings(glove_raw, human)
                notices.append(
                    "the glove columns are raw CyberGlove readings: each sensor's 1-99 % range "
                    "in this file spread over its joint's limits (--glove-calibration recording)"
                )
            elif glove_calibration is None or str(glove_calibration) == "limits":
                cal = GloveCalibration.default_for(human)
                notices.append(
                    "the glove columns are raw CyberGlove readings: the raw range spread over "
                    "the human model's joint limits (--glove-calibration FILE gives your own, "
                    "`recording` each sensor's range in this file)"
                )
            else:
                cal = GloveCalibration.from_file(glove_calibration, 22)
            glove, glove_t, layout = cal.angles(glove_raw), stamps, human.name
        else:
            notices.append(
                f"the {sensors}-sensor glove has no human hand model here: glove left out"
            )
    meta = {
        "source": "ninapro",
        "file": path.name,
        "database": number,
        "class_numbers": {name: c for name, c in zip(names, classes, strict=True)},
        "channel_groups": {k: list(range(*v)) for k, v in spec.groups.items()},
        "notices": notices,
    }
    reps = _column(mat, ("rerepetition", "repetition"), n, path)
    if reps is not None and reps.any():
        meta["repetitions"] = rest_joins_its_repetition(reps).tolist()
    return Recording(
        emg.astype(spec.sample_type),
        stamps,
        labels,
        glove,
        glove_t,
        spec.rate_hz,
        names,
        layout,
        meta,
        sample_type=spec.sample_type,
        units=spec.units,
        signal=spec.signal,
    )
