"""`teleop train`: fit a decoder method from a recording and save its model (no pickle)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

from common.arguments import ArgumentParser
from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.method_registry import method_class, method_names
from common.recording import RecordingError
from common.recording_files import ReadOptions, add_reading_args, read_recording
from services.decoder.artifact import ArtifactError, load_artifact
from services.decoder.features import FEATURE_SETS
from services.decoder.learning import KRR_SOLVERS, PAPER_SETTINGS, LearnerParams
from services.decoder.methods.base import fit_recording, load_method, update_recording
from services.decoder.methods.pca import PcaMethod
from services.decoder.settings import DECODER_SETTINGS

_L = LearnerParams()

# flag -> estimator parameter, passed when the method has that parameter
FLAGS = {
    "filter_window": "filter_window_s",
    "filter_cutoff": "filter_cutoff_hz",
    "median_window": "median_window_s",
    "features": "features",
    "feature_window": "feature_window_s",
    "trees": "n_trees",
    "krr_max_samples": "krr_max_samples",
    "krr_solver": "krr_solver",
    "variance": "variance",
    "seed": "seed",
}


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop train",
        description=(
            "Fit a decoding method from a recording (EMG, glove angles, gesture labels), e.g. "
            "one from `teleop collect` or `teleop run emg_source --scenario training --offline "
            "--save FILE`, and save the model for `teleop run decoder --model FILE`."
        ),
    )
    ap.add_argument(
        "recording",
        type=Path,
        help="session: .mcap (teleop record / collect, the synthetic protocol), CSV or .mat",
    )
    ap.add_argument("--out", type=Path, required=True, help="model file to write (.npz)")
    ap.add_argument(
        "--update",
        type=Path,
        metavar="MODEL",
        help="instead of training anew, update MODEL (of --method) for a new donning of the "
        "band from this short recording of prompted classes (teleop collect --recalibrate): "
        "the band's rotation found and undone, the classifier grown again on the model's kept "
        "rows and the new ones, the regressor kept. Seconds, not minutes",
    )
    ap.add_argument(
        "--method",
        default="hybrid",
        help=f"{', '.join(m for m in method_names() if m != 'glove')} (see `teleop methods`), "
        "a plugin's name or module:Class",
    )
    ap.add_argument("--human", default="human_cyberglove22", help="human hand model of the glove")
    ap.add_argument(
        "--calibration",
        type=Path,
        metavar="FILE",
        help="operator calibration (teleop calibrate) used to project the glove into T",
    )
    g = ap.add_argument_group("method parameters (each method takes those it has)")
    g.add_argument(
        "--settings",
        choices=sorted(DECODER_SETTINGS),
        default="paper",
        help="EMG filter setting: paper (0.5 s envelope, 0.2 s median: an EMG step is "
        "half-way after ~400 ms) or low-lag (0.1 s, 0.05 s: ~100 ms, a few percent more "
        "error; bench/decoder_lag.py); the three flags below override its values",
    )
    g.add_argument("--filter-window", type=float, metavar="S", help="envelope low-pass window")
    g.add_argument("--filter-cutoff", type=float, metavar="HZ", help="envelope low-pass cutoff")
    g.add_argument(
        "--median-window",
        type=float,
        metavar="S",
        help="running median over the decoded output (the decoder's --median-window "
        "overrides it when it runs the model)",
    )
    g.add_argument(
        "--paper",
        action="store_true",
        help="the paper's Method 1 exactly (hybrid, pca): the envelope for the classifier and "
        "the regressor, every rotation of the band, uncentred KRR on 2,000 samples; without "
        "it the defaults that held up on real recordings (README, Real recordings)",
    )
    g.add_argument(
        "--features",
        default=None,
        help="hybrid: the classifier's features: auto (the default: tdpsd on raw EMG, the "
        f"log-amplitude context on an amplitude stream), context, {', '.join(FEATURE_SETS)}, "
        "or windowed ones joined by + (mav+wl); the regressor's: --set regression_features=",
    )
    g.add_argument(
        "--feature-window",
        type=float,
        default=_L.feature_window_s,
        metavar="S",
        help="window of the windowed features",
    )
    g.add_argument("--trees", type=int, default=_L.n_trees, help="random forest size")
    g.add_argument(
        "--krr-max-samples",
        type=int,
        default=None,
        help=f"KRR training samples (default {_L.krr_max_samples}; 2000 with --paper)",
    )
    g.add_argument(
        "--krr-solver",
        choices=KRR_SOLVERS,
        default=None,
        help="subsample: exact KRR on --krr-max-samples; nystroem or exact: refit on all",
    )
    g.add_argument(
        "--variance",
        type=float,
        default=PcaMethod().variance,
        help="pca: variance the PCA keeps",
    )
    g.add_argument("--seed", type=int, default=_L.seed, help="random seed")
    ap.add_argument(
        "--rotations",
        choices=("on", "off"),
        default=None,
        help="hybrid: teach the classifier every rotation of the armband too (a band put back "
        "on turned; on with --paper). Off by default: on other days' Myo sessions, where the "
        "band moved along the arm, the rotations cost accuracy",
    )
    ap.add_argument(
        "--no-rotation-augment",
        dest="rotations",
        action="store_const",
        const="off",
        help="the same as --rotations off",
    )
    ap.add_argument(
        "--threads",
        type=int,
        default=1,
        help="BLAS/OpenMP threads (one is fastest on a busy machine)",
    )
    add_reading_args(ap)
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other parameter of the method (VALUE read as JSON when it parses)",
    )
    return ap


def method_params(args: argparse.Namespace, known: dict) -> dict:
    params = {p: v for p, v in DECODER_SETTINGS[args.settings].items() if p in known}
    if args.paper:
        params.update({p: v for p, v in PAPER_SETTINGS.items() if p in known})
    params.update(
        {
            p: getattr(args, f)
            for f, p in FLAGS.items()
            if p in known and getattr(args, f) is not None
        }
    )
    if "rotation_augment" in known and args.rotations is not None:
        params["rotation_augment"] = args.rotations == "on"
    if "human" in known:
        params["human"] = args.human
    if "calibration" in known and args.calibration is not None:
        params["calibration"] = str(args.calibration)
    params.update(assignments(args.set, set(known)))
    return params


def assignments(items: list[str], known: set[str]) -> dict:
    """``--set NAME=VALUE`` items as a dict, VALUE read as JSON when it parses; ValueError
    naming the item when NAME is not in ``known``."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or name not in known:
            raise ValueError(f"--set {item!r}: use NAME=VALUE with one of {sorted(known)}")
        try:
            out[name] = json.loads(value)
        except json.JSONDecodeError:
            out[name] = value
    return out


