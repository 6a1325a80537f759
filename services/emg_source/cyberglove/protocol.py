"""CyberGlove serial protocol (CyberGlove II/III, 115200 baud). Pure.

Polling: the host sends ``G``; the glove answers ``G``, one byte per sensor (1-255; 0 is
reserved) and a terminating NUL. Raw bytes become angles through a linear per-sensor
calibration, ``angle_rad = gain * (raw - offset)``; without a calibration file the raw range
1..255 is spread over each joint's limits in the hand model (a rough default: calibrate).
"""

from __future__ import annotations

import numpy as np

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
