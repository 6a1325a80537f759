"""`teleop spy KEYEXPR`: print every message under a key expression, decoded, as JSON lines,
or with --rate a summary per key: message rate, largest gap between arrivals, and messages
lost (gaps in their ``seq`` numbers)."""

from __future__ import annotations

import argparse
import json
import queue
import signal
import sys
import time
from dataclasses import dataclass

from common.arguments import ArgumentParser
from common.codec import DecodeError, decode_any
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    key_expression,
    session_from_args,
)


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop spy",
        description=(
            "Subscribe to KEYEXPR (e.g. 'teleop/**') and print each message as one JSON line: "
            "key, schema and the decoded fields. Undecodable payloads are printed as errors."
        ),
    )
    ap.add_argument("keyexpr", type=key_expression, help="zenoh key expression")
    ap.add_argument("--count", type=int, default=0, help="stop after N messages (0: never)")
    ap.add_argument("--duration", type=float, default=0.0, metavar="S", help="stop after S s")
    ap.add_argument(
        "--rate",
        type=float,
        nargs="?",
        const=1.0,
        metavar="S",
        help="print rates and gaps per key every S s (default 1) instead of the messages",
    )
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


def render(key: str, encoding: str, payload: bytes) -> str:
    try:
        msg = decode_any(payload, encoding)
    except DecodeError as exc:
        return json.dumps(
            {"key": key, "encoding": encoding, "error": str(exc), "bytes": len(payload)}
        )
    return json.dumps({"key": key, "schema": msg.SCHEMA, **msg.model_dump(mode="json")})


@dataclass
class KeyStats:
    """Arrivals on one key over one reporting period (times in s, monotonic)."""

    schema: str = "?"
    count: int = 0
    first_s: float | None = None
    last_s: float | None = None
    max_gap_s: float = 0.0
    last_seq: int | None = None
    lost: int = 0
    errors: int = 0

    def add(self, t_s: float, schema: str, seq: int | None) -> None:
        if self.last_s is not None:
            self.max_gap_s = max(self.max_gap_s, t_s - self.last_s)
        self.first_s = t_s if self.first_s is None else self.first_s
        self.last_s = t_s
        self.count += 1
        self.schema = schema
        if seq is not None:
            if self.last_seq is not None and seq > self.last_seq + 1:
                self.lost += seq - self.last_seq - 1
            self.last_seq = seq


class RateReport:
    """Per-key statistics, reported and reset every period (``seq`` tracking carries over)."""

    def __init__(self) -> None:
        self.keys: dict[str, KeyStats] = {}

    def add(self, t_s: float, key: str, encoding: str, payload: bytes) -> None:
        stats = self.keys.setdefault(key, KeyStats())
        try:
            msg = decode_any(payload, encoding)
        except DecodeError:
            stats.errors += 1
            return
        stats.add(t_s, msg.SCHEMA, getattr(msg, "seq", None))

    def lines(self, period_s: float) -> list[str]:
        out = []
        for key in sorted(self.keys):
            st = self.keys[key]
            out.append(
                f"{key:<32} {st.schema:<14} {st.count / period_s:8.1f} Hz  "
                f"max gap {1000 * st.max_gap_s:7.1f} ms  lost {st.lost:5d}  bad {st.errors}"
            )
            self.keys[key] = KeyStats(schema=st.schema, last_seq=st.last_seq, last_s=st.last_s)
        return out


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    session = session_from_args(args)
    samples: queue.SimpleQueue = queue.SimpleQueue()
    sub = session.declare_subscriber(
        args.keyexpr,
        lambda s: samples.put(
            (time.monotonic(), str(s.key_expr), str(s.encoding), s.payload.to_bytes())
        ),
    )
    stopping = []
    signal.signal(signal.SIGINT, lambda *_: stopping.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(1))
    deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
    printed = 0
    report = RateReport()
    next_report = time.monotonic() + (args.rate or 0.0)
    try:
        while not stopping and time.monotonic() < deadline:
            if args.rate and time.monotonic() >= next_report:
                print(f"--- {time.strftime('%H:%M:%S')}", *report.lines(args.rate), sep="\n")
                sys.stdout.flush()
                next_report += args.rate
            try:
                t, *item = samples.get(timeout=0.1)
            except queue.Empty:
                continue
            if args.rate:
                report.add(t, *item)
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
