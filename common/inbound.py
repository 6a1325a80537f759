"""The bounded queue between a service's subscriber callbacks and its main loop. Pure.

Each stream has a policy (``Message.KEEP``): ``all`` (EMG, glove, psi, events) keeps every
message in order; when the queue holds ``max_depth`` of them the callback waits for room, which
slows the sender through zenoh's congestion control instead of losing data, and only a loop
stalled for ``block_timeout_s`` makes it drop (counted). ``latest`` (robot state, commands,
tracker poses, status) keeps only the newest message of its stream waiting: a newer one
replaces the older (counted as replaced), so a slow loop acts on fresh data, not a backlog.
Once the loop has ended (:meth:`InboundQueue.close`) nothing waits for room any more: a message
still arriving is dropped at once (counted), so zenoh's threads, and with them the process, can
end even when the loop stopped behind a full queue.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any

KEEP_ALL = "all"
KEEP_LATEST = "latest"


class _Slot:
    """The one waiting message of a ``latest`` stream."""

    __slots__ = ("item", "queued")

    def __init__(self) -> None:
        self.item: Any = None
        self.queued = False


class InboundQueue:
    """Items for the main loop; ``put`` from any thread, ``get`` from the loop."""

    def __init__(self, max_depth: int = 2000, block_timeout_s: float = 2.0) -> None:
        self.max_depth = max_depth
        self.block_timeout_s = block_timeout_s
        self._items: deque[Any] = deque()
        self._kept = 0  # ``all`` items waiting (bounded by max_depth)
        # reentrant: a signal handler (SIGTERM -> stop -> put_control) may run on the loop's
        # thread while it holds the lock in get()
        self._cond = threading.Condition(threading.RLock())
        self._slots: dict[str, _Slot] = {}
        self.peak = 0
        self.replaced = 0
        self.dropped = 0
        self.closed = False
        self.waiting = 0  # callers waiting for room now

    @property
    def depth(self) -> int:
        """Messages waiting now."""
        return len(self._items)

    def put(self, item: Any, keep: str = KEEP_ALL, stream: str = "") -> bool:
        """Queue ``item`` of ``stream`` under policy ``keep``; False when it was dropped."""
        with self._cond:
            if keep == KEEP_LATEST:
                slot = self._slots.setdefault(stream, _Slot())
                if slot.queued:
                    self.replaced += 1
                else:
                    slot.queued = True
                    self._items.append(slot)
                slot.item = item
            else:
                deadline = None
                while self._kept >= self.max_depth:
                    if deadline is None:
                        deadline = time.monotonic() + self.block_timeout_s
                    left = deadline - time.monotonic()
                    if left <= 0 or self.closed:
                        self.dropped += 1
                        return False
                    self.waiting += 1
                    try:
                        self._cond.wait(left)
                    finally:
                        self.waiting -= 1
                self._kept += 1
                self._items.append(item)
            self.peak = max(self.peak, len(self._items))
            self._cond.notify_all()
            return True

    def close(self) -> None:
        """The loop has ended: release every caller waiting for room, and make later ones
        drop at once instead of waiting."""
        with self._cond:
            self.closed = True
            self._cond.notify_all()

    def put_control(self, item: Any) -> None:
        """Queue a control item (a posted call, the stop marker): never bounded or dropped."""
        with self._cond:
            self._items.append(_Control(item))
            self._cond.notify_all()

    def wait(self, timeout_s: float | None = None) -> bool:
        """Whether an item is waiting now or comes within ``timeout_s``; takes none."""
        with self._cond:
            return bool(self._items) or self._cond.wait_for(lambda: bool(self._items), timeout_s)

    def get(self, timeout_s: float | None = None) -> Any:
        """The oldest item; raises TimeoutError when none came within ``timeout_s``."""
        with self._cond:
            if not self._items and (
                timeout_s == 0.0 or not self._cond.wait_for(lambda: self._items, timeout_s)
            ):
                raise TimeoutError
            entry = self._items.popleft()
            if isinstance(entry, _Slot):
                entry.queued = False
                item, entry.item = entry.item, None
                return item
            if isinstance(entry, _Control):
                return entry.item
            self._kept -= 1
            self._cond.notify_all()
            return entry


class _Control:
    __slots__ = ("item",)

    def __init__(self, item: Any) -> None:
        self.item = item
