"""EMG from CSV: one sample per row, one channel per column (LibEMG's and most loggers' layout).

A folder of ``R_<rep>_C_<class>_EMG.csv`` (this project's and LibEMG's examples),
``R_<rep>_C_<class>.csv`` (LibEMG's own naming) or ``D<day>M<class>T<rep>.csv`` (the long-term
armband dataset of Kanoga et al. 2020: one day's folder) files is read in repetition, then
class order, each sample labelled ``class_<class>``. A CSV carries no clock, units or channel
count: the reader takes them from :class:`CsvFormat` and refuses files that do not match.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.messages import INT_RANGES
from common.recording import Recording, RecordingError

CSV_NAMES = (
    re.compile(r"^R_(?P<rep>\d+)_C_(?P<cls>\d+)_EMG\.csv$"),
    re.compile(r"^R_(?P<rep>\d+)_C_(?P<cls>\d+)\.csv$"),
    re.compile(r"^D\d+M(?P<cls>\d+)T(?P<rep>\d+)\.csv$"),
)
NAMING = "R_<rep>_C_<class>_EMG.csv, R_<rep>_C_<class>.csv or D<day>M<class>T<rep>.csv"


@dataclass(frozen=True)
class CsvFormat:
    """What a CSV cannot say about itself: rate Hz, columns (EMG channels; None: any, but the
    same in every file), units of float samples (integer samples are ADC counts)."""

    rate_hz: float = 200.0
    columns: int | None = 8
    float_units: str = "V"


def match_name(name: str) -> tuple[int, int] | None:
    """(repetition, class) of a file named by one of the conventions, else None."""
    for pattern in CSV_NAMES:
        if m := pattern.match(name):
            return int(m["rep"]), int(m["cls"])
    return None


def named_files(folder: Path) -> list[tuple[int, int, Path]]:
    """(repetition, class, path) of every CSV in ``folder`` named by the convention, sorted."""
    return sorted((*rc, f) for f in folder.iterdir() if (rc := match_name(f.name)))


def sample_type_of(data: np.ndarray) -> str:
    """The narrowest type that holds ``data``: int8, int16, int32 for integers, else float64."""
    if np.all(data == np.round(data)):
        for name, (lo, hi) in INT_RANGES.items():
            if data.min() >= lo and data.max() <= hi:
                return name
    return "float64"


def _is_number(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return False
    return True


def read_table(path: Path) -> np.ndarray:
    """The numbers of one CSV file (rows, columns); a first line of column names (no field a
    number) is skipped."""
    try:
        with path.open() as fh:
            first = fh.readline()
            rest = fh.read(1)
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: cannot read it as text ({exc})") from exc
    header = bool(first.strip()) and not any(_is_number(f) for f in first.split(","))
    if not first.strip() or (header and not rest):
        raise RecordingError(f"{path} is empty")
    try:
        data = np.loadtxt(path, delimiter=",", ndmin=2, skiprows=int(header))
    except ValueError as exc:
        raise RecordingError(f"{path}: not a CSV of numbers ({exc})") from exc
    if data.size == 0:
        raise RecordingError(f"{path} is empty")
    if not np.all(np.isfinite(data)):
        raise RecordingError(f"{path}: holds NaN or infinite values")
    return data


def _check_columns(path: Path, data: np.ndarray, fmt: CsvFormat) -> None:
    if fmt.columns is not None and data.shape[1] != fmt.columns:
        raise RecordingError(
            f"{path}: {data.shape[1]} columns per row, expected {fmt.columns} (one EMG channel "
            f"per column; pass --csv-columns {data.shape[1]} if the device has "
            f"{data.shape[1]} channels, or --csv-columns any)"
        )


def load_csv(path: Path, fmt: CsvFormat = CsvFormat()) -> Recording:
    """A CSV file or a folder of files named by the LibEMG convention."""
    if path.is_dir():
        files = named_files(path)
        if not files:
            found = sorted(f.name for f in path.iterdir())
            listing = ", ".join(found[:5]) + (" ..." if len(found) > 5 else "") or "nothing"
            raise RecordingError(f"{path} has no files named {NAMING} (it holds {listing})")
        tables = [(rep, cls, f, read_table(f)) for rep, cls, f in files]
        widths: dict[int, list[str]] = {}
        for _, _, f, data in tables:
            widths.setdefault(data.shape[1], []).append(f.name)
        if len(widths) > 1:
            listing = "; ".join(
                f"{w} columns: {', '.join(names[:3])}{' ...' if len(names) > 3 else ''}"
                for w, names in sorted(widths.items())
            )
            raise RecordingError(f"{path}: the files differ in their number of columns ({listing})")
        for _, _, f, data in tables:
            _check_columns(f, data, fmt)
        classes = sorted({c for _, c, _, _ in tables})
        names = tuple(f"class_{c}" for c in classes)
        emg = np.concatenate([d for *_, d in tables])
        labels = np.concatenate(
            [np.full(len(d), classes.index(c), np.int8) for _, c, _, d in tables]
        )
        meta = {
            "source": "csv",
            "files": [f.name for _, _, f, _ in tables],
            "segment_starts": np.cumsum([0] + [len(d) for *_, d in tables[:-1]]).tolist(),
            "repetitions": np.concatenate(
                [np.full(len(d), r, np.int16) for r, _, _, d in tables]
            ).tolist(),
        }
    else:
        emg = read_table(path)
        _check_columns(path, emg, fmt)
        rc = match_name(path.name)
        names = (f"class_{rc[1]}",) if rc else ()
        labels = np.zeros(len(emg), np.int8) if rc else np.full(len(emg), -1, np.int8)
        meta = {"source": "csv", "files": [path.name]}
    sample_type = sample_type_of(emg)
    units = "counts" if sample_type in INT_RANGES else fmt.float_units
    meta["class_numbers"] = {n: int(n.removeprefix("class_")) for n in names}
    stamps = np.rint(np.arange(len(emg)) * 1e9 / fmt.rate_hz).astype(np.int64)
    return Recording(
        emg.astype(sample_type),
        stamps,
        labels,
        np.zeros((0, 0)),
        np.zeros(0, np.int64),
        fmt.rate_hz,
        names,
        None,
        meta,
        sample_type=sample_type,
        units=units,
    )
