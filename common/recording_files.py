"""Read a session from any supported file (MCAP, the project's format; CSV; NinaPro .mat) and
shape it for a method: ``--classes`` names its classes, ``--channels`` picks its electrodes.

Every command that reads recordings (`teleop train`, `evaluate`, `variance-check`, the replay
source) takes the same options, from :func:`add_reading_args`.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.csv_recordings import CsvFormat, load_csv
from common.hand_model import HandModelError, load_hand
from common.ninapro import GLOVE_22, load_ninapro
from common.recording import Recording, RecordingError, load_mcap_recording

ALIASES = {"rest": "normal"}  # Method 1 calls rest "normal motion"
UNITS = ("counts", "V", "mV", "uV")


@dataclass(frozen=True)
class ReadOptions:
    """How to read files that do not say everything themselves: CSV rate, columns and units;
    the NinaPro database and glove calibration; the class names and the channels to keep."""

    csv: CsvFormat = CsvFormat()
    ninapro_db: int | None = None
    glove_calibration: Path | None = None
    human: str = GLOVE_22
    classes: str = ""
    channels: str = ""

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> ReadOptions:
        columns = None if args.csv_columns == "any" else int(args.csv_columns)
        return cls(
            CsvFormat(args.csv_rate_hz, columns, args.csv_units),
            args.ninapro_db,
            args.glove_calibration,
            getattr(args, "human", GLOVE_22),
            args.classes,
            args.channels,
        )


def _columns(value: str) -> str:
    if value != "any" and not (value.isdigit() and int(value) > 0):
        raise argparse.ArgumentTypeError(f"{value!r}: a positive number of columns, or any")
    return value


def add_reading_args(ap: argparse.ArgumentParser) -> None:
    """The options of :class:`ReadOptions`, in one group."""
    g = ap.add_argument_group(
        "reading recordings (CSV files and folders, NinaPro .mat, .mcap)",
        "CSV: one sample per row, one EMG channel per column; a folder of "
        "R_<rep>_C_<class>[_EMG].csv files is labelled class_<class>. NinaPro: each database "
        "read by its conventions (rate, units, electrodes, glove).",
    )
    g.add_argument(
        "--classes",
        default="",
        metavar="NAME=CLASS,...",
        help="name the recording's classes for a method: CLASS is a CSV class or NinaPro "
        "stimulus number, or a label of the recording, e.g. rest=2,spread=1,contraction=0 "
        "(rest is Method 1's normal motion); samples of other classes are left out",
    )
    g.add_argument(
        "--channels",
        default="",
        metavar="SPEC",
        help="EMG channels to keep, 0-based: 0-7, 0,2,4 or a group the file names "
        "(NinaPro DB5: myo1, myo2)",
    )
    g.add_argument("--csv-rate-hz", type=float, default=200.0, help="sample rate of CSV files")
    g.add_argument(
        "--csv-columns",
        type=_columns,
        default="8",
        help="EMG channels a CSV must have (a Myo writes 8), or any",
    )
    g.add_argument(
        "--csv-units", choices=UNITS, default="V", help="units of float samples in a CSV"
    )
    g.add_argument(
        "--ninapro-db",
        type=int,
        metavar="N",
        help="the NinaPro database of the .mat files (default: told from the file)",
    )
    g.add_argument(
        "--glove-calibration",
        type=Path,
        metavar="FILE|recording|limits",
        help='raw glove readings (NinaPro) to angles: a JSON file {"offset": [...], '
        '"gain_rad": [...]} per sensor; `limits` (the default) spreads the whole raw range over '
        "the joint limits; `recording` each sensor's 1-99 %% range in the file (on NinaPro DB1 "
        "its targets were harder to predict: docs/real_recordings.md)",
    )


def load_recording(path: str | Path, options: ReadOptions = ReadOptions()) -> Recording:
    """Read ``path`` by its type, as recorded (no class or channel selection)."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"recording {path} does not exist")
    suffix = path.suffix.lower()
    if path.is_dir() or suffix == ".csv":
        return load_csv(path, options.csv)
    if suffix == ".mat":
        try:
            human = load_hand(options.human)
        except HandModelError:
            human = None
        return load_ninapro(path, options.ninapro_db, human, options.glove_calibration)
    if suffix == ".mcap":
        return load_mcap_recording(path)
    raise RecordingError(
        f"{path}: unknown recording type {suffix!r} (use .mcap, .csv, a CSV folder or .mat)"
    )


