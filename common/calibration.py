"""Per-operator calibration files: the five calibration poses (docs/architecture.md, the
subspace), measured on a glove.

JSON with ``format`` "teleop-calibration", ``version``, the human hand model it belongs to,
``units`` ("rad"), the mean glove reading of each pose, its noise, and the resulting origin and
per-axis ranges (for reading; they are recomputed from the poses on load).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError

from common.hand_model import CALIBRATION_POSES, HandModel
from common.subspace import SubspaceMap, calibration_ranges

FORMAT = "teleop-calibration"
VERSION = 1
SETTLE_S = 3.0  # the protocol's time to get into each pose, s (`teleop calibrate --settle`)
HOLD_S = 2.0  # ... and to hold it while the glove is averaged, s (`teleop calibrate --hold`)


class CalibrationError(ValueError):
    """A calibration file that cannot be used; the message says why."""


class CalibrationFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    format: Literal["teleop-calibration"]
    version: Literal[1]
    hand: str
    operator: str = ""
    created: str = ""
    units: Literal["rad"]
    poses: dict[Literal[CALIBRATION_POSES], list[float]]  # type: ignore[valid-type]
    noise_rad: dict[str, float] = {}
    origin_rad: list[float] = []
    ranges_rad: list[float] = []


def make_calibration(
    hand: HandModel,
    poses: dict[str, np.ndarray],
    noise: dict[str, float],
    operator: str,
    created: str,
) -> CalibrationFile:
    ranges = calibration_ranges(hand, poses)
    return CalibrationFile(
        format=FORMAT,
        version=VERSION,
        hand=hand.name,
        operator=operator,
        created=created,
        units="rad",
        poses={k: [float(x) for x in poses[k]] for k in CALIBRATION_POSES},
        noise_rad={k: float(v) for k, v in noise.items()},
        origin_rad=[float(x) for x in poses["distal_extended"]],
        ranges_rad=[float(x) for x in ranges],
    )


def save_calibration(calib: CalibrationFile, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(calib.model_dump_json(indent=2))
    return path


def load_calibration(path: str | Path) -> CalibrationFile:
    path = Path(path)
    if not path.is_file():
        raise CalibrationError(f"calibration file {path} does not exist")
    try:
        return CalibrationFile.model_validate_json(path.read_text())
    except (ValidationError, json.JSONDecodeError) as exc:
        raise CalibrationError(f"calibration file {path} is invalid: {exc}") from exc


def calibrated(hand: HandModel, calib: CalibrationFile) -> HandModel:
    """The hand model with this operator's poses (and so origin and ranges)."""
    if calib.hand != hand.name:
        raise CalibrationError(f"the calibration is for hand {calib.hand!r}, not {hand.name!r}")
    poses = {k: np.asarray(v, float) for k, v in calib.poses.items()}
    for name, q in poses.items():
        if q.shape != (hand.dof,):
            raise CalibrationError(f"pose {name} has {q.size} values, hand {hand.name} {hand.dof}")
    return dataclasses.replace(hand, calibration_rad=poses, origin_rad=poses["distal_extended"])


def human_map(hand: HandModel, calibration: str | Path | None) -> SubspaceMap:
    """The human model's map into T, calibrated for an operator when a file is given."""
    if calibration is not None:
        hand = calibrated(hand, load_calibration(calibration))
    return SubspaceMap.for_hand(hand)
