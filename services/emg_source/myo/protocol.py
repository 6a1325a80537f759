"""Myo GATT protocol facts (docs/architecture.md, EMG). Pure."""

from __future__ import annotations

import numpy as np

BASE = "d506{:04x}-a904-deb9-4748-2c7f4a124842"
CONTROL_SERVICE = BASE.format(0x0001)
COMMAND = BASE.format(0x0401)
EMG_CHARACTERISTICS = tuple(BASE.format(c) for c in (0x0105, 0x0205, 0x0305, 0x0405))
IMU = BASE.format(0x0402)
BATTERY_LEVEL = "00002a19-0000-1000-8000-00805f9b34fb"  # standard Battery Level, 1 byte %

EMG_MODES = {"none": 0x00, "filtered": 0x02, "raw": 0x03}
CHANNELS = 8
SAMPLES_PER_NOTIFICATION = 2
RATE_HZ = 200.0


def set_mode(emg: str, imu: int = 0x00, classifier: int = 0x00) -> bytes:
    """Command [0x01, 0x03, emg_mode, imu_mode, classifier_mode]."""
    if emg not in EMG_MODES:
        raise ValueError(f"EMG mode {emg!r} is not one of {sorted(EMG_MODES)}")
    return bytes([0x01, 0x03, EMG_MODES[emg], imu, classifier])


NEVER_SLEEP = bytes([0x09, 0x01, 0x01])
NORMAL_SLEEP = bytes([0x09, 0x01, 0x00])


def decode_emg(data: bytes | bytearray) -> np.ndarray:
    """One EMG notification (16 bytes) -> (2, 8) int8 samples."""
    if len(data) != SAMPLES_PER_NOTIFICATION * CHANNELS:
        raise ValueError(f"EMG notification of {len(data)} bytes, expected 16")
    return np.frombuffer(bytes(data), np.int8).reshape(SAMPLES_PER_NOTIFICATION, CHANNELS)


def encode_emg(samples: np.ndarray) -> bytes:
    """(2, 8) int8 samples -> the 16 notification bytes (for fakes and tests)."""
    return np.asarray(samples, np.int8).reshape(-1).tobytes()
