"""Progress of a long fit with an ETA, as lines for a ``progress(str)`` printer."""

from __future__ import annotations

import time
from collections.abc import Callable

Progress = Callable[[str], None]


class Steps:
    """Counts ``total`` steps of a job; reports "label: i/total, elapsed, ETA" at most every
    ``every_s`` seconds and when the job ends. ``total`` may grow (an extended search)."""

    def __init__(self, label: str, total: int, progress: Progress, every_s: float = 2.0) -> None:
        self.label, self.total, self.progress, self.every_s = (
            label,
            max(1, total),
            progress,
            every_s,
        )
        self.done = 0
        self.t0 = self.last = time.perf_counter()

    def add(self, steps: int) -> None:
        self.total += steps

    def tick(self, steps: int = 1) -> None:
        self.done += steps
        now = time.perf_counter()
        if self.done >= self.total or now - self.last >= self.every_s:
            self.last = now
            self.progress(self.line(now))

    def line(self, now: float | None = None) -> str:
        elapsed = (now or time.perf_counter()) - self.t0
        left = elapsed / max(self.done, 1) * (self.total - self.done)
        return f"{self.label}: {self.done}/{self.total}, {elapsed:.1f} s elapsed, ETA {left:.1f} s"
