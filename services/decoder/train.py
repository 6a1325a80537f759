"""`teleop train`: fit a decoder method from a recording and save its model (no pickle)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.recording import RecordingError
from common.recording_files import class_map, load_recording, relabel
from services.decoder.artifact import ArtifactError
from services.decoder.hybrid import KRR_SOLVERS
from services.decoder.methods import BUILTIN, method_class, save_method

# flag -> estimator parameter, passed when the method has that parameter
FLAGS = {
    "filter_window": "filter_window_s",
    "filter_cutoff": "filter_cutoff_hz",
    "trees": "n_trees",
    "krr_max_samples": "krr_max_samples",
    "krr_solver": "krr_solver",
    "variance": "variance",
    "seed": "seed",
}


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop train",
        description=(
            "Fit a decoding method from a recording (EMG, glove angles, gesture labels), e.g. "
            "one from `teleop collect` or `teleop run emg_source --scenario training --offline "
            "--save FILE`, and save the model for `teleop run decoder --model FILE`."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument(
        "recording",
        type=Path,
        help="session: .mcap (teleop record / collect, the synthetic protocol), CSV or .mat",
    )
    ap.add_argument("--out", type=Path, required=True, help="model file to write (.npz)")
    ap.add_argument(
        "--method",
        default="hybrid",
        help=f"{', '.join(m for m in BUILTIN if m != 'glove')}, a plugin name or module:Class",
    )
    ap.add_argument("--human", default="human_cyberglove22", help="human hand model of the glove")
    ap.add_argument(
        "--calibration",
        type=Path,
        metavar="FILE",
        help="operator calibration (teleop calibrate) used to project the glove into T",
    )
    ap.add_argument("--filter-window", type=float, default=0.5, metavar="S", help="low-pass window")
    ap.add_argument(
        "--filter-cutoff", type=float, default=2.0, metavar="HZ", help="low-pass cutoff"
    )
    ap.add_argument("--trees", type=int, default=100, help="random forest size (hybrid)")
    ap.add_argument("--krr-max-samples", type=int, default=2000, help="KRR training samples")
    ap.add_argument(
        "--krr-solver",
        choices=KRR_SOLVERS,
        default="subsample",
        help="subsample: exact KRR on --krr-max-samples; nystroem or exact: refit on all",
    )
    ap.add_argument("--variance", type=float, default=0.9, help="pca: variance the PCA keeps")
    ap.add_argument(
        "--no-rotation-augment",
        action="store_true",
        help="hybrid: do not teach the classifier rotated armband placements",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--classes",
        default="",
        help="CSV class numbers -> method classes, e.g. rest=2,spread=1,contraction=0",
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other parameter of the method (VALUE read as JSON when it parses)",
    )
    return ap


def method_params(args: argparse.Namespace, known: dict) -> dict:
    params = {p: getattr(args, f) for f, p in FLAGS.items() if p in known}
    if "rotation_augment" in known:
        params["rotation_augment"] = not args.no_rotation_augment
    if "human" in known:
        params["human"] = args.human
    if "calibration" in known and args.calibration is not None:
        params["calibration"] = str(args.calibration)
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep or name not in known:
            raise ValueError(f"--set {item!r}: use NAME=VALUE with one of {sorted(known)}")
        try:
            params[name] = json.loads(value)
        except json.JSONDecodeError:
            params[name] = value
    return params


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        cls = method_class(args.method)
        if cls.targets == "none":
            raise ValueError(f"method {args.method!r} learns nothing: run it without a model")
        method = cls(**method_params(args, cls().get_params()))
        rec = relabel(load_recording(args.recording), class_map(args.classes))
        human = load_hand(args.human)
        if rec.has_glove and rec.glove_layout and rec.glove_layout != human.name:
            raise ValueError(
                f"the recording's glove layout is {rec.glove_layout!r}, the human model is "
                f"{human.name!r} (pass --human)"
            )
        if cls.targets == "labels":
            y = None
        elif not rec.has_glove:
            print("  the recording has no glove data: targets left out", flush=True)
            y = None
        elif cls.targets == "subspace":
            y = human_map(human, args.calibration).to_subspace(rec.glove_at_emg())
        else:
            y = rec.glove_at_emg()
        t0 = time.perf_counter()
        method.fit(
            rec.emg,
            y,
            labels=rec.labels,
            label_names=rec.label_names,
            rate_hz=rec.rate_hz,
            progress=lambda m: print(f"  {m}", flush=True),
        )
        fit_s = time.perf_counter() - t0
        path = save_method(method, args.out)
    except (RecordingError, HandModelError, CalibrationError, ArtifactError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    summary = getattr(method, "summary_", None) or getattr(
        getattr(method, "model_", None), "summary", {}
    )
    print(json.dumps({k: v for k, v in summary.items() if k != "recording_meta"}))
    print(f"saved {cls.name} model to {path} (fitted in {fit_s:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
