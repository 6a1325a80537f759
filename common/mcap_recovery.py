"""What an unfinished MCAP file still holds: every record up to the last complete one.

A recorder killed, a laptop lid pulled or a disk filled leaves a file without its summary and
footer, often ending inside a chunk. The file is read from its start record by record (the
chunks decompressed and their CRCs checked) until the first record that cannot be read; every
schema, channel, metadata record and message before it is kept. The ``note`` says how much came
back and what was lost, e.g. "recovered 71.8 s of data (7,182 messages); the file ends inside a
record after byte 1,204,311 of 1,391,800 (the last 187,489 bytes lost)".
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC

RECORD_SIZE_LIMIT = 1 << 32  # bytes: a length above this is the garbage of a cut file
OPCODES = {
    0x01: "header", 0x03: "schema", 0x04: "channel", 0x05: "message", 0x06: "chunk",
    0x07: "message index", 0x09: "attachment", 0x0C: "metadata", 0x0F: "data end",
}  # fmt: skip


@dataclass
class Recovered:
    """The readable part of an MCAP file: schemas and channels by id, metadata records,
    messages in the file's order; ``complete`` when its footer was read."""

    path: Path
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: list[Metadata] = field(default_factory=list)
    messages: list[Message] = field(default_factory=list)
    complete: bool = False
    profile: str = ""  # the header's
    library: str = ""
    read_bytes: int = 0
    total_bytes: int = 0
    stopped_by: str = ""  # the record that could not be read, e.g. "a chunk"
    error: str = ""  # why: "cut short", a CRC mismatch ...

    @property
    def duration_s(self) -> float:
        """Log time s from the first to the last recovered message."""
        if not self.messages:
            return 0.0
        times = [m.log_time for m in self.messages]
        return (max(times) - min(times)) / 1e9

    @property
    def unreadable(self) -> str | None:
        """Why nothing in the file could be read (not even its header), or None."""
        if self.profile or self.messages:
            return None
        why = f": {self.error}" if self.error else ""
        return f"nothing could be read ({self.stopped_by or 'no records'}{why})"

    @property
    def note(self) -> str:
        """What came back and what was lost, for a person."""
        got = f"recovered {self.duration_s:.1f} s of data ({len(self.messages):,} messages)"
        if self.complete:
            return f"{got}; the file is complete"
        lost = self.total_bytes - self.read_bytes
        if lost <= 0:
            return f"{got}; the file ends after its last complete record (no summary, nothing lost)"
        return (
            f"{got}; the file ends inside {self.stopped_by} after byte {self.read_bytes:,} of "
            f"{self.total_bytes:,} ({self.error}: its last {lost:,} bytes lost)"
        )


def recover(path: str | Path) -> Recovered:
    """Every record of ``path`` up to the last complete one (see the module's docstring)."""
    path = Path(path)
    out = Recovered(path, total_bytes=path.stat().st_size)
    with path.open("rb") as fh:
        if fh.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
            out.stopped_by, out.error = "its start", "no MCAP magic: not an MCAP file"
            return out
        fh.seek(0)
        reader = StreamReader(fh, validate_crcs=True, record_size_limit=RECORD_SIZE_LIMIT)
        out.read_bytes = fh.tell()
        try:
            for record in reader.records:
                if isinstance(record, Schema):
                    out.schemas[record.id] = record
                elif isinstance(record, Channel):
                    out.channels[record.id] = record
                elif isinstance(record, Message):
                    out.messages.append(record)
                elif isinstance(record, Metadata):
                    out.metadata.append(record)
                elif isinstance(record, Header):
                    out.profile, out.library = record.profile, record.library
                elif isinstance(record, Footer):
                    out.complete = True
                if not isinstance(record, DataEnd):
                    out.read_bytes = fh.tell()
        except (McapError, ValueError, EOFError, struct.error, RuntimeError) as exc:
            fh.seek(out.read_bytes)
            head = fh.read(9)  # opcode, then the record's length
            name = OPCODES.get(head[0], "unknown record") if head else "nothing"
            out.stopped_by = f"{'an' if name[0] in 'aeiou' else 'a'} {name}"
            cut = len(head) < 9 or out.read_bytes + 9 + struct.unpack("<Q", head[1:])[0] > (
                out.total_bytes
            )
            out.error = "cut short" if cut else (str(exc) or repr(exc))
    if out.complete:
        out.read_bytes = out.total_bytes
    return out
