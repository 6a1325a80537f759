"""`teleop collect`: record a training session with a live operator, the paper's protocol.

Free motion with a prompted gesture every ``--interval`` seconds: the terminal counts down,
says when to hold and when to relax, and the gesture labels are published on the ``gesture``
key and written with the EMG and the glove to one MCAP file that `teleop train` reads. At the
end it checks that EMG and glove both arrived at their rates. The session starts with the
first EMG frame (the armband may come up after the command). ``--recalibrate``: the band put
on again, a few seconds of each gesture and of free motion instead (about 15 s), for
`teleop train --update MODEL`.
"""

from __future__ import annotations

import argparse
import queue
import signal
import sys
import time
from collections import Counter
from pathlib import Path

import zenoh

from common.arguments import ArgumentParser
from common.codec import DecodeError, decode_any, encode, encoding_of
from common.mcap_file import McapWriteError
from common.mcap_log import McapLog
from common.messages import EmgFrame, GestureLabel, GloveFrame
from common.session import add_session_args, keyspace_from_args, session_from_args
from common.training_protocol import recalibration_schedule, training_schedule

SAY = {
    "spread": "SPREAD your fingers wide",
    "contraction": "CONTRACT: squeeze, hand still",
    "flexion": "FLEX your wrist as far as you can",
    "extension": "EXTEND your wrist as far as you can",
    "abduction": "bend your wrist toward the THUMB (abduction)",
    "adduction": "bend your wrist toward the LITTLE FINGER (adduction)",
    "power": "POWER grasp: wrap the hand and squeeze hard",
    "precision": "PRECISION grasp: fingertips together, squeeze hard",
    "pinch": "PINCH: thumb and index, squeeze hard",
}


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop collect",
        description=__doc__,
    )
    ap.add_argument("--out", type=Path, required=True, help="file to write (.mcap)")
    ap.add_argument(
        "--recalibrate",
        action="store_true",
        help="a short recalibration after putting the band on again: each gesture once for "
        "--hold s (--repeats times) with as long of free motion after it, instead of "
        "--minutes of the training protocol (15 s for two gestures of 3 s); then teleop train "
        "REC --update MODEL --out NEW",
    )
    ap.add_argument("--minutes", type=float, default=2.0, help="session length")
    ap.add_argument("--interval", type=float, default=30.0, metavar="S", help="between prompts")
    ap.add_argument("--hold", type=float, default=3.0, metavar="S", help="length of one hold")
    ap.add_argument(
        "--repeats", type=int, help="holds per prompt (default 2; 1 with --recalibrate)"
    )
    ap.add_argument(
        "--gestures",
        default="spread,contraction",
        help=f"gestures prompted in turn, from {','.join(SAY)}: spread,contraction for "
        "Method 1; flexion,extension,abduction,adduction for Method 3; power,precision,pinch "
        "for Method 4",
    )
    ap.add_argument(
        "--countdown", type=float, default=3.0, metavar="S", help="warning before a hold"
    )
    ap.add_argument(
        "--rate-tolerance", type=float, default=0.05, help="EMG rate tolerance (fraction)"
    )
    ap.add_argument(
        "--min-glove-hz",
        type=float,
        help="0: the glove is optional (default 20; 0 with --recalibrate, which needs no glove)",
    )
    ap.add_argument(
        "--wait",
        type=float,
        default=30.0,
        metavar="S",
        help="how long to wait for the first EMG frame before the session starts",
    )
    add_session_args(ap)
    return ap


def gestures(args: argparse.Namespace) -> tuple[str, ...]:
    names = tuple(filter(None, (g.strip() for g in args.gestures.split(","))))
    unknown = [g for g in names if g not in SAY]
    if unknown or not names:
        raise ValueError(f"--gestures {args.gestures!r}: use names from {', '.join(SAY)}")
    return names


def schedule(args: argparse.Namespace) -> tuple[list[tuple[float, float, str]], float]:
    """The holds (start_s, end_s, gesture) to prompt and the session's length s."""
    if args.recalibrate:
        repeats = 1 if args.repeats is None else args.repeats
        return recalibration_schedule(args.hold, gestures(args), repeats, lead_s=args.countdown)
    repeats = 2 if args.repeats is None else args.repeats
    holds = training_schedule(args.minutes, args.interval, args.hold, repeats, gestures(args))
    return holds, args.minutes * 60.0


