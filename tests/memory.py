"""Service nodes in-process: runtimes on one in-memory bus and a manual clock, and a tap that
decodes what they publish."""

from __future__ import annotations

import math

from common.bus import MemoryBus, MemoryNetwork
from common.clock import ManualClock
from common.codec import decode_any, encode, encoding_of
from common.keys import KeySpace
from common.messages import Message
from common.runtime import ServiceRuntime

KEYS = KeySpace()


class Rig:
    """One in-memory network and clock; ``runtime(name)`` makes a service's runtime on it."""

    def __init__(self) -> None:
        self.network = MemoryNetwork()
        self.clock = ManualClock()
        self.bus = MemoryBus(self.network)  # the test's own participant
        self.runtimes: list[ServiceRuntime] = []

    def runtime(self, name: str, instance: str | None = None, **options) -> ServiceRuntime:
        rt = ServiceRuntime(
            name,
            MemoryBus(self.network),
            KEYS,
            instance=instance or f"{name}-0",
            clock=self.clock,
            **options,
        )
        self.runtimes.append(rt)
        return rt

    def tap(self, key: str) -> Tap:
        return Tap(self.bus, key)

    def put(self, key: str, msg: Message | bytes, encoding: str | None = None) -> None:
        """Publish ``msg`` (or raw bytes with ``encoding``) on ``key`` as another service."""
        if isinstance(msg, Message):
            self.bus.put(key, encode(msg), encoding_of(type(msg)))
        else:
            self.bus.put(key, msg, encoding or "application/msgpack")

    def settle(self) -> None:
        """Dispatch every queued message on every runtime until none is left."""
        while sum(rt.process() for rt in self.runtimes):
            pass

    def advance(self, dt_s: float, step_s: float = 0.001) -> None:
        """Move the clock by ``dt_s`` in steps, running what falls due and settling."""
        start, n = self.clock.now_s, max(1, math.ceil(dt_s / step_s - 1e-9))
        for i in range(1, n + 1):
            self.clock.now_s = start + dt_s if i == n else start + i * step_s
            for rt in self.runtimes:
                rt.run_due()
            self.settle()


class Tap:
    """Every message published under a key expression, decoded."""

    def __init__(self, bus: MemoryBus, key: str) -> None:
        self.messages: list[Message] = []
        bus.subscribe(key, lambda _k, payload, enc: self.messages.append(decode_any(payload, enc)))

    def of(self, cls: type[Message]) -> list:
        return [m for m in self.messages if isinstance(m, cls)]
