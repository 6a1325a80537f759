"""The command line of `teleop evaluate`: its parser alone, importing nothing heavy, so that
`--help` and a wrong argument answer at once (evaluate.py imports the rest)."""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

from common.arguments import ArgumentParser, add_glove_args
from common.recording_files import add_reading_args
from services.decoder.feature_specs import FEATURE_SETS
from services.decoder.learner_params import LearnerParams


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop evaluate",
        description=(
            "Train the paper's regressors (KRR, NMF + linear regression, latent space) and "
            "classifiers (SVM, random forest) on --train and score them on every --test set "
            "(Table II): nRMSE for Method 1 (sigma, epsilon) and Method 2 (first two PCA bases "
            "of the glove) targets, accuracy and confusion matrices for Method 1 and Method 4 "
            "classes, fit times, and baselines (mean predictor, majority class, MAV 200 ms + "
            "random forest). Several subjects (--subjects) give per-subject tables and the "
            "mean +- sd over them. Reads .mcap recordings, NinaPro .mat files, CSV files and "
            "folders of R_<rep>_C_<class>[_EMG].csv (split them with --train-reps / "
            "--test-reps and name their classes with --classes)."
        ),
    )
    data = ap.add_mutually_exclusive_group(required=True)
    data.add_argument("--train", type=Path, nargs="+", metavar="FILE", help="one subject's data")
    data.add_argument(
        "--subjects",
        type=Path,
        nargs="+",
        metavar="DIR",
        help="one folder per subject: a CSV folder or one recording split by --train-reps / "
        "--test-reps, train* and test* recordings, or day<N> sessions (trained on the first)",
    )
    ap.add_argument(
        "--test",
        type=Path,
        nargs="*",
        default=[],
        metavar="FILE",
        help="test sets of --train (a recording with repetitions may be split instead)",
    )
    ap.add_argument(
        "--train-reps", default="", help="repetitions to train on, e.g. 0 or 1,3,4,6 (NinaPro)"
    )
    ap.add_argument("--test-reps", default="", help="repetitions to test on, each a test set")
    ap.add_argument(
        "--test-order",
        choices=("shuffled", "recorded"),
        default="shuffled",
        help="with --test-reps: a test set's movements in a shuffled order (the default: no "
        "feature's memory then recalls the same movement's previous repetition, which a "
        "protocol of repetitions in a row offers and a live operator does not) or in the "
        "file's order",
    )
    ap.add_argument(
        "--train-order",
        choices=("shuffled", "recorded"),
        default="shuffled",
        help="with --train-reps: the training repetitions' movements shuffled alike (the "
        "default: the model learns no cue from the file's order; a recording whose every "
        "stretch is a file of its own is left as it is) or in the file's order",
    )
    ap.add_argument(
        "--features",
        default=None,
        help="features of the classifiers: auto (the default: tdpsd on raw EMG, the "
        f"log-amplitude context on an amplitude stream), context, {', '.join(FEATURE_SETS)}, "
        "or windowed ones joined by + (mav+wl); the regressors' are "
        "--set regression_features=... (default context)",
    )
    ap.add_argument(
        "--paper",
        action="store_true",
        help="the paper's Method 1 exactly: the envelope for classifiers and regressors, "
        "every rotation of the band, uncentred KRR on 2,000 samples",
    )
    ap.add_argument(
        "--feature-window", type=float, default=0.2, metavar="S", help="window of those features"
    )
    ap.add_argument(
        "--rotations",
        choices=("on", "off"),
        default=None,
        help="train the classifiers on every rotation of the armband too (default off; on "
        "with --paper: on other days' Myo sessions it cost accuracy, flexion and extension "
        "being rotations of each other)",
    )
    ap.add_argument(
        "--paper-filter",
        action="store_true",
        help="also score KRR and the classifiers with the paper's stated filter (0.5 s, "
        "200 Hz cut-off at 5 kHz, i.e. 8 Hz on a 200 Hz stream)",
    )
    add_glove_args(ap)
    ap.add_argument(
        "--recalibrate",
        type=float,
        metavar="K",
        help="the band put on again: instead of Table II, score Method 1's classifier trained "
        "on --train on each later --test session as is, with the band's rotation found and "
        "undone, recalibrated with K seconds of that session (teleop train --update; those "
        "seconds not scored) and as a fresh model of those K seconds, beside the same-session "
        "accuracy and the staleness monitor's verdicts (docs/real_recordings.md)",
    )
    ap.add_argument(
        "--turn",
        type=int,
        metavar="N",
        help="with --recalibrate: turn the test sessions' channels by N electrodes first (a "
        "known rotation, to check that it is found)",
    )
    ap.add_argument("--json", type=Path, metavar="OUT", help="also write the table as JSON")
    ap.add_argument("--plots", type=Path, metavar="DIR", help="write a PNG report into DIR")
    ap.add_argument(
        "--cluster",
        metavar="ADDRESS",
        help="with --subjects: each subject a task of the Dask cluster whose scheduler is at "
        "ADDRESS (e.g. tcp://10.0.0.5:8786; pip install '.[cluster]'); every worker reads the "
        "folders at the paths given (a shared disk, or the same copy on each machine)",
    )
    ap.add_argument(
        "--threads",
        type=int,
        default=1,
        help="BLAS/OpenMP threads (one is fastest on a busy machine: the kernel ridge search "
        "took 8 s with one thread, 134 s with the default)",
    )
    add_reading_args(ap)
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a learner setting, as `teleop train` takes it: "
        + ", ".join(f"{f.name} ({f.default})" for f in fields(LearnerParams)),
    )
    return ap
