"""decoder service: EMG frames in, one point psi in T out per frame (Method 1, hybrid).

Listens to the robot's state for finger stalls, which end the closing ramp.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from common.messages import EmgFrame, RobotState, SubspacePoint
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.decoder.artifact import ArtifactError
from services.decoder.hybrid import METHOD, HybridModel
from services.decoder.online import OnlineHybridDecoder
from services.decoder.state_machine import StateMachineConfig

log = logging.getLogger("decoder")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run decoder",
        description=(
            "Decode EMG into the teleoperation subspace T with the paper's hybrid method: a "
            "random-forest gesture classifier (normal / spread / contraction), RBF kernel "
            "ridge for sigma and epsilon, a 200 ms median filter and the spread / closing "
            "state machine. Train a model first with `teleop train`."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument(
        "--model", type=Path, required=True, metavar="FILE", help="model from teleop train"
    )
    ap.add_argument("--method", choices=[METHOD], default=METHOD, help="decoding method")
    ap.add_argument(
        "--spread-rate",
        type=float,
        default=0.5,
        metavar="PER_S",
        help="Delta: alpha change per second while spreading (normalised T units)",
    )
    ap.add_argument(
        "--close-rate",
        type=float,
        default=0.3,
        metavar="PER_S",
        help="gamma: sigma change per second while closing (normalised T units)",
    )
    ap.add_argument("--median-window", type=float, default=0.2, metavar="S", help="median filter")
    ap.add_argument(
        "--min-gesture",
        type=float,
        default=0.15,
        metavar="S",
        help="a gesture counts after lasting this long",
    )
    ap.add_argument(
        "--stall-fingers",
        type=int,
        default=2,
        metavar="N",
        help="closing stops when at least N fingers stall",
    )
    add_service_args(ap)
    return ap


class DecoderNode:
    def __init__(self, rt: ServiceRuntime, decoder: OnlineHybridDecoder, stall_fingers: int):
        self.rt, self.decoder, self.stall_fingers = rt, decoder, stall_fingers
        self.out = rt.publisher(rt.keys.subspace, SubspacePoint)
        self.stalled = False
        self.seq = 0
        self.last_emg_seq: int | None = None
        self.hop = rt.recorder("emg_to_decoder")
        self.compute = rt.recorder("decode_compute")
        rt.subscribe(rt.keys.emg, EmgFrame, self.on_emg)
        rt.subscribe(rt.keys.state, RobotState, self.on_state)

    def on_state(self, msg: RobotState) -> None:
        self.stalled = sum(msg.stalled) >= self.stall_fingers

    def on_emg(self, msg: EmgFrame) -> None:
        received = time.time_ns()
        self.hop.add_ns(received - msg.published_ns)
        if msg.channels != self.decoder.model.channels:
            raise Rejected(
                f"frame has {msg.channels} channels, the model {self.decoder.model.channels}"
            )
        if abs(msg.rate_hz - self.decoder.model.rate_hz) > 1e-6:
            raise Rejected(
                f"frame at {msg.rate_hz} Hz, the model was trained at "
                f"{self.decoder.model.rate_hz} Hz"
            )
        if self.last_emg_seq is not None and msg.seq != self.last_emg_seq + 1:
            self.rt.counters["gaps"] += 1
        self.last_emg_seq = msg.seq
        t = time.perf_counter()
        result = self.decoder.step(msg.samples, self.stalled)
        self.compute.add_ms((time.perf_counter() - t) * 1e3)
        self.out.put(
            SubspacePoint(
                seq=self.seq,
                psi=[float(v) for v in result.psi],
                mode=result.mode,
                gesture=result.gesture,
                method=METHOD,
                source_seq=msg.seq,
                source_stamp_ns=msg.stamp_ns,
                published_ns=time.time_ns(),
            )
        )
        self.seq += 1
        self.rt.info["mode"] = result.mode


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "decoder")
    try:
        model = HybridModel.load(args.model)
        config = StateMachineConfig(
            spread_rate_per_s=args.spread_rate,
            close_rate_per_s=args.close_rate,
            min_gesture_s=args.min_gesture,
            settle_s=model.params.filter_window_s,
        )
    except (ArtifactError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    decoder = OnlineHybridDecoder(model, config, args.median_window)
    rt = ServiceRuntime(
        "decoder", args, {"method": METHOD, "model": str(args.model), "mode": "normal"}
    )
    DecoderNode(rt, decoder, args.stall_fingers)
    rt.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
