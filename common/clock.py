"""Where services read the time: the system's clocks, or a hand-driven one for tests."""

from __future__ import annotations

import time


class SystemClock:
    """``monotonic()`` in s for scheduling, ``time_ns()`` wall-clock ns for message stamps."""

    @staticmethod
    def monotonic() -> float:
        return time.monotonic()

    @staticmethod
    def time_ns() -> int:
        return time.time_ns()


class ManualClock:
    """A clock that moves only when told (:meth:`advance`), starting at ``start_s``."""

    def __init__(self, start_s: float = 1000.0) -> None:
        self.now_s = start_s

    def advance(self, dt_s: float) -> None:
        self.now_s += dt_s

    def monotonic(self) -> float:
        return self.now_s

    def time_ns(self) -> int:
        return round(self.now_s * 1e9)
