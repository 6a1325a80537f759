"""`teleop replay IN.mcap`: play recorded traffic back onto zenoh with its original timing."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

import zenoh

from common.arguments import ArgumentParser
from common.mcap_log import McapLogError, read_mcap
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    key_expression,
    session_from_args,
)


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop replay",
        description=(
            "Publish the messages of an MCAP file (from `teleop record`) on their original keys, "
            "spaced as they were received. Use --only to replay some keys, e.g. only the EMG "
            "into a new decoder."
        ),
    )
    ap.add_argument("file", type=Path, help="MCAP file")
    ap.add_argument(
        "--only",
        action="append",
        type=key_expression,
        metavar="KEYEXPR",
        help="replay keys matching this",
    )
    ap.add_argument("--speed", type=float, default=1.0, help="N times real time; 0: no waiting")
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.speed < 0:
        raise SystemExit("error: --speed must not be negative")
    only = [zenoh.KeyExpr(k) for k in args.only or []]
    try:
        items = [
            i
            for i in read_mcap(args.file)
            if not only or any(k.intersects(zenoh.KeyExpr(i.key)) for k in only)
        ]
    except McapLogError as exc:
        raise SystemExit(f"error: {exc}") from exc
    if not items:
        raise SystemExit(f"error: {args.file} has no messages to replay")
    session = session_from_args(args)
    stop: list = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    publishers: dict[tuple[str, str], zenoh.Publisher] = {}
    time.sleep(0.5)  # let subscribers' routes settle before the first sample
    start, first = time.monotonic(), items[0].log_time_ns
    sent = 0
    for item in items:
        if stop:
            break
        if args.speed > 0:
            due = start + (item.log_time_ns - first) / 1e9 / args.speed
            if (wait := due - time.monotonic()) > 0:
                time.sleep(wait)
        pub = publishers.get((item.key, item.encoding))
        if pub is None:
            pub = session.declare_publisher(
                item.key,
                encoding=zenoh.Encoding(item.encoding),
                congestion_control=zenoh.CongestionControl.BLOCK,
            )
            publishers[(item.key, item.encoding)] = pub
        pub.put(item.payload)
        sent += 1
    time.sleep(0.2)
    session.close()
    print(f"replayed {sent} of {len(items)} messages from {args.file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
