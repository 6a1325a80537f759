"""A ROS 2 node on a zenoh session, as ``rmw_zenoh`` makes one (or, in ``bridge`` mode, as
``zenoh-bridge-ros2dds`` carries topics: plain keys, no tokens, no attachment): the zenoh shell
around :mod:`services.robot_bridge.ros2.wire`. ROS 2 tools on the same router see its topics
(``ros2 topic list/echo``) and it sees theirs."""

from __future__ import annotations

import contextlib
import logging
import os
import threading
from collections import Counter
from collections.abc import Callable
from typing import Any

import zenoh

from services.robot_bridge.decoded_samples import decoded_samples
from services.robot_bridge.ros2.wire import (
    GID_BYTES,
    Mode,
    NodeName,
    attachment,
    data_key,
    decode,
    encode,
)

log = logging.getLogger("robot_bridge.ros2")


class Ros2Publisher:
    def __init__(self, node: Ros2Participant, topic: str, msgtype: str, entity_id: int) -> None:
        self.node, self.topic, self.msgtype = node, topic, msgtype
        key = data_key(topic, msgtype, domain=node.domain, mode=node.mode)
        self.pub = node.session.declare_publisher(key)
        self.gid = os.urandom(GID_BYTES)
        self.seq = 0
        node.declare_token(lambda n: n.endpoint_token(entity_id, "MP", topic, msgtype))

    def put(self, msg: Any, stamp_ns: int) -> None:
        self.seq += 1
        payload = encode(msg)
        if self.node.mode == "rmw_zenoh":
            self.pub.put(payload, attachment=attachment(self.seq, stamp_ns, self.gid))
        else:
            self.pub.put(payload)


class Ros2Participant:
    """``node``: the ROS node name; ``namespace`` ("/" for none); ``domain``: ROS_DOMAIN_ID."""

    def __init__(
        self,
        session: zenoh.Session,
        node: str,
        *,
        namespace: str = "/",
        domain: int = 0,
        mode: Mode = "rmw_zenoh",
    ) -> None:
        self.session, self.domain, self.mode = session, domain, mode
        self.name = NodeName(node, str(session.info.zid()), 0, namespace, domain)
        self.errors: Counter[str] = Counter()
        self.received: Counter[str] = Counter()
        self._declared: list = []
        self._next_id = 1
        self._lock = threading.Lock()
        self.declare_token(lambda n: n.token())

    def declare_token(self, key_of: Callable[[NodeName], str]) -> None:
        if self.mode == "rmw_zenoh":
            self._declared.append(self.session.liveliness().declare_token(key_of(self.name)))

    def _entity_id(self) -> int:
        with self._lock:
            self._next_id += 1
            return self._next_id

    def publisher(self, topic: str, msgtype: str) -> Ros2Publisher:
        pub = Ros2Publisher(self, topic, msgtype, self._entity_id())
        self._declared.append(pub.pub)
        return pub

    def subscribe(self, topic: str, msgtype: str, callback: Callable[[Any], None]) -> None:
        """``callback(msg)`` in zenoh's thread for every message that decodes; the others are
        counted in ``errors[topic]`` and logged."""

        def counted(msg: Any) -> None:
            self.received[topic] += 1
            callback(msg)

        on_sample = decoded_samples(
            topic, lambda data: decode(data, msgtype), self.errors, log, counted
        )

        key = data_key(topic, msgtype, domain=self.domain, mode=self.mode)
        self._declared.append(self.session.declare_subscriber(key, on_sample))
        eid = self._entity_id()
        self.declare_token(lambda n: n.endpoint_token(eid, "MS", topic, msgtype))

    def close(self) -> None:
        for declared in reversed(self._declared):
            with contextlib.suppress(zenoh.ZError):
                declared.undeclare()
        self._declared.clear()
