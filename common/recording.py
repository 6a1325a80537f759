"""Sessions in memory (EMG, glove, gesture labels) and the project's recording format: MCAP.

A recording file is an MCAP file as `teleop record` writes it (see common/mcap_log.py): EmgFrame
messages on ``<prefix>/<rig>/emg``, GloveFrame on ``.../glove`` and GestureLabel events on
``.../gesture`` (``start``/``stop`` bracket a gesture). The synthetic training protocol writes
the same, plus a ``teleop`` metadata record (rate, label names, provenance). Other formats
(CSV folders, NinaPro .mat) are read by common/recording_files.py.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from common.keys import KeySpace
from common.mcap_log import McapLogError, read_mcap, read_metadata
from common.messages import (
    EmgFrame,
    EmgSignal,
    EmgUnits,
    GestureLabel,
    GloveFrame,
    SampleType,
)
from common.recording_writer import RecordingWriter

DEFAULT_LABELS = ("normal", "spread", "contraction")


class RecordingError(ValueError):
    """A recording that cannot be read; the message says why."""


@dataclass
class Recording:
    """emg (N, C) in ``units`` as the amplifier's ``sample_type`` delivers it (a Myo: int8
    counts), with stamps (N,) ns; labels (N,) index into label_names or -1; glove_rad (M, J)
    with stamps (M,) ns (M may be 0). ``signal``: "raw" EMG, or "amplitude" when the amplifier
    already delivers an envelope (NinaPro DB1's RMS electrodes)."""

    emg: np.ndarray
    emg_stamp_ns: np.ndarray
    labels: np.ndarray
    glove_rad: np.ndarray
    glove_stamp_ns: np.ndarray
    rate_hz: float
    label_names: tuple[str, ...]
    glove_layout: str | None
    meta: dict[str, Any] = field(default_factory=dict)
    sample_type: SampleType = "int8"
    units: EmgUnits = "counts"
    signal: EmgSignal = "raw"

    @property
    def duration_s(self) -> float:
        return len(self.emg) / self.rate_hz

    def segments(self, keep: np.ndarray | None = None) -> list[tuple[int, int]]:
        """(start, stop) of the continuous stretches of samples (split where files were joined,
        ``meta["segment_starts"]``), of the ``keep`` samples (n,) bool only when given."""
        n = len(self.emg)
        keep = np.ones(n, bool) if keep is None else np.asarray(keep, bool)
        cut = np.zeros(n + 1, bool)
        cut[[s for s in self.meta.get("segment_starts", []) if 0 < s < n]] = True
        edges = np.flatnonzero(np.diff(np.r_[0, keep.astype(int), 0]) != 0)
        out = []
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            inner = [int(i) for i in np.flatnonzero(cut[start + 1 : stop]) + start + 1]
            bounds = [int(start), *inner, int(stop)]
            out += list(zip(bounds[:-1], bounds[1:], strict=False))
        return out

    @property
    def has_glove(self) -> bool:
        return len(self.glove_rad) >= 2

    def glove_at_emg(self) -> np.ndarray:
        """Glove angles (N, J) linearly interpolated at the EMG sample stamps."""
        if not self.has_glove:
            raise RecordingError("the recording has no glove data")
        t = (self.emg_stamp_ns - self.glove_stamp_ns[0]) / 1e9
        tg = (self.glove_stamp_ns - self.glove_stamp_ns[0]) / 1e9
        return np.stack([np.interp(t, tg, g) for g in self.glove_rad.T], axis=1)

    def label_events(self) -> list[tuple[int, str, str]]:
        """(stamp_ns, label, phase) at every change of the per-sample labels."""
        events = []
        current = -1
        for i in np.flatnonzero(np.diff(np.r_[-1, self.labels]) != 0):
            new = int(self.labels[i])
            if current >= 0 and self.label_names[current] != "normal":
                events.append((int(self.emg_stamp_ns[i]), self.label_names[current], "stop"))
            if new >= 0 and self.label_names[new] != "normal":
                events.append((int(self.emg_stamp_ns[i]), self.label_names[new], "start"))
            current = new
        return events

    def save(
        self, path: str | Path, keys: KeySpace | None = None, samples_per_frame: int | None = None
    ) -> Path:
        """Write the session as MCAP, EMG in frames of ``samples_per_frame`` (default: 100
        frames/s, two samples at a Myo's 200 Hz)."""
        writer = RecordingWriter(
            path, self.rate_hz, self.label_names, self.glove_layout, self.meta,
            samples_per_frame, keys, self.sample_type, self.units, self.signal,
        )  # fmt: skip
        try:
            writer.add(
                self.emg, self.emg_stamp_ns, self.labels, self.glove_rad, self.glove_stamp_ns
            )
        finally:
            writer.close()
        return Path(path)


def load_mcap_recording(path: Path) -> Recording:
    """Assemble a Recording from the emg, glove and gesture channels of an MCAP file."""
    try:
        meta = json.loads(read_metadata(path).get("recording", "{}"))
        emg, stamps, glove, glove_t, events = [], [], [], [], []
        layout, rate = meta.get("glove_layout"), meta.get("rate_hz")
        stream: tuple[str, str, str] | None = None
        for item in read_mcap(path, payloads=False, log_time_order=False):
            msg = item.message
            if isinstance(msg, EmgFrame):
                rate = rate or msg.rate_hz
                stream = stream or (msg.sample_type, msg.units, msg.signal)
                if stream != (msg.sample_type, msg.units, msg.signal):
                    raise RecordingError(
                        f"{path}: EMG frames change from {' '.join(stream)} to "
                        f"{msg.sample_type} {msg.units} {msg.signal} (one stream per recording)"
                    )
                emg.extend(msg.samples)
                stamps.extend(
                    msg.stamp_ns + round(j * 1e9 / msg.rate_hz) for j in range(len(msg.samples))
                )
            elif isinstance(msg, GloveFrame):
                glove.append(msg.angles_rad)
                glove_t.append(msg.stamp_ns)
                layout = layout or msg.layout
            elif isinstance(msg, GestureLabel):
                events.append(msg)
    except McapLogError as exc:
        raise RecordingError(str(exc)) from exc
    if not emg:
        raise RecordingError(f"{path} holds no EmgFrame messages")
    names = list(meta.get("label_names") or DEFAULT_LABELS)
    for e in events:
        if e.phase in ("start", "stop") and e.label not in names:
            names.append(e.label)
    stamps_a = np.asarray(stamps, np.int64)
    labels = np.full(len(stamps_a), names.index("normal") if "normal" in names else -1, np.int8)
    for start in (e for e in events if e.phase == "start"):
        stop = next(
            (
                e.stamp_ns
                for e in events
                if e.phase == "stop" and e.label == start.label and e.stamp_ns > start.stamp_ns
            ),
            stamps_a[-1] + 1,
        )
        labels[(stamps_a >= start.stamp_ns) & (stamps_a < stop)] = names.index(start.label)
    sample_type, units, signal = stream or ("int8", "counts", "raw")
    return Recording(
        emg=np.asarray(emg, sample_type),
        emg_stamp_ns=stamps_a,
        labels=labels,
        glove_rad=np.asarray(glove, float).reshape(len(glove), -1) if glove else np.zeros((0, 0)),
        glove_stamp_ns=np.asarray(glove_t, np.int64),
        rate_hz=float(rate),
        label_names=tuple(names),
        glove_layout=layout,
        meta=meta,
        sample_type=sample_type,
        units=units,
        signal=signal,
    )
