"""`teleop view`: a live view of one rig in Foxglove. Subscribes to the rig's keys like any
other tool and serves what `teleop.view.topics` makes of them on a Foxglove WebSocket server
(the Foxglove SDK), so Foxglove (app or browser) shows the SDH in 3D, the EMG traces, psi, the
decoder's mode, per-hop latencies and rates as they arrive."""

from __future__ import annotations

import argparse
import logging
import os
import queue
import signal
import sys
import time
from pathlib import Path

import foxglove
from foxglove import Context

from common.arguments import ArgumentParser
from common.codec import DecodeError, decode_any
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    keyspace_from_args,
    session_from_args,
)
from teleop.view.foxglove_sink import FoxgloveSink

log = logging.getLogger("teleop.view.view")
QUEUE_SAMPLES = 10_000  # samples waiting for the view; beyond it the oldest are dropped


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop view",
        description=(
            "Serve a live view of one rig (--rig) to Foxglove: the robot hand in 3D with its "
            "joint states and the object, every EMG channel, psi, the decoder's mode and "
            "classifier output, per-hop latency and rates. Open Foxglove, choose 'Open "
            "connection' > 'Foxglove WebSocket' and enter the URL this prints. Runs on any "
            "machine that reaches the router; the pipeline does not wait for it."
        ),
    )
    ap.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the WebSocket server listens on (0.0.0.0: reachable from other machines)",
    )
    ap.add_argument(
        "--port", type=int, default=8765, help="WebSocket port (0: any free port, printed)"
    )
    ap.add_argument("--duration", type=float, default=0.0, metavar="S", help="0: until Ctrl-C")
    ap.add_argument(
        "--snapshot",
        type=Path,
        metavar="PNG",
        help="on exit, draw a still of the view (hand, EMG, psi, mode, rates) into PNG",
    )
    ap.add_argument(
        "--nice",
        type=int,
        default=10,
        help="lower this process's CPU priority by N, so services on the same machine go first",
    )
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


class LiveView:
    """Zenoh samples of one rig in, Foxglove messages out: the WebSocket server starts at once,
    ``connect`` joins zenoh (waiting for the router as any tool does), ``step`` moves samples."""

    def __init__(self, args: argparse.Namespace) -> None:
        # pybullet (its banner) only once the command line is read
        from teleop.view.snapshot import ViewHistory
        from teleop.view.topics import TrafficView

        self.keys = keyspace_from_args(args)
        self.view = TrafficView()
        self.context = Context()
        self.server = foxglove.start_server(
            name=f"teleop view {self.keys.root}",
            host=args.host,
            port=args.port,
            context=self.context,
        )
        host = "127.0.0.1" if args.host in ("0.0.0.0", "::") else args.host
        self.url = f"ws://{host}:{self.server.port}"
        self.sink = FoxgloveSink(self.context)
        self.samples: queue.Queue = queue.Queue(maxsize=QUEUE_SAMPLES)
        self.dropped = self.bad = 0
        self.session = self.sub = None
        self.history = ViewHistory() if args.snapshot else None

    def connect(self, args: argparse.Namespace) -> None:
        self.session = session_from_args(args)
        self.sub = self.session.declare_subscriber(f"{self.keys.root}/**", self._on_sample)

    def _on_sample(self, s) -> None:
        item = (time.time_ns(), str(s.key_expr), str(s.encoding), s.payload.to_bytes())
        try:
            self.samples.put_nowait(item)
        except queue.Full:
            self.dropped += 1

    def step(self, timeout_s: float) -> None:
        try:
            t_ns, key, encoding, payload = self.samples.get(timeout=timeout_s)
        except queue.Empty:
            pass
        else:
            try:
                msg = decode_any(payload, encoding)
            except DecodeError as exc:
                self.bad += 1
                if self.bad in (1, 10) or self.bad % 1000 == 0:  # counted, logged sparingly
                    log.warning("%s: undecodable payload (%s), %d so far", key, exc, self.bad)
            else:
                for m in self.view.add(key, msg, t_ns):
                    self.sink.log(m)
                if self.history is not None:
                    self.history.add(msg, t_ns)
        for m in self.view.tick(time.time_ns()):
            self.sink.log(m)

    def close(self) -> None:
        if self.session is not None:
            self.sub.undeclare()
            self.session.close()
        self.server.stop()
        self.view.close()


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.snapshot and args.snapshot.suffix.lower() != ".png":
        parser.error(f"--snapshot {args.snapshot} should end in .png")
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    if args.nice:
        os.nice(args.nice)
    stop: list = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    try:
        live = LiveView(args)
    except (RuntimeError, OSError) as exc:
        raise SystemExit(
            f"teleop view: error: cannot serve on {args.host}:{args.port}: {exc}"
        ) from exc
    print(
        f"serving at {live.url}: in Foxglove, Open connection > Foxglove WebSocket > {live.url}",
        flush=True,
    )
    try:
        live.connect(args)
        print(f"viewing {live.keys.root}/**", flush=True)
        deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
        while not stop and time.monotonic() < deadline:
            live.step(0.1)
    finally:
        live.close()
    if args.snapshot:
        from teleop.view.hand import PosedHand
        from teleop.view.snapshot import render_snapshot

        hand = PosedHand()
        title = f"teleop view {live.keys.root}, {time.strftime('%Y-%m-%d %H:%M:%S')}"
        try:
            render_snapshot(live.history, hand, title, args.snapshot)
        except OSError as exc:
            raise SystemExit(f"teleop view: error: cannot write {args.snapshot}: {exc}") from exc
        finally:
            hand.close()
        print(f"wrote {args.snapshot}", flush=True)
    served = ", ".join(f"{t} {n}" for t, n in sorted(live.sink.counts.items()))
    print(f"view stopped: {live.dropped} samples dropped, {live.bad} undecodable; served {served}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
