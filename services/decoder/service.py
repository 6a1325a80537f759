"""decoder service: EMG (or glove) in, one point psi in T out per frame: the command line, the
method loaded from its model, and one runtime per rig served with its node (node.py, the same
:func:`~services.decoder.node.attach` the in-process pipeline and the study use). Every
decoding method (services/decoder/methods/) runs here the same way."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from common.arguments import ArgumentParser
from common.calibration import CalibrationError
from common.hand_model import HandModelError
from common.keys import KeySpace
from common.method_registry import ENTRY_POINT_GROUP, method_class, method_names
from common.runtime import ServiceRuntime, add_service_args, setup_logging
from services.decoder.artifact import ArtifactError
from services.decoder.node import DEFAULT_STATE_DELAY_S, ROBOT_STATES, attach
from services.decoder.settings import DECODER_SETTINGS
from services.decoder.state_machine import StateMachineConfig

if TYPE_CHECKING:  # the methods import scipy and scikit-learn: seconds that --help needs not
    from services.decoder.methods.base import DecoderMethod

_SM = StateMachineConfig()


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop run decoder",
        description=(
            "Decode the operator into the teleoperation subspace T with one of the decoding "
            "methods (list them with `teleop methods`): --method hybrid (default) is the "
            "paper's Method 1, pca Method 2, matrone Method 3 (check it suits your armband with "
            "`teleop variance-check`), pose_force Method 4, glove dataglove control. Train a "
            "model first with `teleop train --method NAME` (glove needs none)."
        ),
    )
    ap.add_argument(
        "--method",
        default="hybrid",
        metavar="NAME",
        help=f"decoding method: {', '.join(method_names())} (installed; plugins register in "
        f"the entry point group {ENTRY_POINT_GROUP}) or package.module:Class",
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
        "--rigs",
        type=rig_list,
        metavar="RIG,RIG,...",
        help="serve these rigs from this one process, each with its own stream, state machine "
        "and psi (default: --rig alone); --model is shared unless --rig-model names another",
    )
    ap.add_argument(
        "--rig-model",
        type=rig_model,
        action="append",
        default=[],
        metavar="RIG=FILE",
        help="the model of one of --rigs (repeat per rig; the others use --model)",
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
    g = ap.add_argument_group("streaming options (the method uses those it has)")
    g.add_argument(
        "--spread-rate",
        type=float,
        dest="spread_rate_per_s",
        metavar="PER_S",
        help="hybrid: Delta, alpha change per second while spreading (normalised T units; "
        f"default {_SM.spread_rate_per_s})",
    )
    g.add_argument(
        "--close-rate",
        type=float,
        dest="close_rate_per_s",
        metavar="PER_S",
        help="hybrid: gamma, sigma change per second while closing (normalised T units; "
        f"default {_SM.close_rate_per_s})",
    )
    g.add_argument(
        "--min-gesture",
        type=float,
        dest="min_gesture_s",
        metavar="S",
        help=f"hybrid: a gesture counts after lasting this long (default {_SM.min_gesture_s})",
    )
    g.add_argument(
        "--adapt",
        action="store_true",
        help="hybrid: keep re-centring each electrode's gain to the live stream, slowly and "
        "within x0.5..x2 (opt-in online adaptation; unsupervised, so a long hold of one "
        "gesture pulls it: docs/real_recordings.md, Wearing the band again)",
    )
    g.add_argument(
        "--median-window",
        type=float,
        dest="median_window_s",
        metavar="S",
        help="median filter over the decoded output (default: the model's own, set by "
        f"`teleop train --settings`; {DECODER_SETTINGS['paper']['median_window_s']} s in the "
        "paper setting)",
    )
    g.add_argument(
        "--stall-fingers",
        type=int,
        default=2,
        metavar="N",
        help="hybrid: closing stops when at least N fingers stall",
    )
    g.add_argument(
        "--robot-state",
        choices=ROBOT_STATES,
        default="newest",
        help="hybrid: the stall flags of which robot state a frame is decoded with: newest, "
        "the latest received (live use, the least lag); at-frame, the newest stamped at least "
        "--state-delay before the frame, the frame waiting until it is known, so a lockstep "
        "study (source and robot in simulated time) decodes the same on every run",
    )
    g.add_argument(
        "--state-delay",
        type=float,
        default=DEFAULT_STATE_DELAY_S,
        metavar="S",
        help="at-frame: how much older than its frame the robot state is; at least the bridge's "
        "state period + the frame period - the bridge's --latency, else frames wait for a "
        "state that cannot come yet; one state period more lets the decoder work ahead of the "
        f"bridge (default {DEFAULT_STATE_DELAY_S}: 50 Hz states, 10 ms frames, 15 ms latency)",
    )
    add_service_args(ap)
    return ap


def rig_list(text: str) -> list[str]:
    """``left,right`` -> ["left", "right"] (argparse type: each a valid key segment)."""
    rigs = [r.strip() for r in text.split(",") if r.strip()]
    if not rigs or len(set(rigs)) != len(rigs):
        raise argparse.ArgumentTypeError(f"{text!r} is not a list of distinct rig ids")
    for rig in rigs:
        try:
            KeySpace(rig=rig)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from exc
    return rigs


def rig_model(text: str) -> tuple[str, Path]:
    rig, sep, path = text.partition("=")
    if not sep or not rig or not path:
        raise argparse.ArgumentTypeError(f"{text!r} is not RIG=FILE")
    return rig, Path(path)


STEPPER_OPTIONS = ("spread_rate_per_s", "close_rate_per_s", "min_gesture_s", "median_window_s")


def build_method(args: argparse.Namespace, model: Path | None = None) -> DecoderMethod:
    """The method named by --method, loaded from ``model`` (default --model) or, for one
    that learns nothing, configured from the flags."""
    from services.decoder.methods.base import load_method  # scipy, sklearn: not for --help

    cls = method_class(args.method)
    model = model or args.model
    if model is not None:
        return load_method(model, args.method, args.trust)
    if cls.targets != "none":
        raise SystemExit(f"error: --method {args.method} needs --model FILE (from teleop train)")
    known = cls().get_params()
    given = {"human": args.human, "calibration": args.calibration}
    return cls(**{k: v for k, v in given.items() if k in known}).fit()


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not (math.isfinite(args.state_delay) and args.state_delay >= 0):
        parser.error(f"--state-delay {args.state_delay}: give seconds >= 0")
    setup_logging(args.log_level, "decoder")
    rigs = args.rigs or [args.rig]
    models = dict(args.rig_model)
    unknown = sorted(set(models) - set(rigs))
    if unknown:
        raise SystemExit(f"error: --rig-model names {', '.join(unknown)}, not in --rigs")
    options = {k: getattr(args, k) for k in STEPPER_OPTIONS if getattr(args, k) is not None}
    if args.adapt:
        options["adapt"] = True
    methods: dict[Path | None, DecoderMethod] = {}
    served = []
    try:
        for rig in rigs:
            model = models.get(rig, args.model)
            if model not in methods:
                methods[model] = build_method(args, model)
            method = methods[model]
            if args.adapt and getattr(method, "anchor_", None) is None:
                raise ValueError(
                    f"--adapt: this {method.name} model keeps no rows of its training session "
                    "(Method 1 models from this version of teleop train do)"
                )
            served.append((rig, model, method, method.stepper(**options)))
    except (ArtifactError, CalibrationError, HandModelError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    args.rig = rigs[0]
    runtime: ServiceRuntime | None = None
    for rig, model, method, stepper in served:
        info = {"method": method.name, "mode": "normal", "model": str(model or "-")}
        if len(rigs) > 1:
            info["rigs"] = ",".join(rigs)
        if runtime is None:
            rt = runtime = ServiceRuntime.from_args("decoder", args, info)
        else:
            rt = runtime.serve_rig(rig, info)
        if args.takeover:
            rt.take_over()
        rt.allow_takeover()
        attach(rt, method, stepper, args.stall_fingers, args.robot_state, args.state_delay)
    assert runtime is not None
    runtime.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
