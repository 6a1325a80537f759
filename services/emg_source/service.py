"""emg_source service: a synthetic operator publishing EMG, glove angles and wrist pose.

EMG goes out as frames of ``--samples-per-frame`` int8 samples (2, as a Myo) at ``--rate-hz``
(200) on a steady source clock; glove angles (rad) and the wrist pose at their own rates.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import numpy as np

from common import scene
from common.hand_model import HandModelError, load_hand
from common.messages import CalibrationPrompt, EmgFrame, GloveFrame, TrackerPose
from common.recording import Recording
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.emg_source.operator import (
    LABEL_NAMES,
    Chunk,
    SyntheticOperator,
    close_scenario,
    grasp_scenario,
    training_protocol,
)
from services.emg_source.session_file import record_synthetic

log = logging.getLogger("emg_source")
SCENARIOS = ("free", "grasp", "training", "close", "calibration")
CHUNK_S = 0.1  # generated ahead of publishing: also the reaction time to a prompt


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run emg_source",
        description=(
            "Publish forearm EMG (and glove angles and wrist pose) from a synthetic operator. "
            "Scenarios: 'free' moves freely forever; 'grasp' reaches, spreads, contracts to "
            "close, lifts and holds (17.5 s), then exits; 'training' is the paper's protocol "
            "(free motion with a prompted gesture every 30 s); 'close' opens the hand, then "
            "closes it into a fist (7 s); 'calibration' makes the poses that `teleop "
            "calibrate` prompts on the calibration key, then exits."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("--source", choices=["synthetic"], default="synthetic", help="EMG source")
    ap.add_argument("--scenario", choices=SCENARIOS, default="free")
    ap.add_argument("--operator", type=int, default=0, help="operator id: fixes the physiology")
    ap.add_argument("--seed", type=int, default=0, help="session seed: motion and noise")
    ap.add_argument("--minutes", type=float, default=2.0, help="length of the training scenario")
    ap.add_argument("--rate-hz", type=float, default=200.0, help="EMG sample rate")
    ap.add_argument("--samples-per-frame", type=int, default=2, help="EMG samples per message")
    ap.add_argument("--glove-rate-hz", type=float, default=50.0, help="0 to publish no glove")
    ap.add_argument("--tracker-rate-hz", type=float, default=50.0, help="0 to publish no pose")
    ap.add_argument("--hand", default="human", help="human hand model (name or file)")
    ap.add_argument("--save", type=Path, metavar="FILE", help="also save the session (.npz)")
    ap.add_argument(
        "--offline",
        action="store_true",
        help="no zenoh: generate the scenario as fast as possible and --save it",
    )
    add_service_args(ap)
    return ap


def _segments(args: argparse.Namespace):
    if args.scenario == "grasp":
        return grasp_scenario()
    if args.scenario == "training":
        return training_protocol(minutes=args.minutes)
    if args.scenario == "close":
        return close_scenario()
    return None


class SyntheticSource:
    """Publishes one EMG frame per tick from chunks generated one second ahead."""

    def __init__(self, rt: ServiceRuntime, op: SyntheticOperator, args: argparse.Namespace):
        self.rt, self.op, self.args = rt, op, args
        self.k = args.samples_per_frame
        self.emg = rt.publisher(rt.keys.emg, EmgFrame)
        self.glove = rt.publisher(rt.keys.glove, GloveFrame, express=False)
        self.tracker = rt.publisher(rt.keys.tracker, TrackerPose)
        self.glove_every = _every(args.rate_hz, args.glove_rate_hz)
        self.tracker_every = _every(args.rate_hz, args.tracker_rate_hz)
        self.t0_ns: int | None = None
        self.sample = 0
        self.seq = {"emg": 0, "glove": 0, "tracker": 0}
        self.buffer: Chunk | None = None
        self.offset = 0
        self.saved: list[Chunk] = []
        if args.scenario == "calibration":
            rt.subscribe(rt.keys.calibration, CalibrationPrompt, self.on_prompt)

    def on_prompt(self, msg: CalibrationPrompt) -> None:
        if msg.phase == "done":
            self.rt.stop()
        elif msg.pose not in self.op.pose.poses:
            raise Rejected(f"unknown calibration pose {msg.pose!r}")
        else:
            self.op.hold_pose(msg.pose)
            self.rt.info["pose"] = msg.pose

    def _refill(self) -> None:
        n = max(self.k, int(self.args.rate_hz * CHUNK_S))
        if self.op.total_samples is not None:
            n = min(n, self.op.total_samples - self.op.sample)
        n -= n % self.k
        self.buffer = self.op.generate(n) if n > 0 else None
        self.offset = 0
        if self.buffer is not None and self.args.save:
            self.saved.append(self.buffer)

    def tick(self) -> None:
        if self.buffer is None or self.offset >= len(self.buffer.emg):
            self._refill()
            if self.buffer is None:
                self.rt.stop()
                return
        b, i, k = self.buffer, self.offset, self.k
        if self.t0_ns is None:
            # the frame goes out when its last sample exists, as a Myo sends it
            self.t0_ns = time.time_ns() - round((k - 1) * 1e9 / self.args.rate_hz)
        stamp = self.t0_ns + round(self.sample * 1e9 / self.args.rate_hz)
        now = time.time_ns()
        self.emg.put(
            EmgFrame(
                seq=self._next("emg"),
                stamp_ns=stamp,
                rate_hz=self.args.rate_hz,
                channels=b.emg.shape[1],
                samples=b.emg[i : i + k].tolist(),
                published_ns=now,
            )
        )
        for j in range(i, i + k):
            s = self.sample + (j - i)
            s_stamp = self.t0_ns + round(s * 1e9 / self.args.rate_hz)
            if self.glove_every and s % self.glove_every == 0:
                self.glove.put(
                    GloveFrame(
                        seq=self._next("glove"),
                        stamp_ns=s_stamp,
                        layout=self.op.pose.model.name,
                        angles_rad=b.glove_rad[j].tolist(),
                        published_ns=now,
                    )
                )
            if self.tracker_every and s % self.tracker_every == 0:
                self.tracker.put(
                    TrackerPose(
                        seq=self._next("tracker"),
                        stamp_ns=s_stamp,
                        position_m=b.wrist_m[j].tolist(),
                        orientation_xyzw=list(scene.PALM_DOWN_XYZW),
                        published_ns=now,
                    )
                )
        self.offset += k
        self.sample += k
        self.rt.info["scenario_s"] = round(self.sample / self.args.rate_hz, 2)

    def _next(self, what: str) -> int:
        self.seq[what] += 1
        return self.seq[what] - 1

    def save(self) -> None:
        if not self.args.save or not self.saved:
            return
        emg = np.concatenate([c.emg for c in self.saved])
        stamps = self.t0_ns + np.rint(np.arange(len(emg)) * 1e9 / self.args.rate_hz).astype(
            np.int64
        )
        every = max(self.glove_every, 1)
        Recording(
            emg=emg,
            emg_stamp_ns=stamps,
            labels=np.concatenate([c.labels for c in self.saved]),
            glove_rad=np.concatenate([c.glove_rad for c in self.saved])[::every],
            glove_stamp_ns=stamps[::every],
            rate_hz=self.args.rate_hz,
            label_names=LABEL_NAMES,
            glove_layout=self.op.pose.model.name,
            meta={"source": "synthetic", "operator": self.args.operator, "seed": self.args.seed},
        ).save(self.args.save)
        log.info("saved %d samples to %s", len(emg), self.args.save)


def _every(rate_hz: float, sub_rate_hz: float) -> int:
    if sub_rate_hz <= 0:
        return 0
    return max(1, round(rate_hz / sub_rate_hz))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "emg_source")
    if args.samples_per_frame < 1 or args.rate_hz <= 0:
        raise SystemExit("error: --samples-per-frame and --rate-hz must be positive")
    try:
        hand = load_hand(args.hand)
    except HandModelError as exc:
        raise SystemExit(f"error: {exc}") from exc
    segments = _segments(args)
    if args.offline:
        if segments is None or args.save is None:
            raise SystemExit("error: --offline needs --save FILE and a finite --scenario")
        rec = record_synthetic(hand, segments, args.operator, args.seed, args.rate_hz)
        rec.save(args.save)
        print(f"saved {rec.duration_s:.0f} s ({len(rec.emg)} samples) to {args.save}")
        return 0
    op = SyntheticOperator(hand, segments, args.operator, args.seed, args.rate_hz)
    rt = ServiceRuntime(
        "emg_source",
        args,
        {"source": args.source, "scenario": args.scenario, "operator": args.operator},
    )
    src = SyntheticSource(rt, op, args)
    rt.every(args.samples_per_frame / args.rate_hz, src.tick)
    rt.run()
    src.save()
    return 0


if __name__ == "__main__":
    sys.exit(main())
