"""CyberGlove serial protocol (CyberGlove II/III, 115200 baud). Pure.

Polling: the host sends ``G``; the glove answers ``G``, one byte per sensor (1-255; 0 is
reserved) and a terminating NUL. Raw bytes become angles through a linear per-sensor
calibration, ``angle_rad = gain * (raw - offset)``; without a calibration file the raw range
1..255 is spread over each joint's limits in the hand model (a rough default: calibrate).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from common.hand_model import HandModel

POLL = b"G"
TERMINATOR = 0x00


class GloveProtocolError(ValueError):
    """A reply that is not a glove record."""


def parse_record(reply: bytes, sensors: int) -> np.ndarray:
    """``G`` + sensors bytes + NUL -> raw values (sensors,) as integers 1..255."""
    if len(reply) != sensors + 2 or reply[:1] != POLL or reply[-1] != TERMINATOR:
        raise GloveProtocolError(
            f"expected 'G' + {sensors} sensor bytes + NUL, got {len(reply)} bytes {reply[:4]!r}..."
        )
    raw = np.frombuffer(reply[1:-1], np.uint8).astype(int)
    if np.any(raw == 0):
        raise GloveProtocolError("a sensor byte is 0 (reserved): the record is corrupt")
    return raw


class GloveCalibration:
    """Per-sensor offset and gain (rad per count)."""

    def __init__(self, offset: np.ndarray, gain_rad: np.ndarray) -> None:
        self.offset, self.gain_rad = np.asarray(offset, float), np.asarray(gain_rad, float)

    @classmethod
    def default_for(cls, hand: HandModel) -> GloveCalibration:
        gain = (hand.upper_rad - hand.lower_rad) / 254.0
        return cls(1.0 - hand.lower_rad / gain, gain)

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
        return self.gain_rad * (np.asarray(raw, float) - self.offset)
