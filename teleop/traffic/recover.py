"""`teleop recover IN.mcap OUT.mcap`: a clean, indexed copy of an unfinished recording.

A recording whose recorder was killed, whose disk filled or whose USB stick was pulled has no
summary and often ends inside a chunk. Every reader of recordings already reads such a file up
to its last complete record (and says so); this writes what it holds as a finished file
(schemas, channels, metadata and every message, in log-time order, with a summary and an
index), which any MCAP tool opens.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mcap.writer import CompressionType, Writer

from common.arguments import ArgumentParser
from common.mcap_recovery import Recovered, recover


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop recover",
        description=__doc__.split("\n\n")[0].split(": ", 1)[1],
        epilog="example: teleop recover session.mcap session_recovered.mcap",
    )
    ap.add_argument("input", type=Path, help="the unfinished (or any) MCAP file")
    ap.add_argument("output", type=Path, help="the clean copy to write")
    ap.add_argument("--force", action="store_true", help="overwrite OUTPUT if it exists")
    return ap


def write_copy(found: Recovered, out: Path) -> int:
    """Write ``found`` as a finished, LZ4-chunked, indexed MCAP file; returns messages written."""
    with out.open("wb") as fh:
        writer = Writer(fh, compression=CompressionType.LZ4)
        writer.start(profile=found.profile, library=found.library or "emg-subspace-teleop")
        for record in found.metadata:
            writer.add_metadata(record.name, dict(record.metadata))
        schema_ids = {
            sid: writer.register_schema(s.name, s.encoding, s.data)
            for sid, s in found.schemas.items()
        }
        channel_ids = {
            cid: writer.register_channel(
                c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0), dict(c.metadata)
            )
            for cid, c in found.channels.items()
        }
        written = 0
        for m in sorted(found.messages, key=lambda m: m.log_time):
            if m.channel_id in channel_ids:
                writer.add_message(
                    channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence
                )
                written += 1
        writer.finish()
    return written


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if not args.input.is_file():
        raise SystemExit(f"error: {args.input} does not exist")
    if args.output.resolve() == args.input.resolve():
        raise SystemExit("error: OUTPUT must be another file than INPUT (INPUT is kept as it is)")
    if args.output.exists() and not args.force:
        raise SystemExit(f"error: {args.output} exists (--force overwrites it)")
    found = recover(args.input)
    if found.unreadable:
        raise SystemExit(f"error: {args.input}: {found.unreadable}")
    print(f"{args.input}: {found.note}")
    try:
        written = write_copy(found, args.output)
    except OSError as exc:
        raise SystemExit(f"error: cannot write {args.output}: {exc}") from exc
    print(f"wrote {args.output}: {written:,} messages on {len(found.channels)} channels, indexed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
