"""`teleop calibrate`: walk an operator through the five poses and write a calibration file.

Reads the glove stream from zenoh, prompts each pose on screen (and on the ``calibration`` key,
so a simulated operator can follow), averages it over a hold period, and redoes a pose that is
too noisy or out of order.
"""

from __future__ import annotations

import argparse
import datetime
import queue
import sys
import time
from pathlib import Path

import numpy as np

from common.arguments import ArgumentParser
from common.calibration import HOLD_S, SETTLE_S, make_calibration, save_calibration
from common.codec import DecodeError, decode, encode, encoding_of
from common.hand_model import CALIBRATION_POSES, HandModelError, load_hand
from common.messages import CalibrationPrompt, GloveFrame
from common.session import add_session_args, keyspace_from_args, session_from_args
from common.subspace import SubspaceMap
from teleop.capture.calibration_steps import INSTRUCTIONS, hold_summary, problem


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop calibrate",
        description=__doc__,
    )
    ap.add_argument("--out", type=Path, required=True, help="calibration file to write (.json)")
    ap.add_argument("--hand", default="human_cyberglove22", help="human hand model of the glove")
    ap.add_argument("--operator", default="", help="operator name stored in the file")
    ap.add_argument(
        "--settle", type=float, default=SETTLE_S, metavar="S", help="time to get into a pose"
    )
    ap.add_argument(
        "--hold", type=float, default=HOLD_S, metavar="S", help="averaging time per pose"
    )
    ap.add_argument("--max-noise-deg", type=float, default=4.0, help="largest joint std in a hold")
    ap.add_argument("--retries", type=int, default=2, help="redos allowed per pose")
    ap.add_argument(
        "--wait",
        type=float,
        default=30.0,
        metavar="S",
        help="how long to wait for the glove's first angles before the first pose (a glove "
        "source started at the same time may still be starting)",
    )
    add_session_args(ap)
    return ap


class Calibrator:
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.hand = load_hand(args.hand)
        if self.hand.kind != "human" or not self.hand.calibration_rad:
            raise SystemExit(f"error: {self.hand.name} is not a human model with calibration poses")
        self.nominal = SubspaceMap.for_hand(self.hand).ranges_rad
        self.keys = keyspace_from_args(args)
        self.session = session_from_args(args)
        self.samples: queue.SimpleQueue = queue.SimpleQueue()
        self.rejected = 0
        self.sub = self.session.declare_subscriber(self.keys.glove, self._on_glove)
        self.prompts = self.session.declare_publisher(
            self.keys.calibration, encoding=encoding_of(CalibrationPrompt)
        )
        self.seq = 0

    def _on_glove(self, sample) -> None:
        try:
            msg = decode(sample.payload.to_bytes(), str(sample.encoding), GloveFrame)
        except DecodeError:
            self.rejected += 1
            return
        if len(msg.angles_rad) == self.hand.dof:
            self.samples.put(np.asarray(msg.angles_rad))
        else:
            self.rejected += 1

    def prompt(self, pose: str, index: int, phase: str) -> None:
        self.prompts.put(
            encode(
                CalibrationPrompt(
                    seq=self.seq,
                    pose=pose,
                    index=index,
                    total=len(CALIBRATION_POSES),
                    phase=phase,
                    instruction=INSTRUCTIONS.get(pose, ""),
                    published_ns=time.time_ns(),
                )
            )
        )
        self.seq += 1

    def wait_for_glove(self, seconds: float) -> bool:
        """True once a glove reading of this hand has arrived, within ``seconds``."""
        print(f"waiting for glove angles on {self.keys.glove} (up to {seconds:g} s)...", flush=True)
        try:
            self.samples.get(timeout=seconds)
        except queue.Empty:
            wrong = ""
            if self.rejected:
                wrong = f"; refused {self.rejected} message(s) of another size or schema"
            print(
                f"error: no {self.hand.dof}-angle glove readings on {self.keys.glove} within "
                f"{seconds:g} s{wrong}: is the glove source running on this rig and router?",
                file=sys.stderr,
            )
            return False
        return True

    def collect(self, seconds: float) -> np.ndarray:
        while not self.samples.empty():
            self.samples.get()
        deadline = time.monotonic() + seconds
        rows = []
        while (left := deadline - time.monotonic()) > 0:
            try:
                rows.append(self.samples.get(timeout=left))
            except queue.Empty:
                break
        return np.array(rows).reshape(-1, self.hand.dof)

    def countdown(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            print(f"\r    hold it in {left:3.1f} s ", end="", flush=True)
            time.sleep(min(0.2, left))
        print("\r    hold still...          ", flush=True)

    def run(self) -> int:
        a = self.args
        accepted: dict[str, np.ndarray] = {}
        noise: dict[str, float] = {}
        min_samples = max(3, int(a.hold * 5))
        total = len(CALIBRATION_POSES)
        if not self.wait_for_glove(a.wait):
            return 1
        for index, pose in enumerate(CALIBRATION_POSES):
            for attempt in range(a.retries + 1):
                print(f"[{index + 1}/{total}] {pose}: {INSTRUCTIONS[pose]}", flush=True)
                self.prompt(pose, index, "move")
                self.countdown(a.settle)
                self.prompt(pose, index, "hold")
                held = hold_summary(pose, self.collect(a.hold))
                why = problem(
                    held,
                    accepted,
                    self.hand,
                    self.nominal,
                    np.radians(a.max_noise_deg),
                    min_samples,
                )
                if why is None:
                    accepted[pose], noise[pose] = held.mean_rad, held.noise_rad
                    print(
                        f"    ok ({held.samples} samples, "
                        f"noise {np.degrees(held.noise_rad):.2f} deg)"
                    )
                    break
                print(f"    redo ({attempt + 1}/{a.retries}): {why}", flush=True)
            else:
                self.prompt(pose, index, "done")
                print(
                    f"error: pose {pose} failed {a.retries + 1} times; nothing written",
                    file=sys.stderr,
                )
                return 1
        self.prompt("", total - 1, "done")
        created = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
        calib = make_calibration(self.hand, accepted, noise, a.operator, created)
        save_calibration(calib, a.out)
        ranges = ", ".join(f"{r:.3f}" for r in calib.ranges_rad)
        print(f"wrote {a.out}: ranges (rad) spread, size, curl = {ranges}")
        return 0

    def close(self) -> None:
        self.sub.undeclare()
        self.session.close()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.hold <= 0 or args.settle < 0 or args.retries < 0 or args.wait < 0:
        raise SystemExit(
            "error: --hold must be positive, --settle, --retries and --wait not negative"
        )
    try:
        cal = Calibrator(args)
    except HandModelError as exc:
        raise SystemExit(f"error: {exc}") from exc
    try:
        return cal.run()
    except KeyboardInterrupt:
        print("\ninterrupted; nothing written", file=sys.stderr)
        return 130
    finally:
        cal.close()


if __name__ == "__main__":
    sys.exit(main())
