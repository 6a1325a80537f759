"""Replay source: publish a recorded session (MCAP, CSV, NinaPro) at its own rate, N times
faster, or as fast as subscribers take it. EMG in frames of k samples, the glove stream and the
gesture labels when the file has them; stamps on the replay's clock, spaced as recorded."""

from __future__ import annotations

import logging

import numpy as np

from common.messages import INT_RANGES, EmgFrame, GestureLabel, GloveFrame
from common.recording import Recording
from common.runtime import ServiceRuntime

log = logging.getLogger("emg_source.replay")
FAST_BATCH = 50  # frames per tick when replaying as fast as possible


class ReplaySource:
    def __init__(
        self,
        rt: ServiceRuntime,
        rec: Recording,
        samples_per_frame: int,
        speed: float,
        wait_s: float = 10.0,
    ):
        """``wait_s``: wait this long for a subscriber to the EMG key before starting."""
        self.rt, self.rec, self.k, self.speed = rt, rec, samples_per_frame, speed
        self.wait_until = self.rt.clock.monotonic() + wait_s
        # a replay must not lose data: wait for slow subscribers rather than drop
        self.emg = rt.publisher(rt.keys.emg, EmgFrame, block=True)
        self.glove = rt.publisher(rt.keys.glove, GloveFrame, express=False, block=True)
        self.gesture = rt.publisher(rt.keys.gesture, GestureLabel, express=False, block=True)
        self.events = rec.label_events()
        self.i = self.glove_i = self.event_i = self.seq = 0
        self.t0_ns: int | None = None
        self.origin_ns = int(rec.emg_stamp_ns[0]) if len(rec.emg) else 0
        integer = rec.sample_type in INT_RANGES
        self.samples = np.asarray(rec.emg, np.int64 if integer else np.float64)

    @property
    def period_s(self) -> float:
        return 0.001 if self.speed == 0 else self.k / self.rec.rate_hz / self.speed

    def _stamp(self, recorded_ns: int) -> int:
        scale = 1.0 if self.speed == 0 else 1.0 / self.speed
        return self.t0_ns + round((recorded_ns - self.origin_ns) * scale)

    def tick(self) -> None:
        if self.t0_ns is None and not self.emg.has_subscribers:
            if self.rt.clock.monotonic() < self.wait_until:
                return
            log.warning("nobody subscribes to %s yet; replaying anyway", self.rt.keys.emg)
        for _ in range(FAST_BATCH if self.speed == 0 else 1):
            if self.i >= len(self.rec.emg):
                self.rt.stop()
                return
            self._frame()

    def _frame(self) -> None:
        rec, i, k = self.rec, self.i, self.k
        if self.t0_ns is None:
            self.t0_ns = self.rt.clock.time_ns() - round(
                (k - 1) * 1e9 / rec.rate_hz / max(self.speed, 1)
            )
        end = min(i + k, len(rec.emg))
        last = int(rec.emg_stamp_ns[end - 1])
        now = self.rt.clock.time_ns()
        while self.event_i < len(self.events) and self.events[self.event_i][0] <= last:
            t, label, phase = self.events[self.event_i]
            self.gesture.put(
                GestureLabel(
                    seq=self.event_i,
                    stamp_ns=self._stamp(t),
                    label=label,
                    phase=phase,
                    published_ns=now,
                )
            )
            self.event_i += 1
        while self.glove_i < len(rec.glove_rad) and rec.glove_stamp_ns[self.glove_i] <= last:
            g = self.glove_i
            self.glove.put(
                GloveFrame(
                    seq=g,
                    stamp_ns=self._stamp(int(rec.glove_stamp_ns[g])),
                    layout=rec.glove_layout or "unknown",
                    angles_rad=rec.glove_rad[g].tolist(),
                    published_ns=now,
                )
            )
            self.glove_i += 1
        self.emg.put(
            EmgFrame(
                seq=self.seq,
                stamp_ns=self._stamp(int(rec.emg_stamp_ns[i])),
                rate_hz=rec.rate_hz,
                channels=rec.emg.shape[1],
                samples=self.samples[i:end].tolist(),
                sample_type=rec.sample_type,
                units=rec.units,
                signal=rec.signal,
                published_ns=now,
            )
        )
        self.seq += 1
        self.i = end
        self.rt.info["replayed_s"] = round(end / rec.rate_hz, 2)