def update_main(args: argparse.Namespace) -> int:
    """--update: the updated model, saved with what it was updated from."""
    try:
        old = load_method(args.update, args.method)
        digest = load_artifact(args.update, old.name)[0].get("digest")
        rec = read_recording(args.recording, ReadOptions.from_args(args))
        t0 = time.perf_counter()
        with threadpool_limits(limits=max(1, args.threads)):
            new = update_recording(old, rec, progress=lambda m: print(f"  {m}", flush=True))
        update = new.updates_[-1]
        update.update(model=str(args.update), model_digest=digest, recording=str(args.recording))
        path = new.save(args.out)
    except (RecordingError, HandModelError, ArtifactError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    print(json.dumps(update))
    print(f"saved the updated {old.name} model to {path} ({time.perf_counter() - t0:.1f} s)")
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.update is not None:
        return update_main(args)
    try:
        cls = method_class(args.method)
        if cls.targets == "none":
            raise ValueError(f"method {args.method!r} learns nothing: run it without a model")
        method = cls(**method_params(args, cls().get_params()))
        rec = read_recording(args.recording, ReadOptions.from_args(args))
        for notice in rec.meta.get("notices", []):
            print(f"  {notice}", flush=True)
        human = load_hand(args.human)
        if rec.has_glove and rec.glove_layout and rec.glove_layout != human.name:
            raise ValueError(
                f"the recording's glove layout is {rec.glove_layout!r}, the human model is "
                f"{human.name!r} (pass --human)"
            )
        if cls.targets in ("subspace", "joints") and not rec.has_glove:
            print("  the recording has no glove data: targets left out", flush=True)
        t0 = time.perf_counter()
        with threadpool_limits(limits=max(1, args.threads)):
            fit_recording(
                method,
                rec,
                human_map(human, args.calibration),
                progress=lambda m: print(f"  {m}", flush=True),
            )
        fit_s = time.perf_counter() - t0
        if isinstance(getattr(method, "summary_", None), dict):
            method.summary_["recording_meta"] = rec.meta
        path = method.save(args.out)
    except (RecordingError, HandModelError, CalibrationError, ArtifactError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    summary = getattr(method, "summary_", None) or {}
    print(json.dumps({k: v for k, v in summary.items() if k != "recording_meta"}))
    print(f"saved {cls.name} model to {path} (fitted in {fit_s:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
