"""`teleop train`: fit a decoder method from a recording and save its model (no pickle)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from threadpoolctl import threadpool_limits

from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.method_registry import method_class
from common.recording import RecordingError
from common.recording_files import ReadOptions, read_recording
from services.decoder.artifact import ArtifactError, load_artifact
from services.decoder.learner_params import PAPER_SETTINGS
from services.decoder.methods.base import fit_recording, load_method, update_recording
from services.decoder.settings import DECODER_SETTINGS
from services.decoder.train_args import build_parser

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
