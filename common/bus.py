"""The bus a service talks through: what the runtime needs of zenoh, and an in-memory twin.

``Bus`` is the small interface the service runtime uses: publishers, subscribers, liveliness
tokens and one query/reply pair (take-over). ``ZenohBus`` (common/zenoh_bus.py) puts it on a
zenoh session; :class:`MemoryBus` delivers in-process, synchronously, so a service's node logic
runs in a test in milliseconds with no network. Key expressions follow zenoh's rules for the
forms the project uses: ``*`` is one chunk, ``**`` any number of chunks (see
docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

OnPayload = Callable[[str, bytes, str], None]  # (key, payload, encoding)
OnQuery = Callable[[str], "str | None"]  # query payload -> reply payload, or None: no reply


class Declared(Protocol):
    def undeclare(self) -> None: ...


class BusPublisher(Protocol):
    def put(self, payload: bytes) -> None: ...

    @property
    def matching(self) -> bool:
        """Whether a subscriber matches the publisher's key right now."""
        ...


class Bus(Protocol):
    def publisher(self, key: str, encoding: str, express: bool, block: bool) -> BusPublisher: ...

    def subscribe(self, key: str, on_payload: OnPayload) -> Declared: ...

    def declare_token(self, key: str) -> Declared: ...

    def alive(self, key: str) -> list[str]:
        """Keys of the liveliness tokens matching ``key`` now."""
        ...

    def queryable(self, key: str, on_query: OnQuery) -> Declared: ...

    def query(self, key: str, payload: str, timeout_s: float) -> list[str]:
        """Reply payloads of every queryable matching ``key``."""
        ...

    def is_closed(self) -> bool: ...

    def close(self) -> None: ...


def key_matches(pattern: str, key: str) -> bool:
    """Whether concrete ``key`` lies in key expression ``pattern`` (``*`` chunk, ``**`` chunks)."""
    return _match(pattern.split("/"), key.split("/"))


def _match(p: list[str], k: list[str]) -> bool:
    if not p:
        return not k
    if p[0] == "**":
        return any(_match(p[1:], k[i:]) for i in range(len(k) + 1))
    if not k:
        return False
    return (p[0] == "*" or p[0] == k[0]) and _match(p[1:], k[1:])


@dataclass
class _Entry:
    key: str
    target: object
    owner: MemoryBus
    entries: list[_Entry]
    network: MemoryNetwork

    def undeclare(self) -> None:
        if self in self.entries:
            self.entries.remove(self)
            self.network.routes.clear()


@dataclass
class MemoryNetwork:
    """What several :class:`MemoryBus` participants share: who subscribes, tokens, queryables."""

    subscribers: list[_Entry] = field(default_factory=list)
    tokens: list[_Entry] = field(default_factory=list)
    queryables: list[_Entry] = field(default_factory=list)
    # concrete key -> the subscribers it reaches; cleared whenever a declaration changes
    routes: dict[str, list[_Entry]] = field(default_factory=dict)

    def subscribers_of(self, key: str) -> list[_Entry]:
        """The subscribers whose key expression holds concrete ``key``."""
        found = self.routes.get(key)
        if found is None:
            found = self.routes[key] = [e for e in self.subscribers if key_matches(e.key, key)]
        return found


class _MemoryPublisher:
    def __init__(self, bus: MemoryBus, key: str, encoding: str) -> None:
        self.bus, self.key, self.encoding = bus, key, encoding

    def put(self, payload: bytes) -> None:
        self.bus.put(self.key, payload, self.encoding)

    @property
    def matching(self) -> bool:
        return bool(self.bus.network.subscribers_of(self.key))


class MemoryBus:
    """An in-process bus: a put reaches every matching subscriber before it returns."""

    def __init__(self, network: MemoryNetwork | None = None) -> None:
        self.network = network if network is not None else MemoryNetwork()
        self._closed = False

    def publisher(self, key: str, encoding: str, express: bool, block: bool) -> _MemoryPublisher:
        return _MemoryPublisher(self, key, encoding)

    def put(self, key: str, payload: bytes, encoding: str) -> None:
        """Deliver ``payload`` to every subscriber whose key expression holds ``key``."""
        for e in self.network.subscribers_of(key):  # a new list whenever declarations change
            e.target(key, payload, encoding)  # type: ignore[operator]

    def subscribe(self, key: str, on_payload: OnPayload) -> Declared:
        return self._declare(self.network.subscribers, key, on_payload)

    def declare_token(self, key: str) -> Declared:
        return self._declare(self.network.tokens, key, None)

    def alive(self, key: str) -> list[str]:
        return [e.key for e in self.network.tokens if key_matches(key, e.key)]

    def queryable(self, key: str, on_query: OnQuery) -> Declared:
        return self._declare(self.network.queryables, key, on_query)

    def query(self, key: str, payload: str, timeout_s: float) -> list[str]:
        replies = (e.target(payload) for e in list(self.network.queryables) if e.key == key)  # type: ignore[operator]
        return [r for r in replies if r is not None]

    def _declare(self, entries: list[_Entry], key: str, target: object) -> Declared:
        entry = _Entry(key, target, self, entries, self.network)
        entries.append(entry)
        self.network.routes.clear()
        return entry

    def is_closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Undeclare everything this participant declared."""
        for entries in (self.network.subscribers, self.network.tokens, self.network.queryables):
            entries[:] = [e for e in entries if e.owner is not self]
        self.network.routes.clear()
        self._closed = True
