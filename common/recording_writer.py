"""A session written to its MCAP file as it is made, stretch by stretch, so that a crash loses at
most the file's last second (common/mcap_file.py) instead of the whole session.

The layout is common/recording.py's: EmgFrame messages of ``samples_per_frame`` samples, the
GloveFrames up to each frame's last sample before it, GestureLabel ``start``/``stop`` events at
every change of the per-sample labels, and the ``teleop`` metadata record.
"""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

from common.keys import KeySpace
from common.mcap_log import McapLog
from common.messages import EmgFrame, EmgSignal, EmgUnits, GestureLabel, GloveFrame, SampleType


class RecordingWriter:
    """Stretches of a session (``add``) written as complete frames; ``close`` writes the last
    partial frame and finishes the file."""

    def __init__(
        self,
        path: str | Path,
        rate_hz: float,
        label_names: tuple[str, ...],
        glove_layout: str | None,
        meta: dict[str, Any] | None = None,
        samples_per_frame: int | None = None,
        keys: KeySpace | None = None,
        sample_type: SampleType = "int8",
        units: EmgUnits = "counts",
        signal: EmgSignal = "raw",
    ) -> None:
        """``samples_per_frame`` default: 100 frames/s (two samples at a Myo's 200 Hz)."""
        header = dict(meta or {})
        header.update(rate_hz=rate_hz, label_names=list(label_names), glove_layout=glove_layout)
        self.path = Path(path)
        self.log = McapLog(path, {"recording": json.dumps(header)})
        self.keys = keys or KeySpace()
        self.rate_hz, self.label_names, self.glove_layout = rate_hz, label_names, glove_layout
        self.k = samples_per_frame or max(1, round(rate_hz / 100.0))
        self.frame_kind = {"sample_type": sample_type, "units": units, "signal": signal}
        self._emg: list[np.ndarray] = []
        self._stamps: list[np.ndarray] = []
        self._glove: deque[tuple[int, np.ndarray]] = deque()  # (stamp ns, rad) to write
        self._events: deque[tuple[int, str, str]] = deque()
        self._label = -1  # the label of the last sample added
        self.seq = {"emg": 0, "glove": 0, "gesture": 0}

    def add(
        self,
        emg: np.ndarray,
        emg_stamp_ns: np.ndarray,
        labels: np.ndarray,
        glove_rad: np.ndarray | None = None,
        glove_stamp_ns: np.ndarray | None = None,
    ) -> None:
        """A stretch: emg (n, C) with stamps (n,) ns and labels (n,) (indices of the label
        names or -1), glove angles (m, J) rad with stamps (m,) ns."""
        stamps = np.asarray(emg_stamp_ns, np.int64)
        for i in np.flatnonzero(np.diff(np.r_[self._label, labels]) != 0):
            new, t = int(labels[i]), int(stamps[i])
            if self._label >= 0 and self.label_names[self._label] != "normal":
                self._events.append((t, self.label_names[self._label], "stop"))
            if new >= 0 and self.label_names[new] != "normal":
                self._events.append((t, self.label_names[new], "start"))
            self._label = new
        self._emg.append(np.asarray(emg))
        self._stamps.append(stamps)
        if glove_rad is not None and len(glove_rad):
            self._glove.extend(zip(np.asarray(glove_stamp_ns).tolist(), glove_rad, strict=True))
        self._write(final=False)

    def close(self) -> None:
        try:
            self._write(final=True)
        finally:
            self.log.close()

    def _write(self, final: bool) -> None:
        if not self._emg:
            return
        emg, stamps = np.concatenate(self._emg), np.concatenate(self._stamps)
        n = len(emg) if final else len(emg) - len(emg) % self.k
        for i in range(0, n, self.k):
            first, last = int(stamps[i]), int(stamps[min(i + self.k, len(emg)) - 1])
            while self._events and self._events[0][0] <= first:
                t, label, phase = self._events.popleft()
                event = GestureLabel(
                    seq=self._next("gesture"), stamp_ns=t, label=label, phase=phase, published_ns=t
                )
                self.log.write_message(self.keys.gesture, event, t)
            while self._glove and self._glove[0][0] <= last:
                t, angles = self._glove.popleft()
                glove = GloveFrame(
                    seq=self._next("glove"),
                    stamp_ns=t,
                    layout=self.glove_layout or "unknown",
                    angles_rad=np.asarray(angles).tolist(),
                    published_ns=t,
                )
                self.log.write_message(self.keys.glove, glove, t)
            frame = EmgFrame(
                seq=self._next("emg"),
                stamp_ns=first,
                rate_hz=self.rate_hz,
                channels=emg.shape[1],
                samples=emg[i : i + self.k].tolist(),
                published_ns=last,
                **self.frame_kind,
            )
            self.log.write_message(self.keys.emg, frame, last)
        self._emg, self._stamps = ([emg[n:]], [stamps[n:]]) if n < len(emg) else ([], [])

    def _next(self, what: str) -> int:
        self.seq[what] += 1
        return self.seq[what] - 1