class Collector:
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.keys = keyspace_from_args(args)
        self.session = session_from_args(args)
        self.samples: queue.SimpleQueue = queue.SimpleQueue()
        self.log = McapLog(
            args.out, {"recorded_by": "teleop collect", "minutes": str(args.minutes)}
        )
        self.counts: Counter = Counter()
        self.emg_samples = 0
        self.emg_rate: float | None = None
        self.subs = [
            self.session.declare_subscriber(k, self._on_sample)
            for k in (self.keys.emg, self.keys.glove)
        ]
        self.labels = self.session.declare_publisher(
            self.keys.gesture,
            encoding=zenoh.Encoding(encoding_of(GestureLabel)),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )
        self.seq = 0

    def _on_sample(self, s: zenoh.Sample) -> None:
        self.samples.put((time.time_ns(), str(s.key_expr), str(s.encoding), s.payload.to_bytes()))

    def drain(self) -> None:
        while not self.samples.empty():
            t, key, enc, payload = self.samples.get()
            self.log.write_sample(key, enc, payload, t)
            try:
                msg = decode_any(payload, enc)
            except DecodeError:
                self.counts["rejected"] += 1
                continue
            if isinstance(msg, EmgFrame):
                self.counts["emg"] += 1
                self.emg_samples += len(msg.samples)
                self.emg_rate = msg.rate_hz
            elif isinstance(msg, GloveFrame):
                self.counts["glove"] += 1

    def label(self, label: str, phase: str) -> None:
        now = time.time_ns()
        msg = GestureLabel(seq=self.seq, stamp_ns=now, label=label, phase=phase, published_ns=now)
        self.seq += 1
        self.labels.put(encode(msg))
        self.log.write_message(self.keys.gesture, msg, now)

    def wait_until(self, t_end: float, stop: list, show: str = "") -> None:
        while not stop and (left := t_end - time.monotonic()) > 0:
            self.drain()
            if show:
                print(f"\r{show} {left:4.1f} s ", end="", flush=True)
            time.sleep(min(0.05, left))
        if show:
            print(flush=True)

    def wait_for_emg(self, stop: list) -> bool:
        """Block until the first EMG frame arrives (True) or ``--wait`` seconds pass (False)."""
        a = self.args
        print(f"waiting for EMG on {self.keys.emg} (up to {a.wait:g} s)", flush=True)
        t_end = time.monotonic() + a.wait
        while not stop and not self.emg_rate and time.monotonic() < t_end:
            self.drain()
            time.sleep(0.02)
        return bool(self.emg_rate)

    def run(self, stop: list) -> int:
        a = self.args
        if not self.wait_for_emg(stop):
            if not stop:
                print(
                    f"error: no EMG arrived within {a.wait:g} s: is the emg_source running on "
                    "this rig?",
                    file=sys.stderr,
                )
            return 1
        self.counts["glove"] = 0
        self.emg_samples = 0
        holds, length_s = schedule(a)
        print(
            f"{length_s:g} s: move your hand freely at a moderate pace, over its whole range; "
            f"{len(holds)} gesture holds will be prompted. Recording to {a.out}",
            flush=True,
        )
        t0 = time.monotonic()
        for start, end, gesture in holds:
            self.wait_until(t0 + start - a.countdown, stop)
            self.label(gesture, "cue")
            self.wait_until(t0 + start, stop, show=f"  get ready: {SAY[gesture]} in")
            self.label(gesture, "start")
            self.wait_until(t0 + end, stop, show=f"  >>> {SAY[gesture]} <<<")
            self.label(gesture, "stop")
            print("  relax, move freely", flush=True)
        self.wait_until(t0 + length_s, stop)
        self.label("", "done")
        elapsed = time.monotonic() - t0
        time.sleep(0.3)
        self.drain()
        return self.check(elapsed)

    def check(self, elapsed: float) -> int:
        a = self.args
        problems = []
        rate = self.emg_samples / elapsed
        if abs(rate / self.emg_rate - 1) > a.rate_tolerance:
            problems.append(f"EMG arrived at {rate:.1f} Hz, expected {self.emg_rate:.0f} Hz")
        glove_hz = self.counts["glove"] / elapsed
        need_hz = a.min_glove_hz if a.min_glove_hz is not None else 0.0 if a.recalibrate else 20.0
        if need_hz > 0 and glove_hz < need_hz:
            problems.append(f"glove arrived at {glove_hz:.1f} Hz, need {need_hz:.0f} Hz")
        print(
            f"recorded {self.emg_samples} EMG samples ({self.emg_samples / elapsed:.1f} Hz), "
            f"{self.counts['glove']} glove frames ({glove_hz:.1f} Hz) in {elapsed:.1f} s"
        )
        for p in problems:
            print(f"error: {p}", file=sys.stderr)
        return 1 if problems else 0

    def close(self) -> None:
        for sub in self.subs:
            sub.undeclare()
        try:
            if self.log.failed is None:
                self.drain()
            self.log.close()
        finally:
            self.session.close()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.out.suffix.lower() != ".mcap":
        raise SystemExit(f"error: {args.out} should end in .mcap")
    try:
        schedule(args)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from exc
    stop: list = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    collector = Collector(args)
    try:
        try:
            code = collector.run(stop)
        finally:
            collector.close()
    except McapWriteError as exc:
        print(f"\nerror: {exc.strerror}", file=sys.stderr, flush=True)
        return 1
    if stop:
        print(f"interrupted; what was recorded is in {args.out}", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
