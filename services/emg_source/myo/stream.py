"""Myo notifications -> an ordered sample stream on a steady clock, with gap accounting. Pure.

The band sends two samples per notification and cycles through its four EMG characteristics
in order, so the characteristic index is a 2-bit sequence number: a repeat of the last index
with the same bytes is a duplicate, a jump is a loss, and one notification that comes a step
early is held back for one step in case the missing one arrives late (reordering). Losses of
whole cycles show up as arrival times far behind the sample clock.

Sample n is stamped ``anchor + n / rate``: notification jitter never moves a stamp. The anchor
slews slowly (``slew_per_s``, 1 ms per second) towards the earliest arrivals of the last two
seconds, so the host and band clocks cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from services.emg_source.myo.protocol import RATE_HZ, SAMPLES_PER_NOTIFICATION, decode_emg

CYCLE = 4


@dataclass
class Frame:
    seq: int  # notification index since the start, lost ones included
    stamp_ns: int  # stamp of the first sample
    samples: np.ndarray  # (2, 8) int8


@dataclass
class StreamCounters:
    notifications: int = 0
    duplicates: int = 0
    reordered: int = 0
    late_dropped: int = 0
    malformed: int = 0
    samples_lost: int = 0
    gaps: int = 0
    resyncs: int = 0


class MyoStream:
    """``slew_per_s``: at most this much anchor correction per second (1 ms/s)."""

    def __init__(self, rate_hz: float = RATE_HZ, slew_per_s: float = 1e-3) -> None:
        self.rate_hz = rate_hz
        self.slew_per_s = slew_per_s
        self.counters = StreamCounters()
        self._period_ns = 1e9 / rate_hz
        self._anchor_ns: float | None = None
        self._next_seq = 0
        self._min_lateness = float("inf")
        self._window_start = 0
        self._pending_ns = 0.0
        self._last_arrival_ns: int | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the link state (after a reconnect); the sample count goes on."""
        self._last_char: int | None = None
        self._last_data: bytes | None = None
        self._held: tuple[int, bytes, int] | None = None
        self._resync = True

    def push(self, char: int, data: bytes, arrival_ns: int) -> list[Frame]:
        """A notification from EMG characteristic ``char`` (0-3) -> the frames now in order."""
        c = self.counters
        c.notifications += 1
        try:
            decode_emg(data)
        except ValueError:
            c.malformed += 1
            return []
        data = bytes(data)
        if self._resync or self._last_char is None:
            return self._start(char, data, arrival_ns)
        if char == self._last_char and data == self._last_data:
            c.duplicates += 1
            return []
        step = (char - self._last_char) % CYCLE
        out: list[Frame] = []
        if self._held is not None:
            held_char, held_data, held_arrival = self._held
            self._held = None
            if step == 1:  # the late one arrived: emit it, then the held one
                c.reordered += 1
                out += self._accept(char, data, arrival_ns)
                out += self._accept(held_char, held_data, held_arrival)
                return out
            out += self._lose(1)  # the missing one never came
            out += self._accept(held_char, held_data, held_arrival)
            step = (char - self._last_char) % CYCLE
            if step == 0 and data == self._last_data:
                c.duplicates += 1
                return out
        if step == 1:
            return out + self._accept(char, data, arrival_ns)
        if step == 2:  # one missing: maybe late
            self._held = (char, data, arrival_ns)
            return out
        if step == 3:  # the one before the last: too late to use
            c.late_dropped += 1
            return out
        c.duplicates += 1  # same characteristic again with other bytes: treat as a repeat
        return out

    def _start(self, char: int, data: bytes, arrival_ns: int) -> list[Frame]:
        if self._anchor_ns is not None:
            # after a disconnect: the clock tells how many notifications the band sent meanwhile
            expected = self._anchor_ns + self._sample_ns(1)
            missing = int(
                round((arrival_ns - expected) / (SAMPLES_PER_NOTIFICATION * self._period_ns))
            )
            if missing > 0:
                self._lose(missing)
            self.counters.resyncs += 1
        self._resync = False
        return self._accept(char, data, arrival_ns)

    def _lose(self, notifications: int) -> list[Frame]:
        self._next_seq += notifications
        self.counters.samples_lost += notifications * SAMPLES_PER_NOTIFICATION
        self.counters.gaps += 1
        return []

    def _accept(self, char: int, data: bytes, arrival_ns: int) -> list[Frame]:
        if self._anchor_ns is None:
            self._anchor_ns = arrival_ns - self._sample_ns(1)
            self._window_start = arrival_ns
        lateness = arrival_ns - self._anchor_ns - self._sample_ns(1)
        cycle_ns = CYCLE * SAMPLES_PER_NOTIFICATION * self._period_ns
        if lateness > 1.5 * cycle_ns:  # whole cycles lost: the clock says how many
            self._lose(int(round(lateness / cycle_ns)) * CYCLE)
            lateness = arrival_ns - self._anchor_ns - self._sample_ns(1)
        self._slew(lateness, arrival_ns)
        stamp = int(round(self._anchor_ns + self._sample_ns(0)))
        frame = Frame(self._next_seq, stamp, decode_emg(data))
        self._next_seq += 1
        self._last_char, self._last_data = char, data
        return [frame]

    def _sample_ns(self, offset: int) -> float:
        """Time of sample ``offset`` of the next notification after the anchor, ns."""
        return (self._next_seq * SAMPLES_PER_NOTIFICATION + offset) * self._period_ns

    def _slew(self, lateness: float, arrival_ns: int) -> None:
        """Every 2 s, aim the anchor at the earliest arrival seen; move at slew_per_s."""
        self._min_lateness = min(self._min_lateness, lateness)
        if arrival_ns - self._window_start >= 2e9:
            self._pending_ns = self._min_lateness
            self._min_lateness = float("inf")
            self._window_start = arrival_ns
        if self._last_arrival_ns is not None:
            limit = self.slew_per_s * max(0, arrival_ns - self._last_arrival_ns)
            step = max(-limit, min(limit, self._pending_ns))
            self._anchor_ns += step
            self._pending_ns -= step
        self._last_arrival_ns = arrival_ns
