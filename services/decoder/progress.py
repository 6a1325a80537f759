"""Progress of a long fit with an ETA: a tqdm bar on a terminal, else lines for a
``progress(str)`` printer (logs, pipes)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from tqdm import tqdm

Progress = Callable[[str], None]


class Steps:
    """Counts ``total`` steps of a job; reports "label: i/total, elapsed, ETA" at most every
    ``every_s`` seconds and when the job ends, or draws a bar on stderr when ``bar`` (default:
    stderr is a terminal). ``total`` may grow (an extended search)."""

    def __init__(
        self,
        label: str,
        total: int,
        progress: Progress,
        every_s: float = 2.0,
        bar: bool | None = None,
    ) -> None:
        self.label, self.total, self.progress, self.every_s = (
            label,
            max(1, total),
            progress,
            every_s,
        )
        self.done = 0
        self.t0 = self.last = time.perf_counter()
        show = sys.stderr.isatty() if bar is None else bar
        self.bar = tqdm(total=self.total, desc=label, file=sys.stderr) if show else None

    def add(self, steps: int) -> None:
        self.total += steps
        if self.bar is not None:
            self.bar.total = self.total
            self.bar.refresh()

    def tick(self, steps: int = 1) -> None:
        self.done += steps
        now = time.perf_counter()
        if self.bar is not None:
            self.bar.update(steps)
            if self.done >= self.total:
                self.bar.close()
            return
        if self.done >= self.total or now - self.last >= self.every_s:
            self.last = now
            self.progress(self.line(now))

    def line(self, now: float | None = None) -> str:
        elapsed = (now or time.perf_counter()) - self.t0
        left = elapsed / max(self.done, 1) * (self.total - self.done)
        return f"{self.label}: {self.done}/{self.total}, {elapsed:.1f} s elapsed, ETA {left:.1f} s"
