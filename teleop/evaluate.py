"""`teleop evaluate`: the paper's Table II (offline nRMSE and accuracy) on your own data."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import fields
from pathlib import Path

from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.recording import RecordingError
from common.recording_files import CSV_NAME, class_map, load_recording, relabel
from services.decoder.learning import LearnerParams
from services.decoder.train import assignments
from teleop.evaluation import Prepared, concat, evaluate, prepare, render


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop evaluate",
        description=(
            "Train the paper's regressors (KRR, NMF + linear regression, latent space) and "
            "classifiers (SVM, random forest) on --train and score them on every --test set "
            "(Table II): nRMSE for Method 1 (sigma, epsilon) and Method 2 (first two PCA bases "
            "of the glove) targets, accuracy for Method 1 and Method 4 classes, fit times. "
            "Reads .mcap recordings, NinaPro .mat files and CSV folders laid out as "
            "R_<rep>_C_<class>_EMG.csv (split them with --train-reps / --test-reps and name "
            "their classes with --classes)."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("--train", type=Path, nargs="+", required=True, metavar="FILE")
    ap.add_argument(
        "--test",
        type=Path,
        nargs="*",
        default=[],
        metavar="FILE",
        help="test sets (a CSV folder given to --train may be split instead)",
    )
    ap.add_argument(
        "--classes",
        default="",
        help="CSV class numbers -> method classes, e.g. rest=2,spread=1,contraction=0",
    )
    ap.add_argument("--train-reps", default="", help="CSV repetitions to train on, e.g. 0,1,2")
    ap.add_argument("--test-reps", default="", help="CSV repetitions to test on, each a test set")
    ap.add_argument("--human", default="human_cyberglove22")
    ap.add_argument("--calibration", type=Path, metavar="FILE")
    ap.add_argument("--json", type=Path, metavar="OUT", help="also write the table as JSON")
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a learner setting, as `teleop train` takes it: "
        + ", ".join(f"{f.name} ({f.default})" for f in fields(LearnerParams)),
    )
    return ap


def learner_params(items: list[str]) -> LearnerParams:
    """LearnerParams with the --set NAME=VALUE items."""
    return LearnerParams.of(assignments(items, {f.name for f in fields(LearnerParams)}))


def reps(spec: str) -> list[int]:
    try:
        return [int(r) for r in filter(None, spec.split(","))]
    except ValueError as exc:
        raise ValueError(f"repetitions {spec!r}: use numbers separated by commas") from exc


def csv_files(folder: Path, wanted: list[int]) -> dict[int, list[Path]]:
    by_rep: dict[int, list[Path]] = {}
    for f in sorted(folder.iterdir()):
        if (m := CSV_NAME.match(f.name)) and int(m[1]) in wanted:
            by_rep.setdefault(int(m[1]), []).append(f)
    missing = set(wanted) - set(by_rep)
    if missing:
        raise ValueError(f"{folder} has no files of repetitions {sorted(missing)}")
    return by_rep


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        params = learner_params(args.set)
        mapping = class_map(args.classes)
        human = human_map(load_hand(args.human), args.calibration)

        def prep(path: Path) -> Prepared:
            return prepare(relabel(load_recording(path), mapping), human, params)

        train: list[Prepared] = []
        tests: list[Prepared] = []
        for path in args.train:
            if path.is_dir() and (args.train_reps or args.test_reps):
                train += [
                    prep(f) for fs in csv_files(path, reps(args.train_reps)).values() for f in fs
                ]
                tests += [
                    concat([prep(f) for f in fs])
                    for fs in csv_files(path, reps(args.test_reps)).values()
                ]
            else:
                train.append(prep(path))
        tests += [prep(p) for p in args.test]
        if not tests:
            raise ValueError("no test sets: give --test FILE... or --test-reps for a CSV folder")
        table = evaluate(train, tests, params, progress=lambda m: print(f"  {m}", flush=True))
    except (RecordingError, HandModelError, CalibrationError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    table["train"] = [str(p) for p in args.train]
    table["test"] = [str(p) for p in args.test] or [f"repetition {r}" for r in reps(args.test_reps)]
    print(render(table))
    if args.json:
        args.json.write_text(json.dumps(table, indent=2))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
