"""`teleop record OUT.mcap [KEYEXPR...]`: record zenoh traffic to MCAP (opens in Foxglove):
every sample as it came, and beside it what `teleop view` shows live (Foxglove's well-known
schemas: the hand's joint states, transforms and scene, a plottable series per EMG channel,
psi, latency, rates, log), on channels `teleop replay` leaves out."""

from __future__ import annotations

import argparse
import queue
import signal
import sys
import time
from collections import Counter
from pathlib import Path

from common.arguments import ArgumentParser
from common.codec import DecodeError, decode_any
from common.mcap_file import McapWriteError
from common.mcap_log import McapLog
from common.mcap_ros2 import Ros2McapLog
from common.session import (
    TOOL_CONNECT_TIMEOUT_S,
    add_session_args,
    key_expression,
    session_from_args,
)
from teleop.traffic.ros2_topics import ros2_messages


def write_view(log: McapLog, m) -> None:
    """A ``teleop.view.topics.ViewMessage`` onto its derived channel."""
    schema = (m.schema_name, m.schema_encoding, m.schema_data)
    log.write_derived(m.topic, schema, m.message_encoding, m.data, m.log_time_ns, "teleop view")


class FoxgloveRecording:
    """The default profile: the traffic as JSON (common/mcap_log.py) and the view's topics."""

    def __init__(self, path: Path, metadata: dict[str, str], raw: bool) -> None:
        from teleop.view.topics import TrafficView  # pybullet: loaded only when it is used

        self.log = McapLog(path, metadata)
        self.view = None if raw else TrafficView()

    def write(self, t_ns: int, key: str, encoding: str, payload: bytes) -> None:
        msg = self.log.write_sample(key, encoding, payload, t_ns)
        if self.view is not None and msg is not None:
            for m in self.view.add(key, msg, t_ns) + self.view.tick(t_ns):
                write_view(self.log, m)

    def close(self) -> None:
        self.log.close()
        if self.view is not None:
            self.view.close()


class Ros2Recording:
    """``--profile ros2``: CDR everywhere (common/mcap_ros2.py), standard ROS 2 messages made
    from the traffic (teleop/traffic/ros2_topics.py)."""

    def __init__(self, path: Path, metadata: dict[str, str], raw: bool) -> None:
        self.log = Ros2McapLog(path, metadata)
        self.raw = raw

    def write(self, t_ns: int, key: str, encoding: str, payload: bytes) -> None:
        self.log.write_sample(key, encoding, payload, t_ns)
        if self.raw:
            return
        try:
            msg = decode_any(payload, encoding)
        except DecodeError:
            return
        for m in ros2_messages(key, msg, t_ns):
            self.log.write(m, "teleop record")

    def close(self) -> None:
        self.log.close()


PROFILES = {"foxglove": FoxgloveRecording, "ros2": Ros2Recording}


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop record",
        description=(
            "Record every message under the key expressions (default 'teleop/**') to an MCAP "
            "file: one channel per key, JSON messages with a JSON schema per message type; "
            "other payloads are kept as raw bytes. Beside them, unless --raw, the topics of "
            "`teleop view` (/tf, /<rig>/scene, /<rig>/hand/joint_states, /<rig>/emg, "
            "/<rig>/psi, /<rig>/latency, /log...), so Foxglove shows the hand in 3D and plots "
            "every signal without set-up. With --profile ros2 every channel is a ROS 2 message "
            "(sensor_msgs/JointState, geometry_msgs/PoseStamped, ...; the traffic as "
            "std_msgs/UInt8MultiArray), so `ros2 bag info` and `ros2 bag play` read the file. "
            "`teleop replay` reads both. Stops on Ctrl-C or after --duration."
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
    ap.add_argument(
        "--profile",
        choices=sorted(PROFILES),
        default="foxglove",
        help="foxglove: JSON traffic and Foxglove's schemas; ros2: ROS 2 messages (CDR)",
    )
    ap.add_argument("--raw", action="store_true", help="only the traffic, no topics made from it")
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


def record(args: argparse.Namespace, stop: list) -> tuple[Counter, McapWriteError | None]:
    """Record until ``stop`` or --duration; the counts per key, and the write failure that
    ended it early (a full disk ...) or None."""
    session = session_from_args(args)
    samples: queue.SimpleQueue = queue.SimpleQueue()

    def on_sample(s) -> None:
        samples.put((time.time_ns(), str(s.key_expr), str(s.encoding), s.payload.to_bytes()))

    subs = [session.declare_subscriber(k, on_sample) for k in args.keyexprs]
    metadata = {"recorded_by": "teleop record", "keyexprs": ",".join(args.keyexprs)}
    recording = PROFILES[args.profile](args.out, metadata, args.raw)
    counts: Counter = Counter()

    def write(t: int, key: str, enc: str, payload: bytes) -> None:
        recording.write(t, key, enc, payload)
        counts[key] += 1

    deadline = time.monotonic() + args.duration if args.duration > 0 else float("inf")
    print(f"recording {', '.join(args.keyexprs)} to {args.out} (Ctrl-C to stop)", flush=True)
    failed: McapWriteError | None = None
    try:
        while not stop and time.monotonic() < deadline:
            try:
                item = samples.get(timeout=0.1)
            except queue.Empty:
                continue
            write(*item)
        for sub in subs:
            sub.undeclare()
        while not samples.empty():
            write(*samples.get())
        recording.close()
    except McapWriteError as exc:
        failed = exc
        recording.close()  # what can still be closed: the file keeps what is on disk
    finally:
        session.close()
    return counts, failed


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.out.suffix.lower() != ".mcap":
        raise SystemExit(f"error: {args.out} should end in .mcap")
    stop: list = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    counts, failed = record(args, stop)
    total = sum(counts.values())
    print(
        f"wrote {total} messages to {args.out}: "
        + ", ".join(f"{k} {n}" for k, n in sorted(counts.items()))
    )
    if failed is not None:
        print(f"error: {failed.strerror}", file=sys.stderr, flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
