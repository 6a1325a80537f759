"""`teleop record OUT.mcap [KEYEXPR...]`: record zenoh traffic to MCAP (opens in Foxglove)."""

from __future__ import annotations

import argparse
import queue
import signal
import sys
import time
from collections import Counter
from pathlib import Path

from common.arguments import ArgumentParser
from common.mcap_log import McapLog
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    key_expression,
    session_from_args,
)


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop record",
        description=(
            "Record every message under the key expressions (default 'teleop/**') to an MCAP "
            "file: one channel per key, JSON messages with a JSON schema per message type, so "
            "Foxglove and the mcap tools read it. Other payloads are kept as raw bytes. Stops "
            "on Ctrl-C or after --duration."
        ),
    )
    ap.add_argument("out", type=Path, help="file to write (.mcap)")
    ap.add_argument(
        "keyexprs",
        nargs="*",
        type=key_expression,
        default=["teleop/**"],
        metavar="KEYEXPR",
        help="key expressions to record",
    )
    ap.add_argument("--duration", type=float, default=0.0, metavar="S", help="0: until Ctrl-C")
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


def record(args: argparse.Namespace, stop: list) -> Counter:
    session = session_from_args(args)
    samples: queue.SimpleQueue = queue.SimpleQueue()

    def on_sample(s) -> None:
        samples.put((time.time_ns(), str(s.key_expr), str(s.encoding), s.payload.to_bytes()))

    subs = [session.declare_subscriber(k, on_sample) for k in args.keyexprs]
    log = McapLog(args.out, {"recorded_by": "teleop record", "keyexprs": ",".join(args.keyexprs)})
    counts: Counter = Counter()
    deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
    print(f"recording {', '.join(args.keyexprs)} to {args.out} (Ctrl-C to stop)", flush=True)
    try:
        while not stop and time.monotonic() < deadline:
            try:
                t, key, enc, payload = samples.get(timeout=0.1)
            except queue.Empty:
                continue
            log.write_sample(key, enc, payload, t)
            counts[key] += 1
    finally:
        for sub in subs:
            sub.undeclare()
        while not samples.empty():
            t, key, enc, payload = samples.get()
            log.write_sample(key, enc, payload, t)
            counts[key] += 1
        log.close()
        session.close()
    return counts


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.out.suffix.lower() != ".mcap":
        raise SystemExit(f"error: {args.out} should end in .mcap")
    stop: list = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    counts = record(args, stop)
    total = sum(counts.values())
    print(
        f"wrote {total} messages to {args.out}: "
        + ", ".join(f"{k} {n}" for k, n in sorted(counts.items()))
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
