"""The runtime's :class:`~common.bus.Bus` on a zenoh session. Subscriber callbacks run on a zenoh
thread and only hand the payload on (docs/architecture.md)."""

from __future__ import annotations

import zenoh

from common.bus import Declared, OnPayload, OnQuery


class _Publisher:
    def __init__(self, pub: zenoh.Publisher) -> None:
        self._pub = pub

    def put(self, payload: bytes) -> None:
        self._pub.put(payload)

    @property
    def matching(self) -> bool:
        return bool(self._pub.matching_status.matching)


class ZenohBus:
    """A bus on ``session``; :meth:`close` closes the session."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session

    def publisher(self, key: str, encoding: str, express: bool, block: bool) -> _Publisher:
        congestion = zenoh.CongestionControl.BLOCK if block else zenoh.CongestionControl.DROP
        return _Publisher(
            self.session.declare_publisher(
                key,
                encoding=zenoh.Encoding(encoding),
                express=express,
                congestion_control=congestion,
            )
        )

    def subscribe(self, key: str, on_payload: OnPayload) -> Declared:
        def on_sample(sample: zenoh.Sample) -> None:
            on_payload(str(sample.key_expr), sample.payload.to_bytes(), str(sample.encoding))

        return self.session.declare_subscriber(key, on_sample)

    def declare_token(self, key: str) -> Declared:
        return self.session.liveliness().declare_token(key)

    def alive(self, key: str) -> list[str]:
        return [str(r.ok.key_expr) for r in self.session.liveliness().get(key) if r.ok]

    def queryable(self, key: str, on_query: OnQuery) -> Declared:
        def handle(query: zenoh.Query) -> None:
            reply = on_query(query.payload.to_string() if query.payload is not None else "")
            if reply is not None:
                query.reply(query.key_expr, reply)

        return self.session.declare_queryable(key, handle)

    def query(self, key: str, payload: str, timeout_s: float) -> list[str]:
        replies = self.session.get(key, payload=payload, timeout=timeout_s)
        return [r.ok.payload.to_string() for r in replies if r.ok is not None]

    def is_closed(self) -> bool:
        return self.session.is_closed()

    def close(self) -> None:
        self.session.close()
