"""The zenoh key space (docs/architecture.md): ``<prefix>/<rig>/<topic>``."""

from __future__ import annotations

import re
from dataclasses import dataclass

_SEGMENT = re.compile(r"^[A-Za-z0-9_.\-]+$")

TOPICS = (
    "emg",
    "glove",
    "tracker",
    "subspace",
    "command",
    "state",
    "calibration",
    "gesture",
    "task",
)


def _check_segment(what: str, value: str) -> str:
    if not _SEGMENT.match(value):
        raise ValueError(
            f"{what} {value!r} is not a valid key segment: use letters, digits, '_', '-' or '.'"
            " (no '/', '*', '$' or spaces)"
        )
    return value


@dataclass(frozen=True)
class KeySpace:
    """Keys of one rig. ``prefix`` may hold several segments (``lab/teleop``)."""

    prefix: str = "teleop"
    rig: str = "rig0"

    def __post_init__(self) -> None:
        for part in self.prefix.split("/"):
            _check_segment("prefix segment", part)
        _check_segment("rig id", self.rig)

    @property
    def root(self) -> str:
        return f"{self.prefix}/{self.rig}"

    def topic(self, name: str) -> str:
        if name not in TOPICS:
            raise ValueError(f"unknown topic {name!r}; known: {', '.join(TOPICS)}")
        return f"{self.root}/{name}"

    @property
    def emg(self) -> str:
        return self.topic("emg")

    @property
    def glove(self) -> str:
        return self.topic("glove")

    @property
    def tracker(self) -> str:
        return self.topic("tracker")

    @property
    def subspace(self) -> str:
        return self.topic("subspace")

    @property
    def command(self) -> str:
        return self.topic("command")

    @property
    def state(self) -> str:
        return self.topic("state")

    @property
    def calibration(self) -> str:
        return self.topic("calibration")

    @property
    def gesture(self) -> str:
        return self.topic("gesture")

    @property
    def task(self) -> str:
        return self.topic("task")

    def status(self, service: str) -> str:
        return f"{self.root}/status/{_check_segment('service', service)}"

    def alive(self, service: str, instance: str) -> str:
        return (
            f"{self.root}/alive/{_check_segment('service', service)}/"
            f"{_check_segment('instance', instance)}"
        )

    def alive_of(self, service: str | None = None) -> str:
        """Key expression of the liveliness tokens of every instance of ``service`` on the rig
        (of every service when None)."""
        if service is None:
            return f"{self.root}/alive/**"
        return f"{self.root}/alive/{_check_segment('service', service)}/*"

    def of_every_rig(self, tail: str) -> str:
        """Key expression of ``tail`` on every rig under this prefix: a topic
        (``teleop/*/task``), ``status/*`` (every heartbeat) or ``alive/**`` (every token)."""
        if tail not in ("status/*", "alive/**"):
            self.topic(tail)  # a known topic
        return f"{self.prefix}/*/{tail}"

    def takeover(self, service: str) -> str:
        """Queryable of every running ``service`` of the rig: a query asks it to stop."""
        return f"{self.root}/takeover/{_check_segment('service', service)}"

    @property
    def everything(self) -> str:
        return f"{self.root}/**"


def split_key(key: str) -> tuple[str, str] | None:
    """``(rig, tail)`` of a key ``<prefix>/<rig>/<topic>[/...]`` (the prefix may have several
    segments); None for a key outside that space."""
    parts = key.split("/")
    for i in range(1, len(parts) - 1):
        if parts[i + 1] in TOPICS or parts[i + 1] == "status":
            return parts[i], "/".join(parts[i + 1 :])
    return None