def read_recording(path: str | Path, options: ReadOptions = ReadOptions()) -> Recording:
    """Read ``path`` and apply the options' classes and channels."""
    rec = load_recording(path, options)
    return select_channels(relabel(rec, class_map(options.classes, rec)), options.channels)


def class_map(spec: str, rec: Recording) -> dict[str, str]:
    """``rest=2,spread=1,contraction=0`` -> {recording label: method class}. A CLASS is a
    class number (a CSV class, a NinaPro stimulus) or one of the recording's labels."""
    numbers = {int(v): k for k, v in rec.meta.get("class_numbers", {}).items()}
    out: dict[str, str] = {}
    for item in filter(None, (i.strip() for i in spec.split(","))):
        name, sep, cls = (p.strip() for p in item.partition("="))
        if not sep or not name or not cls:
            raise RecordingError(f"--classes item {item!r}: use NAME=CLASS")
        if cls.lstrip("-").isdigit() and numbers:
            if int(cls) not in numbers:
                raise RecordingError(
                    f"--classes {item!r}: the recording has no class {cls} "
                    f"(its classes: {', '.join(map(str, sorted(numbers)))})"
                )
            label = numbers[int(cls)]
        elif cls in rec.label_names:
            label = cls
        else:
            raise RecordingError(
                f"--classes {item!r}: {cls!r} is neither a class number nor a label of the "
                f"recording (labels: {', '.join(rec.label_names) or 'none'})"
            )
        out[label] = ALIASES.get(name, name)
    return out


def relabel(rec: Recording, mapping: dict[str, str]) -> Recording:
    """The recording with its labels renamed by ``mapping``; samples of classes it does not
    name become unlabelled (-1). An empty mapping keeps the labels as they are."""
    if not mapping:
        return rec
    names = tuple(dict.fromkeys(mapping.values()))
    lut = np.array([names.index(mapping[n]) if n in mapping else -1 for n in rec.label_names])
    labels = np.where(rec.labels >= 0, lut[np.maximum(rec.labels, 0)], -1).astype(np.int16)
    return dataclasses.replace(rec, labels=labels, label_names=names)


def channel_list(spec: str, rec: Recording) -> list[int]:
    """``0-7``, ``0,2,4``, ``8-15,3`` or a group named in the recording -> channel indices."""
    groups = rec.meta.get("channel_groups", {})
    n = rec.emg.shape[1]
    out: list[int] = []
    for item in filter(None, (i.strip() for i in spec.split(","))):
        if item in groups:
            out += list(groups[item])
            continue
        lo, sep, hi = item.partition("-")
        if not lo.isdigit() or (sep and not hi.isdigit()):
            named = f"; groups: {', '.join(groups)}" if groups else ""
            raise RecordingError(f"--channels {item!r}: use N, N-M or a group name{named}")
        out += list(range(int(lo), int(hi if sep else lo) + 1))
    bad = [c for c in out if c >= n]
    if bad:
        raise RecordingError(f"--channels {spec!r}: the recording has channels 0-{n - 1} only")
    if len(set(out)) != len(out):
        raise RecordingError(f"--channels {spec!r} names a channel twice")
    return out


def select_channels(rec: Recording, spec: str) -> Recording:
    """The recording with only the channels ``spec`` names (all when empty)."""
    if not spec:
        return rec
    keep = channel_list(spec, rec)
    meta = dict(rec.meta, channels=keep)
    meta.pop("channel_groups", None)
    return dataclasses.replace(rec, emg=rec.emg[:, keep], meta=meta)


def require_classes(rec: Recording, what: str = "a classifier") -> None:
    """RecordingError unless the recording labels at least two classes."""
    present = {rec.label_names[k] for k in np.unique(rec.labels) if k >= 0}
    if len(present) < 2:
        found = f"only {sorted(present)[0]!r}" if present else "no labelled samples"
        raise RecordingError(f"{what} needs at least two classes; the recording has {found}")
