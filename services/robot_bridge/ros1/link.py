"""ROS 1 topics on a zenoh session, under the keys zenoh-bridge-ros1 uses (the zenoh shell around
:mod:`services.robot_bridge.ros1.wire`). The bridge, run on the robot's network with its default
bridging modes, carries every ROS 1 publisher's topic onto zenoh and every ROS 1 subscriber's
topic from it, so nothing here has to announce itself."""

from __future__ import annotations

import contextlib
import logging
from collections import Counter
from collections.abc import Callable
from typing import Any

import zenoh

from services.robot_bridge.decoded_samples import decoded_samples
from services.robot_bridge.ros1.wire import DEFAULT_BRIDGE_NAMESPACE, data_key, decode, encode

log = logging.getLogger("robot_bridge.ros1")


class Ros1Publisher:
    def __init__(self, pub: zenoh.Publisher) -> None:
        self.pub = pub

    def put(self, msg: Any) -> None:
        self.pub.put(encode(msg))


class Ros1Link:
    """``bridge_namespace``: the bridge's ``BRIDGE_NAMESPACE`` (``*``, its default, for any)."""

    def __init__(
        self, session: zenoh.Session, bridge_namespace: str = DEFAULT_BRIDGE_NAMESPACE
    ) -> None:
        self.session, self.namespace = session, bridge_namespace
        self.errors: Counter[str] = Counter()  # malformed messages by topic
        self._declared: list = []

    def publisher(self, topic: str, msgtype: str) -> Ros1Publisher:
        pub = self.session.declare_publisher(data_key(topic, msgtype, self.namespace))
        self._declared.append(pub)
        return Ros1Publisher(pub)

    def subscribe(self, topic: str, msgtype: str, callback: Callable[[Any], None]) -> None:
        """``callback(msg)`` in zenoh's thread for every message that decodes; the others are
        counted in ``errors[topic]`` and logged."""
        on_sample = decoded_samples(
            topic, lambda data: decode(data, msgtype), self.errors, log, callback
        )
        key = data_key(topic, msgtype, self.namespace)
        self._declared.append(self.session.declare_subscriber(key, on_sample))

    def close(self) -> None:
        for declared in reversed(self._declared):
            with contextlib.suppress(zenoh.ZError):
                declared.undeclare()
        self._declared.clear()
