"""`teleop replay IN.mcap`: play recorded traffic back onto zenoh with its original timing;
`teleop replay FILE.mat` (or .csv): a recording through the whole pipeline on this machine
(teleop/traffic/recording_replay.py)."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

import zenoh

from common.arguments import ArgumentParser
from common.mcap_log import McapLogError, read_mcap
from common.recording_files import add_reading_args
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    key_expression,
    session_from_args,
)

NINAPRO_TRAIN = (1, 3, 4, 6, 8, 9, 10)  # the database's usual split
NINAPRO_TEST = (2, 5, 7)


def add_recording_args(ap: argparse.ArgumentParser) -> None:
    """The options of a recording's replay through the pipeline."""
    g = ap.add_argument_group("a .mat or CSV recording: through the live pipeline on this machine")
    g.add_argument("--method", default="pca", help="the decoder method to train and run")
    g.add_argument("--model", type=Path, help="a model to run instead of training one")
    g.add_argument(
        "--train-reps",
        default=",".join(map(str, NINAPRO_TRAIN)),
        help="repetitions to train on (NinaPro's usual split)",
    )
    g.add_argument(
        "--reps",
        default=",".join(map(str, NINAPRO_TEST)),
        help="repetitions to replay (all of the file when it has none)",
    )
    g.add_argument("--out", type=Path, default=Path("replay_out"), help="output folder")
    g.add_argument("--port", type=int, default=7447, help="router port on 127.0.0.1")
    g.add_argument("--human", default="human_cyberglove22", help="human hand model of the glove")


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop replay",
        description=(
            "Publish the messages of an MCAP file (from `teleop record`) on their original keys, "
            "spaced as they were received. Use --only to replay some keys, e.g. only the EMG "
            "into a new decoder. A NinaPro .mat or CSV recording instead runs through the "
            "whole pipeline on this machine (router, robot_bridge, mapper, decoder, a replay "
            "source at the file's rate), trained on --train-reps and replaying --reps, and "
            "reports the decoded hand against the glove's (replay_summary.json, replay.png)."
        ),
    )
    ap.add_argument("file", type=Path, help="MCAP file, or a .mat / CSV recording")
    ap.add_argument(
        "--only",
        action="append",
        type=key_expression,
        metavar="KEYEXPR",
        help="replay keys matching this",
    )
    ap.add_argument("--speed", type=float, default=1.0, help="N times real time; 0: no waiting")
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    add_recording_args(ap)
    add_reading_args(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.speed < 0:
        raise SystemExit("error: --speed must not be negative")
    if args.file.suffix.lower() != ".mcap":
        if not args.file.exists():
            raise SystemExit(f"error: recording {args.file} does not exist")
        from teleop.traffic.recording_replay import (
            main as through_pipeline,  # sklearn, pybullet later
        )

        return through_pipeline(args)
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
