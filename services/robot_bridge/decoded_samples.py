"""A zenoh sample handler that decodes a robot's messages (ROS 1 or ROS 2 bytes) and counts
and logs the ones that do not decode, so one bad message never stops a topic."""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from typing import Any

import zenoh

LOGGED = 10  # rejected messages logged per topic; the rest only counted


def decoded_samples(
    topic: str,
    decode: Callable[[bytes], Any],
    errors: Counter,
    log: logging.Logger,
    callback: Callable[[Any], None],
) -> Callable[[zenoh.Sample], None]:
    """``callback(msg)`` for each sample that ``decode`` accepts; ValueError counted in
    ``errors[topic]`` (the first :data:`LOGGED` logged)."""

    def on_sample(sample: zenoh.Sample) -> None:
        try:
            msg = decode(sample.payload.to_bytes())
        except ValueError as exc:
            errors[topic] += 1
            if errors[topic] <= LOGGED:
                log.warning("rejected a message on %s: %s", topic, exc)
            return
        callback(msg)

    return on_sample
