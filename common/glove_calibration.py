"""Raw data-glove sensor values to joint angles: ``angle_rad = gain_rad * (raw - offset)`` per
sensor. Shared by the CyberGlove source and the NinaPro reader (whose glove columns are the
CyberGlove's raw, uncalibrated readings)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from common.hand_model import HandModel

RAW_RANGE = (1.0, 255.0)  # a CyberGlove sensor byte (0 is reserved)


class GloveCalibration:
    """Per-sensor offset and gain (rad per count)."""

    def __init__(self, offset: np.ndarray, gain_rad: np.ndarray) -> None:
        self.offset, self.gain_rad = np.asarray(offset, float), np.asarray(gain_rad, float)

    @classmethod
    def default_for(cls, hand: HandModel) -> GloveCalibration:
        """A rough default: the raw range spread over each joint's limits (calibrate)."""
        lo, hi = RAW_RANGE
        gain = (hand.upper_rad - hand.lower_rad) / (hi - lo)
        return cls(lo - hand.lower_rad / gain, gain)

    @classmethod
    def from_file(cls, path: Path, sensors: int) -> GloveCalibration:
        """JSON ``{"offset": [...], "gain_rad": [...]}`` with one value per sensor."""
        try:
            data = json.loads(Path(path).read_text())
            cal = cls(data["offset"], data["gain_rad"])
        except (OSError, KeyError, TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"glove calibration {path} is unusable: {exc}") from exc
        if cal.offset.shape != (sensors,) or cal.gain_rad.shape != (sensors,):
            raise ValueError(f"glove calibration {path} must give {sensors} offsets and gains")
        return cal

    def angles(self, raw: np.ndarray) -> np.ndarray:
        """Raw readings (..., sensors) -> joint angles (..., sensors), rad."""
        return self.gain_rad * (np.asarray(raw, float) - self.offset)
