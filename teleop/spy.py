"""`teleop spy KEYEXPR`: print every message under a key expression, decoded, as JSON lines."""

from __future__ import annotations

import argparse
import json
import queue
import signal
import sys
import time

from common.codec import DecodeError, decode_any
from common.session import add_session_args, session_from_args


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop spy",
        description=(
            "Subscribe to KEYEXPR (e.g. 'teleop/**') and print each message as one JSON line: "
            "key, schema and the decoded fields. Undecodable payloads are printed as errors."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("keyexpr", help="zenoh key expression")
    ap.add_argument("--count", type=int, default=0, help="stop after N messages (0: never)")
    ap.add_argument("--duration", type=float, default=0.0, metavar="S", help="stop after S s")
    add_session_args(ap)
    return ap


def render(key: str, encoding: str, payload: bytes) -> str:
    try:
        msg = decode_any(payload, encoding)
    except DecodeError as exc:
        return json.dumps(
            {"key": key, "encoding": encoding, "error": str(exc), "bytes": len(payload)}
        )
    return json.dumps({"key": key, "schema": msg.SCHEMA, **msg.model_dump(mode="json")})


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    session = session_from_args(args)
    samples: queue.SimpleQueue = queue.SimpleQueue()
    sub = session.declare_subscriber(
        args.keyexpr,
        lambda s: samples.put((str(s.key_expr), str(s.encoding), s.payload.to_bytes())),
    )
    stopping = []
    signal.signal(signal.SIGINT, lambda *_: stopping.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(1))
    deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
    printed = 0
    try:
        while not stopping and time.monotonic() < deadline:
            try:
                item = samples.get(timeout=0.1)
            except queue.Empty:
                continue
            print(render(*item), flush=True)
            printed += 1
            if args.count and printed >= args.count:
                break
    except BrokenPipeError:
        pass
    finally:
        sub.undeclare()
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
