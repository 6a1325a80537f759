"""decoder service: EMG (or glove) in, one point psi in T out per frame.

Methods: ``hybrid`` (the paper's Method 1: EMG -> classifier + regressor + state machine; it
listens to the robot's state for finger stalls), ``pca`` (Method 2: EMG -> PCA coordinates of
the hand -> joint angles -> T) and ``glove`` (dataglove control: glove angles projected into T
through the operator's calibration).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import numpy as np

from common.calibration import CalibrationError
from common.hand_model import HandModelError
from common.messages import EmgFrame, GloveFrame, RobotState, SubspacePoint
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.decoder.artifact import ArtifactError
from services.decoder.methods import BUILTIN, ENTRY_POINT_GROUP, load_method, method_class

log = logging.getLogger("decoder")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run decoder",
        description=(
            "Decode the operator into the teleoperation subspace T. --method hybrid (default) is "
            "the paper's Method 1 on EMG: a random-forest gesture classifier (normal / spread / "
            "contraction), RBF kernel ridge for sigma and epsilon, a 200 ms median filter and "
            "the spread / closing state machine; train a model first with `teleop train`. "
            "--method pca is Method 2 (regression into a PCA subspace of the hand, back-projected "
            "into T; `teleop train --method pca`). --method matrone is Method 3 (wrist "
            "flexion/extension and abduction/adduction EMG -> C1, C2 -> T; check it suits your "
            "armband with `teleop variance-check`). --method pose_force is Method 4 (power / "
            "precision / pinch classifier and per-pose MVC force: more contraction opens the "
            "hand). Train each with `teleop train --method NAME`. --method glove is dataglove "
            "control: glove "
            "angles projected into T."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument(
        "--method",
        default="hybrid",
        metavar="NAME",
        help=f"decoding method: {', '.join(BUILTIN)}, an installed plugin's name (entry point "
        f"group {ENTRY_POINT_GROUP}) or package.module:Class",
    )
    ap.add_argument(
        "--trust",
        action="store_true",
        help="allow model files of methods that run code when loading (only files you trust)",
    )
    ap.add_argument(
        "--model", type=Path, metavar="FILE", help="model file from teleop train (all but glove)"
    )
    ap.add_argument(
        "--takeover",
        action="store_true",
        help="replace the decoder running on this rig: it stops publishing and exits before "
        "this one starts (mapper and robot keep running)",
    )
    ap.add_argument(
        "--calibration",
        type=Path,
        metavar="FILE",
        help="glove: operator calibration from teleop calibrate (default: the nominal poses)",
    )
    ap.add_argument("--human", default="human_cyberglove22", help="glove: human hand model")
    g = ap.add_argument_group("hybrid state machine")
    g.add_argument(
        "--spread-rate",
        type=float,
        default=0.5,
        metavar="PER_S",
        help="Delta: alpha change per second while spreading (normalised T units)",
    )
    g.add_argument(
        "--close-rate",
        type=float,
        default=0.3,
        metavar="PER_S",
        help="gamma: sigma change per second while closing (normalised T units)",
    )
    g.add_argument("--median-window", type=float, default=0.2, metavar="S", help="median filter")
    g.add_argument(
        "--min-gesture",
        type=float,
        default=0.15,
        metavar="S",
        help="a gesture counts after lasting this long",
    )
    g.add_argument(
        "--stall-fingers",
        type=int,
        default=2,
        metavar="N",
        help="closing stops when at least N fingers stall",
    )
    add_service_args(ap)
    return ap


class Output:
    """Publishes psi with the provenance of the frame it came from."""

    def __init__(self, rt: ServiceRuntime, method: str):
        self.rt, self.method = rt, method
        self.pub = rt.publisher(rt.keys.subspace, SubspacePoint)
        self.seq = 0
        self.hop = rt.recorder("input_to_decoder")
        self.compute = rt.recorder("decode_compute")
        self.last_input_seq: int | None = None

    def received(self, seq: int, published_ns: int) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - published_ns)
        if self.last_input_seq is not None and seq != self.last_input_seq + 1:
            self.rt.counters["gaps"] += 1
        self.last_input_seq = seq

    def put(self, psi, mode: str, gesture: str, source_seq: int, source_stamp_ns: int) -> None:
        self.pub.put(
            SubspacePoint(
                seq=self.seq,
                psi=[float(v) for v in psi],
                mode=mode,
                gesture=gesture,
                method=self.method,
                source_seq=source_seq,
                source_stamp_ns=source_stamp_ns,
                published_ns=self.rt.clock.time_ns(),
            )
        )
        self.seq += 1
        self.rt.info["mode"] = mode


class EmgNode:
    """Feeds EMG frames (and the robot's stall flags) to a streaming decoder."""

    def __init__(self, rt: ServiceRuntime, decoder, method: str, stall_fingers: int):
        self.rt, self.decoder, self.stall_fingers = rt, decoder, stall_fingers
        self.out = Output(rt, method)
        self.stalled = False
        rt.subscribe(rt.keys.emg, EmgFrame, self.on_emg)
        rt.subscribe(rt.keys.state, RobotState, self.on_state)

    def on_state(self, msg: RobotState) -> None:
        self.stalled = sum(msg.stalled) >= self.stall_fingers

    def on_emg(self, msg: EmgFrame) -> None:
        self.out.received(msg.seq, msg.published_ns)
        model = getattr(self.decoder, "model", None)  # a method's stepper may name its model
        channels, rate = getattr(model, "channels", msg.channels), getattr(model, "rate_hz", None)
        if msg.channels != channels:
            raise Rejected(f"frame has {msg.channels} channels, the model {channels}")
        if rate is not None and abs(msg.rate_hz - rate) > 1e-6:
            raise Rejected(f"frame at {msg.rate_hz} Hz, the model was trained at {rate} Hz")
        t = time.perf_counter()
        try:
            result = self.decoder.step(np.asarray(msg.samples), self.stalled)
        except ValueError as exc:
            raise Rejected(str(exc)) from exc
        self.out.compute.add_ms((time.perf_counter() - t) * 1e3)
        self.out.put(result.psi, result.mode, result.gesture, msg.seq, msg.stamp_ns)


class GloveNode:
    def __init__(self, rt: ServiceRuntime, stepper, method: str, layout: str):
        self.rt, self.stepper, self.layout = rt, stepper, layout
        self.out = Output(rt, method)
        rt.subscribe(rt.keys.glove, GloveFrame, self.on_glove)

    def on_glove(self, msg: GloveFrame) -> None:
        self.out.received(msg.seq, msg.published_ns)
        if msg.layout != self.layout:
            raise Rejected(f"glove layout {msg.layout!r}, this decoder reads {self.layout!r}")
        t = time.perf_counter()
        try:
            result = self.stepper.step(msg.angles_rad, False)
        except ValueError as exc:
            raise Rejected(str(exc)) from exc
        self.out.compute.add_ms((time.perf_counter() - t) * 1e3)
        self.out.put(result.psi, result.mode, result.gesture, msg.seq, msg.stamp_ns)


def build_method(args: argparse.Namespace):
    """The method named by --method, loaded from --model or, for one that learns nothing,
    configured from the flags."""
    cls = method_class(args.method)
    if args.model is not None:
        return load_method(args.model, args.method, args.trust)
    if cls.targets != "none":
        raise SystemExit(f"error: --method {args.method} needs --model FILE (from teleop train)")
    known = cls().get_params()
    given = {"human": args.human, "calibration": args.calibration}
    return cls(**{k: v for k, v in given.items() if k in known}).fit()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "decoder")
    try:
        method = build_method(args)
        stepper = method.stepper(
            spread_rate=args.spread_rate,
            close_rate=args.close_rate,
            min_gesture=args.min_gesture,
            median_window=args.median_window,
        )
    except (ArtifactError, CalibrationError, HandModelError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    info = {"method": method.name, "mode": "normal", "model": str(args.model or "-")}
    rt = ServiceRuntime.from_args("decoder", args, info)
    if args.takeover:
        rt.take_over()
    rt.allow_takeover()
    if method.input == "glove":
        GloveNode(rt, stepper, method.name, stepper.decoder.layout)
    else:
        EmgNode(rt, stepper, method.name, args.stall_fingers)
    rt.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
