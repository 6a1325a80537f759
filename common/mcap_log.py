"""MCAP files of zenoh traffic: one channel per key, JSON messages with a JSON schema per
message type, so Foxglove (or any MCAP tool) opens them. Payloads of other encodings are kept
as raw bytes on a channel whose message encoding is the zenoh encoding.

``log_time`` is when the sample was received (or, for synthetic sessions, its source time),
``publish_time`` the message's own ``published_ns`` when it has one.

A file may also hold derived channels (``write_derived``: e.g. Foxglove's well-known schemas
made from the traffic by `teleop record`); their channel metadata says ``derived``, and
``read_mcap`` leaves them out, so a replay publishes only the traffic.
"""

from __future__ import annotations

import json
import struct
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel
from mcap.records import Message as McapMessage
from mcap.summary import Summary

from common.codec import BASE_ENCODING, DecodeError, decode_any, encode, encoding_of, schema_for
from common.mcap_file import DERIVED, ZENOH_ENCODING, McapFile, McapWriteError
from common.mcap_recovery import recover
from common.mcap_ros2 import ZENOH_KEY, raw_payload
from common.messages import Message

PROFILE = "teleop"
JSON = "json"


class McapLogError(ValueError):
    """An MCAP file that cannot be read; the message says why."""


class McapLog:
    """Writes zenoh samples (or messages) to an MCAP file."""

    def __init__(self, path: str | Path, metadata: dict[str, str] | None = None) -> None:
        self._file = McapFile(path, PROFILE, metadata)
        self.path = self._file.path
        self._w = self._file.writer
        self._schemas: dict[str, int] = {}
        self._derived_schemas: dict[tuple[str, str, bytes], int] = {}
        self._channels: dict[tuple[str, str], int] = {}

    def _schema(self, cls: type[Message]) -> int:
        name = f"{cls.SCHEMA}/{cls.VERSION}"
        if name not in self._schemas:
            data = json.dumps(cls.model_json_schema()).encode()
            self._schemas[name] = self._w.register_schema(cls.SCHEMA, "jsonschema", data)
        return self._schemas[name]

    def _channel(self, key: str, encoding: str, schema_id: int) -> int:
        msg_enc = JSON if schema_id else encoding
        if (key, msg_enc) not in self._channels:
            cid = self._w.register_channel(key, msg_enc, schema_id, {ZENOH_ENCODING: encoding})
            self._channels[(key, msg_enc)] = cid
        return self._channels[(key, msg_enc)]

    def write_message(self, key: str, msg: Message, log_time_ns: int) -> None:
        cid = self._channel(key, encoding_of(type(msg)), self._schema(type(msg)))
        publish = getattr(msg, "published_ns", log_time_ns)
        self._add(cid, log_time_ns, msg.model_dump_json().encode(), publish)

    def write_sample(
        self, key: str, encoding: str, payload: bytes, log_time_ns: int
    ) -> Message | None:
        """A raw zenoh sample: decoded into JSON when it is one of ours (returned), else kept
        as bytes (None returned)."""
        try:
            msg = decode_any(payload, encoding)
        except DecodeError:
            self._add(
                self._channel(key, encoding or "application/octet-stream", 0),
                log_time_ns,
                payload,
                log_time_ns,
            )
            return None
        self.write_message(key, msg, log_time_ns)
        return msg

    def write_derived(
        self,
        topic: str,
        schema: tuple[str, str, bytes],
        message_encoding: str,
        data: bytes,
        log_time_ns: int,
        made_by: str,
    ) -> None:
        """A message made from the traffic (``schema``: name, encoding, definition bytes) on
        its own channel, marked ``derived`` = ``made_by``."""
        sid = self._derived_schemas.get(schema)
        if sid is None:
            sid = self._w.register_schema(*schema)
            self._derived_schemas[schema] = sid
        cid = self._channels.get((topic, message_encoding))
        if cid is None:
            cid = self._w.register_channel(topic, message_encoding, sid, {DERIVED: made_by})
            self._channels[(topic, message_encoding)] = cid
        self._add(cid, log_time_ns, data, log_time_ns)

    @property
    def failed(self) -> McapWriteError | None:
        """Why writing stopped (a full disk ...), or None while it works."""
        return self._file.failed

    @property
    def count(self) -> int:
        """Messages written so far."""
        return self._file.count

    def _add(self, cid: int, log_time: int, data: bytes, publish_time: int) -> None:
        self._file.add(cid, log_time, data, publish_time)

    def close(self) -> None:
        self._file.close()


