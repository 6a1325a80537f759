"""Lockstep simulation clock: the bridge advances the simulation only as far as the commands
it has received allow, so the whole pipeline runs as fast as the machine lets it (faster or
slower than real time) and every stage sees the same simulated time. Pure: no I/O.

Sources stamp their data in simulation time (ns since the start); a command carries the stamp
of the sample it was decoded from. The command that applies at simulation time t is the newest
one stamped at or before t - ``latency_s`` (the pipeline's modelled latency); the simulation may
step to t once a command stamped at or after t - ``latency_s`` has arrived (commands arrive in
stamp order), so no command that should act before t can still be on its way.
"""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

T = TypeVar("T")


class CommandTimeline(Generic[T]):
    """Commands in source-time order (s) and which one applies at a simulation time (s)."""

    def __init__(self, latency_s: float) -> None:
        if latency_s < 0:
            raise ValueError("the modelled latency must be >= 0 s")
        self.latency_s = latency_s
        self._queue: deque[tuple[float, T]] = deque()
        self.newest_s: float | None = None
        self.out_of_order = 0

    def add(self, source_s: float, command: T) -> None:
        if self.newest_s is not None and source_s < self.newest_s:
            self.out_of_order += 1  # late: it would act in the past, drop it
            return
        self.newest_s = source_s
        self._queue.append((source_s, command))

    def ready(self, t_s: float) -> bool:
        """Whether every command that acts at or before ``t_s`` has arrived."""
        return self.newest_s is not None and self.newest_s >= t_s - self.latency_s - 1e-9

    def due(self, t_s: float) -> T | None:
        """The newest command that acts at ``t_s`` (None: none new since the last call)."""
        latest = None
        while self._queue and self._queue[0][0] <= t_s - self.latency_s + 1e-9:
            latest = self._queue.popleft()[1]
        return latest
