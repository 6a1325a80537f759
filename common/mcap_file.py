"""An MCAP file being written, as both of the project's profiles write one (common/mcap_log.py,
common/mcap_ros2.py): LZ4 chunks, the project's metadata record, a sequence number per
channel; and the channel metadata keys they share.

Each chunk holds at most :data:`CHUNK_S` of log time and is handed to the operating system as
soon as it closes, so a recorder killed at any moment loses at most that last second: the
rest reads back (common/mcap_recovery.py, `teleop recover`)."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer

ZENOH_ENCODING = "zenoh_encoding"  # channel metadata: the zenoh encoding of the traffic
DERIVED = "derived"  # channel metadata key of a channel made from the traffic, not recorded
CHUNK_S = 1.0  # log time s a chunk spans at most before it is written out


class McapWriteError(OSError):
    """Writing the file failed (a full disk, an I/O error, a removed medium); what is on disk
    still reads up to its last complete chunk. The message says so, for a person."""


class McapFile:
    """``writer`` registers schemas and channels; ``add`` numbers each channel's messages."""

    def __init__(self, path: str | Path, profile: str, metadata: dict[str, str] | None) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh: IO[bytes] = self.path.open("wb")
        self.writer = Writer(self._fh, compression=CompressionType.LZ4)
        self.writer.start(profile=profile, library="emg-subspace-teleop")
        if metadata:
            self.writer.add_metadata("teleop", {k: str(v) for k, v in metadata.items()})
        self._fh.flush()  # a file killed before its first chunk still says what it was
        self._seq: dict[int, int] = {}
        self._chunk_start_ns: int | None = None
        self.count = 0
        self.failed: McapWriteError | None = None

    def add(self, cid: int, log_time_ns: int, data: bytes, publish_time_ns: int) -> None:
        """One message; McapWriteError once writing fails (then every later call too)."""
        if self.failed:
            raise self.failed
        seq = self._seq.get(cid, 0)
        self._seq[cid] = seq + 1
        try:
            self.writer.add_message(cid, log_time_ns, data, publish_time_ns, sequence=seq)
            if self._chunk_start_ns is None:
                self._chunk_start_ns = log_time_ns
            elif abs(log_time_ns - self._chunk_start_ns) >= CHUNK_S * 1e9:
                self.writer.flush()  # the chunk closed and written through to the file
                self._chunk_start_ns = None
        except OSError as exc:
            raise self._fail(exc) from exc
        self.count += 1

    def close(self) -> None:
        """Finish the file (its summary and index); nothing more after a failed write."""
        if self.failed:
            return
        try:
            self.writer.finish()
            self._fh.close()
        except OSError as exc:
            raise self._fail(exc) from exc

    def _fail(self, exc: OSError) -> McapWriteError:
        """Stop writing: the file keeps what reached the disk."""
        self.failed = McapWriteError(
            exc.errno,
            f"writing {self.path} failed ({exc.strerror or exc}) after {self.count:,} "
            "messages: recording stopped; the file reads up to its last complete chunk "
            f"(`teleop recover {self.path} CLEAN.mcap` writes a finished copy)",
        )
        with contextlib.suppress(OSError):  # its buffer cannot be written either
            self._fh.close()
        return self.failed
