"""The command line of `teleop train`: its parser alone, importing nothing heavy, so that
`--help` and a wrong argument answer at once (train.py imports the learning code)."""

from __future__ import annotations

import argparse
from pathlib import Path

from common.arguments import ArgumentParser, add_glove_args
from common.method_registry import method_names
from common.recording_files import add_reading_args
from services.decoder.feature_specs import FEATURE_SETS
from services.decoder.learner_params import KRR_SOLVERS, LearnerParams
from services.decoder.settings import DECODER_SETTINGS

_L = LearnerParams()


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
    add_glove_args(ap)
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
        "it the defaults that held up on real recordings (docs/real_recordings.md)",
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
        default=None,
        help="pca: the fraction of the glove's variance its PCA keeps (default: the method's)",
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
