"""The synthetic operator as a live source: EMG frames, glove angles and the wrist pose on a
steady source clock, with what it generated optionally saved as a recording. Pure node logic on
a :class:`~common.runtime.ServiceRuntime` (zenoh or in-memory bus); no argument parsing."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common import grasp_scene as scene
from common.mcap_file import McapWriteError
from common.messages import CalibrationPrompt, EmgFrame, GestureLabel, GloveFrame, TrackerPose
from common.recording_writer import RecordingWriter
from common.runtime import Rejected, ServiceRuntime
from services.emg_source.simulated_operator.operator import (
    GESTURES,
    LABEL_NAMES,
    Chunk,
    SyntheticOperator,
)

log = logging.getLogger("emg_source")
CHUNK_S = 0.1  # generated ahead of publishing: also the reaction time to a prompt
MAX_CATCH_UP_FRAMES = 25  # frames one tick may publish to catch up with the clock


@dataclass(frozen=True)
class SourceSettings:
    """How a synthetic source publishes: rates in Hz (0: that stream is off)."""

    rate_hz: float = 200.0
    samples_per_frame: int = 2
    glove_rate_hz: float = 50.0
    tracker_rate_hz: float = 50.0
    prompted: bool = False  # follow calibration prompts and gesture labels
    save: Path | None = None  # also write what was generated here (.mcap), as it goes
    operator: int = 0  # recorded in a saved file's metadata
    seed: int = 0


def every_nth(rate_hz: float, sub_rate_hz: float) -> int:
    """Every how many EMG samples a stream at ``sub_rate_hz`` gets one (0: never)."""
    if sub_rate_hz <= 0:
        return 0
    return max(1, round(rate_hz / sub_rate_hz))


class SyntheticSource:
    """Publishes every frame due by the runtime's clock (``tick``) from chunks generated
    ``CHUNK_S`` ahead; stops the runtime when a finite scenario is over."""

    def __init__(self, rt: ServiceRuntime, op: SyntheticOperator, settings: SourceSettings):
        self.rt, self.op, self.settings = rt, op, settings
        self.rate_hz = settings.rate_hz
        self.k = settings.samples_per_frame
        self.emg = rt.publisher(rt.keys.emg, EmgFrame)
        self.glove = rt.publisher(rt.keys.glove, GloveFrame, express=False)
        self.tracker = rt.publisher(rt.keys.tracker, TrackerPose)
        self.glove_every = every_nth(settings.rate_hz, settings.glove_rate_hz)
        self.tracker_every = every_nth(settings.rate_hz, settings.tracker_rate_hz)
        self.palm_xyzw = list(scene.PALM_DOWN_XYZW)
        self.t0_ns: int | None = None
        self.t0_mono: float | None = None
        self.sample = 0
        self.seq = {"emg": 0, "glove": 0, "tracker": 0}
        self.buffer: Chunk | None = None
        self.offset = 0
        self.saving: RecordingWriter | None = None
        self.save_failed: McapWriteError | None = None
        self._unsaved: Chunk | None = None  # generated, written once its stamps are known
        self._saved_samples = 0
        if settings.prompted:
            rt.subscribe(rt.keys.calibration, CalibrationPrompt, self.on_prompt)
            rt.subscribe(rt.keys.gesture, GestureLabel, self.on_gesture)

    def on_gesture(self, msg: GestureLabel) -> None:
        if msg.phase == "done":
            self.rt.stop()
        elif msg.phase in ("start", "stop"):
            if msg.label not in GESTURES:
                raise Rejected(f"the synthetic operator cannot perform {msg.label!r}")
            self.op.perform(msg.label if msg.phase == "start" else None)

    def on_prompt(self, msg: CalibrationPrompt) -> None:
        if msg.phase == "done":
            self.rt.stop()
        elif msg.pose not in self.op.pose.poses:
            raise Rejected(f"unknown calibration pose {msg.pose!r}")
        else:
            self.op.hold_pose(msg.pose)
            self.rt.info["pose"] = msg.pose

    def _refill(self) -> None:
        n = max(self.k, int(self.rate_hz * CHUNK_S))
        if self.op.total_samples is not None:
            n = min(n, self.op.total_samples - self.op.sample)
        n -= n % self.k
        self.buffer = self.op.generate(n) if n > 0 else None
        self.offset = 0
        self._keep(self.buffer)

    def _keep(self, chunk: Chunk | None) -> None:
        """Save a newly generated chunk (with ``settings.save``): the one before it is
        written now, this one once its first frame has gone out (its stamps known)."""
        if chunk is None or not self.settings.save or self.save_failed is not None:
            return
        if self._unsaved is not None:
            self._write(self._unsaved)
        self._unsaved = chunk

    def tick(self) -> None:
        """Publish every frame due by now: a source that fell behind (a busy machine) catches
        up, as a Myo delivers its buffered packets, instead of losing samples."""
        now = self.rt.clock.monotonic()
        if self.t0_mono is None:
            self.t0_mono = now
        due = int((now - self.t0_mono) * self.rate_hz / self.k) + 1
        for _ in range(min(MAX_CATCH_UP_FRAMES, due - self.sample // self.k)):
            if not self._publish_frame():
                return

    def _publish_frame(self) -> bool:
        """The next frame, its glove and tracker samples; False when the scenario is over."""
        if self.buffer is None or self.offset >= len(self.buffer.emg):
            self._refill()
            if self.buffer is None:
                self.rt.stop()
                return False
        b, i, k = self.buffer, self.offset, self.k
        if self.t0_ns is None:
            # the frame goes out when its last sample exists, as a Myo sends it
            self.t0_ns = self.rt.clock.time_ns() - round((k - 1) * 1e9 / self.rate_hz)
        stamp = self.t0_ns + round(self.sample * 1e9 / self.rate_hz)
        now = self.rt.clock.time_ns()
        self.emg.put(
            EmgFrame(
                seq=self._next("emg"),
                stamp_ns=stamp,
                rate_hz=self.rate_hz,
                channels=b.emg.shape[1],
                samples=b.emg[i : i + k].tolist(),
                sample_type=self.op.amplifier.sample_type,
                units=self.op.amplifier.units,
                published_ns=now,
            )
        )
        for j in range(i, i + k):
            s = self.sample + (j - i)
            s_stamp = self.t0_ns + round(s * 1e9 / self.rate_hz)
            if self.glove_every and s % self.glove_every == 0:
                self.glove.put(
                    GloveFrame(
                        seq=self._next("glove"),
                        stamp_ns=s_stamp,
                        layout=self.op.pose.model.name,
                        angles_rad=b.glove_rad[j].tolist(),
                        published_ns=now,
                    )
                )
            if self.tracker_every and s % self.tracker_every == 0:
                self.tracker.put(
                    TrackerPose(
                        seq=self._next("tracker"),
                        stamp_ns=s_stamp,
                        position_m=b.wrist_m[j].tolist(),
                        orientation_xyzw=self.palm_xyzw,
                        published_ns=now,
                    )
                )
        self.offset += k
        self.sample += k
        self.rt.info["scenario_s"] = round(self.sample / self.rate_hz, 2)
        return True

    def _next(self, what: str) -> int:
        self.seq[what] += 1
        return self.seq[what] - 1

    def _write(self, chunk: Chunk) -> None:
        """A generated chunk into ``settings.save`` (stamps on the source clock from the first
        frame's); a failed write (a full disk) is logged and ends the saving, not the source."""
        n = len(chunk.emg)
        index = self._saved_samples + np.arange(n)
        stamps = self.t0_ns + np.rint(index * 1e9 / self.rate_hz).astype(np.int64)
        glove = index % max(self.glove_every, 1) == 0
        try:
            if self.saving is None:
                self.saving = RecordingWriter(
                    self.settings.save,
                    self.rate_hz,
                    LABEL_NAMES,
                    self.op.pose.model.name,
                    {
                        "source": "synthetic",
                        "operator": self.settings.operator,
                        "seed": self.settings.seed,
                    },
                    sample_type=self.op.amplifier.sample_type,
                    units=self.op.amplifier.units,
                )
            self.saving.add(chunk.emg, stamps, chunk.labels, chunk.glove_rad[glove], stamps[glove])
        except McapWriteError as exc:
            self.save_failed = exc
            log.error("%s; the source goes on", exc.strerror)
        self._saved_samples += n

    def save(self) -> bool:
        """Finish ``settings.save``: the last generated chunk and the file's index. False when
        writing failed (said in the log; the file keeps what reached the disk)."""
        if self._unsaved is not None and self.t0_ns is not None and self.save_failed is None:
            self._write(self._unsaved)
        self._unsaved = None
        if self.saving is not None:
            try:
                self.saving.close()
            except McapWriteError as exc:
                self.save_failed = exc
                log.error("%s", exc.strerror)
            else:
                log.info("saved %d samples to %s", self._saved_samples, self.settings.save)
        return self.save_failed is None
