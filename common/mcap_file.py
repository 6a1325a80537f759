"""An MCAP file being written, as both of the project's profiles write one (common/mcap_log.py,
common/mcap_ros2.py): LZ4 chunks, the project's metadata record, a sequence number per
channel; and the channel metadata keys they share."""

from __future__ import annotations

from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer

ZENOH_ENCODING = "zenoh_encoding"  # channel metadata: the zenoh encoding of the traffic
DERIVED = "derived"  # channel metadata key of a channel made from the traffic, not recorded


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
        self._seq: dict[int, int] = {}
        self.count = 0

    def add(self, cid: int, log_time_ns: int, data: bytes, publish_time_ns: int) -> None:
        seq = self._seq.get(cid, 0)
        self._seq[cid] = seq + 1
        self.writer.add_message(cid, log_time_ns, data, publish_time_ns, sequence=seq)
        self.count += 1

    def close(self) -> None:
        self.writer.finish()
        self._fh.close()
