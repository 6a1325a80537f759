"""Raw data-glove sensor values to joint angles: ``angle_rad = gain_rad * (raw - offset)`` per
sensor. Shared by the CyberGlove source and the NinaPro reader (whose glove columns are the
CyberGlove's raw, uncalibrated readings)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from common.hand_model import HandModel

RAW_RANGE = (1.0, 255.0)  # a CyberGlove sensor byte (0 is reserved)
ROBUST_PERCENTILES = (1.0, 99.0)  # a sensor's range in a recording, robust to glitches
MIN_SPAN_SHARE = 0.25  # a sensor that barely moved is not stretched past 4x the default gain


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
    def from_readings(cls, raw: np.ndarray, hand: HandModel) -> GloveCalibration:
        """Calibrated from a recording's own raw readings (n, sensors): each sensor's robust
        range (its 1st to 99th percentile) spread over its joint's limits, the lowest reading
        at the lower limit. A sensor whose range is under a quarter of the raw byte range
        keeps that quarter as its span (a joint the recording hardly moved is not blown up
        to its full range). Gains are per person and per donning, like the glove's own
        calibration; the readings say nothing of the EMG."""
        raw = np.asarray(raw, float)
        if raw.ndim != 2 or raw.shape[1] != hand.dof or len(raw) < 2:
            raise ValueError(f"expected (n, {hand.dof}) glove readings, got {raw.shape}")
        lo, hi = np.percentile(raw, ROBUST_PERCENTILES, axis=0)
        span = np.maximum(hi - lo, MIN_SPAN_SHARE * (RAW_RANGE[1] - RAW_RANGE[0]))
        gain = (hand.upper_rad - hand.lower_rad) / span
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
