"""msgpack codec: payload = msgpack map, zenoh encoding = ``application/msgpack;<Schema>/<v>``."""

from __future__ import annotations

from typing import TypeVar

import msgpack
from pydantic import BaseModel, ValidationError

from common.messages import (
    WIRE_TYPES,
    CalibrationPrompt,
    EmgFrame,
    GestureLabel,
    GloveFrame,
    HandCommand,
    Message,
    RobotState,
    Status,
    SubspacePoint,
    TaskEvent,
    TrackerPose,
)

BASE_ENCODING = "application/msgpack"
M = TypeVar("M", bound=Message)

_BY_NAME: dict[str, type[Message]] = {cls.SCHEMA: cls for cls in WIRE_TYPES}
# encodings already found valid (each schema's supported versions), looked up before parsing;
# bounded, since a peer may spell a valid one in many ways ("EmgFrame/02")
_KNOWN_ENCODINGS: dict[str, type[Message]] = {}
_MAX_KNOWN_ENCODINGS = 256
# the message type of each topic of the key space (common/keys.py, docs/architecture.md)
TOPIC_SCHEMAS: dict[str, type[Message]] = {
    "emg": EmgFrame,
    "glove": GloveFrame,
    "tracker": TrackerPose,
    "subspace": SubspacePoint,
    "command": HandCommand,
    "state": RobotState,
    "calibration": CalibrationPrompt,
    "gesture": GestureLabel,
    "task": TaskEvent,
}


def schema_for_key(key: str) -> type[Message] | None:
    """The message type published on a key, from its topic (``.../<topic>`` or
    ``.../status/<service>``); None for keys outside the key space."""
    parts = str(key).split("/")
    if len(parts) >= 2 and parts[-2] == "status":
        return Status
    return TOPIC_SCHEMAS.get(parts[-1])


class DecodeError(ValueError):
    """A payload that is not a valid message of the expected schema."""


def encoding_of(cls: type[Message]) -> str:
    """The zenoh encoding string of a message type."""
    return f"{BASE_ENCODING};{cls.SCHEMA}/{cls.VERSION}"


def encode(msg: Message) -> bytes:
    """Serialise a message to msgpack bytes: the map of its fields, in their order, nested
    messages as maps (the bytes of ``packb(msg.model_dump())``, without building that dict
    first: a validated message's fields are plain Python values)."""
    return msgpack.packb(msg.__dict__, use_bin_type=True, default=_fields_of)


def _fields_of(value: object) -> dict:
    """msgpack's hook for what it cannot pack itself: a nested message as its fields."""
    if isinstance(value, BaseModel):
        return value.__dict__
    raise TypeError(f"cannot encode a {type(value).__name__} in a message")


def parse_encoding(encoding: str) -> tuple[str, int]:
    """Split ``application/msgpack;EmgFrame/1`` into ("EmgFrame", 1)."""
    base, _, schema = encoding.partition(";")
    if base != BASE_ENCODING or not schema:
        raise DecodeError(f"encoding {encoding!r} is not {BASE_ENCODING};<Schema>/<version>")
    name, _, version = schema.rpartition("/")
    if not name or not version.isdigit():
        raise DecodeError(f"encoding {encoding!r} has no <Schema>/<version> part")
    return name, int(version)


def schema_for(encoding: str) -> type[Message]:
    """The message type named by an encoding string."""
    cls = _KNOWN_ENCODINGS.get(encoding)
    if cls is not None:
        return cls
    name, version = parse_encoding(encoding)
    cls = _BY_NAME.get(name)
    if cls is None:
        raise DecodeError(f"unknown schema {name!r} (known: {', '.join(sorted(_BY_NAME))})")
    oldest = cls.MIN_VERSION
    if not oldest <= version <= cls.VERSION:
        supported = f"{oldest}-{cls.VERSION}" if oldest < cls.VERSION else str(cls.VERSION)
        raise DecodeError(f"schema {name} version {version} is not supported (need {supported})")
    if len(_KNOWN_ENCODINGS) < _MAX_KNOWN_ENCODINGS:
        _KNOWN_ENCODINGS[encoding] = cls
    return cls


def decode(payload: bytes, encoding: str, expected: type[M]) -> M:
    """Decode and validate a payload; raise DecodeError saying what is wrong."""
    cls = schema_for(encoding)
    if cls is not expected:
        raise DecodeError(f"expected {expected.SCHEMA}, got {cls.SCHEMA}")
    return decode_as(payload, expected)


def decode_as(payload: bytes, cls: type[M]) -> M:
    """Decode msgpack bytes as ``cls`` without looking at an encoding. Types are checked
    strictly (no "5" for 5, no 2.0 for a count); a payload over ``cls.MAX_BYTES`` is refused
    before it is unpacked."""
    if len(payload) > cls.MAX_BYTES:
        raise DecodeError(
            f"{cls.SCHEMA}: payload of {len(payload)} bytes, more than {cls.MAX_BYTES} allowed"
        )
    try:
        data = msgpack.unpackb(payload, raw=False, strict_map_key=True)
    except (ValueError, msgpack.UnpackException) as exc:
        raise DecodeError(f"{cls.SCHEMA}: payload is not msgpack ({exc})") from exc
    if not isinstance(data, dict):
        raise DecodeError(f"{cls.SCHEMA}: payload is a {type(data).__name__}, not a map")
    try:
        # model_validate's own core, without its wrapper: one layer less per message
        return cls.__pydantic_validator__.validate_python(data, strict=True)
    except ValidationError as exc:
        first = exc.errors(include_url=False, include_context=False, include_input=False)[0]
        where = ".".join(str(p) for p in first["loc"]) or "message"
        raise DecodeError(
            f"{cls.SCHEMA}: {where}: {first['msg']} ({exc.error_count()} error(s))"
        ) from exc


def decode_any(payload: bytes, encoding: str) -> Message:
    """Decode a payload whose type is named by its encoding (for generic tools)."""
    return decode_as(payload, schema_for(encoding))