@dataclass(frozen=True)
class Logged:
    key: str
    log_time_ns: int
    encoding: str  # zenoh encoding to republish with
    payload: bytes  # msgpack for our messages, else the raw bytes
    message: Message | None


def warn(text: str) -> None:
    """A notice for the person running the command, on stderr."""
    print(f"warning: {text}", file=sys.stderr, flush=True)


def read_mcap(
    path: str | Path,
    topics: list[str] | None = None,
    payloads: bool = True,
    log_time_order: bool = True,
    notice: Callable[[str], None] = warn,
) -> Iterator[Logged]:
    """Messages of a file in log-time order (or in the file's order, each channel still in
    its own order, when ``log_time_order`` is False: faster); our JSON messages come back
    validated, with their msgpack payload for republishing unless ``payloads`` is False (then
    b""). An unfinished file (no summary: its recorder killed, its disk full) is read up to its
    last complete record, and ``notice`` is told what came back and what was lost."""
    path = Path(path)
    if not path.is_file():
        raise McapLogError(f"MCAP file {path} does not exist")
    with path.open("rb") as fh:
        try:
            reader = make_reader(fh)
            summary = _summary(reader)
            if summary is None:
                records = _recovered(path, topics, log_time_order, notice)
            else:
                records = (
                    (channel, m)
                    for _, channel, m in reader.iter_messages(
                        topics=topics, log_time_order=log_time_order
                    )
                )
            for channel, m in records:
                if DERIVED not in channel.metadata:
                    yield _logged(channel, m, payloads)
        except (McapError, ValueError, DecodeError, EOFError, struct.error) as exc:
            raise McapLogError(f"{path} is not a readable MCAP file: {exc}") from exc


def _summary(reader) -> Summary | None:
    """The file's summary, or None when it has none (an unfinished file)."""
    try:
        return reader.get_summary()
    except (McapError, ValueError, EOFError, struct.error):
        return None


def _recovered(
    path: Path, topics: list[str] | None, log_time_order: bool, notice: Callable[[str], None]
) -> Iterator[tuple[Channel, McapMessage]]:
    """(channel, message) of an unfinished file's readable part, with the notice."""
    found = recover(path)
    if found.unreadable:
        raise McapLogError(f"{path} is not a readable MCAP file: {found.unreadable}")
    notice(f"{path}: {found.note}")
    messages = found.messages
    if log_time_order:
        messages = sorted(messages, key=lambda m: m.log_time)
    for m in messages:
        channel = found.channels.get(m.channel_id)
        if channel is not None and (topics is None or channel.topic in topics):
            yield channel, m


def _logged(channel: Channel, m: McapMessage, payloads: bool) -> Logged:
    if channel.message_encoding == "cdr" and ZENOH_KEY in channel.metadata:
        return _from_ros2(channel.metadata, m.log_time, m.data, payloads)
    encoding = channel.metadata.get(ZENOH_ENCODING, channel.message_encoding)
    if channel.message_encoding == JSON and encoding.startswith(BASE_ENCODING):
        cls = schema_for(encoding)
        msg = cls.model_validate_json(m.data)
        # older versions come back upgraded, with the current encoding
        payload = encode(msg) if payloads else b""
        return Logged(channel.topic, m.log_time, encoding_of(cls), payload, msg)
    return Logged(channel.topic, m.log_time, encoding, bytes(m.data), None)


def _from_ros2(metadata: dict[str, str], log_time_ns: int, cdr: bytes, payloads: bool) -> Logged:
    """A sample a ROS 2 profile file carries as UInt8MultiArray (common/mcap_ros2.py)."""
    key, encoding = metadata[ZENOH_KEY], metadata.get(ZENOH_ENCODING, "")
    payload = raw_payload(cdr)
    msg = None
    if encoding.startswith(BASE_ENCODING):
        msg = decode_any(payload, encoding)
        encoding, payload = encoding_of(type(msg)), encode(msg) if payloads else b""
    return Logged(key, log_time_ns, encoding, payload if payloads or msg is None else b"", msg)


def read_metadata(path: str | Path) -> dict[str, str]:
    """The project's metadata record of a file (of its readable part when unfinished)."""
    with Path(path).open("rb") as fh:
        try:
            reader = make_reader(fh)
            if _summary(reader) is None:
                records = recover(path).metadata
            else:
                records = list(reader.iter_metadata())
        except (McapError, ValueError, EOFError, struct.error) as exc:
            raise McapLogError(f"{path} is not a readable MCAP file: {exc}") from exc
    for record in records:
        if record.name == "teleop":
            return dict(record.metadata)
    return {}
