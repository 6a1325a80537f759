"""The regressors' settings chosen leave-one-subject-out on real recordings (NinaPro DB1).

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/loso_regression.py ../shared/data/ninapro_db1

For each subject S of the folder's S<k>_A1_E1.mat files, every candidate setting below is
scored (KRR on the training repetitions 1,3,4,6,8,9,10, tested on 2,5,7, as `teleop evaluate`
does) on the *other* subjects; the candidate with the lowest median ratio to the mean predictor
(over Method 1's sigma and epsilon and Method 2's two bases) is then scored on S. Printed: each
candidate's ratios per subject, the candidate each fold chose, and the held-out ratios, whose
median is the honest estimate of what the chosen setting does on a new person.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from common.calibration import human_map
from common.hand_model import load_hand
from common.recording_files import ReadOptions
from services.decoder.learner_params import PAPER, LearnerParams
from teleop.evaluation.evaluate import build_parser, load_subject
from teleop.evaluation.table_ii import evaluate, ratios

DEFAULT = LearnerParams(features="auto")
CANDIDATES: dict[str, tuple[LearnerParams, str | None]] = {
    "default": (DEFAULT, None),
    "paper": (replace(PAPER, features="envelope"), None),
    "no history": (replace(DEFAULT, context_time_constants_s=(), context_hold_s=()), None),
    "no peak hold": (replace(DEFAULT, context_hold_s=()), None),
    "hold 1.5 s": (replace(DEFAULT, context_hold_s=(1.5,)), None),
    "hold 6 s": (replace(DEFAULT, context_hold_s=(6.0,)), None),
    "coarser history": (replace(DEFAULT, context_time_constants_s=(0.1, 0.3, 1.0)), None),
    "history to 3 s": (replace(DEFAULT, context_time_constants_s=(0.1, 0.3, 1.0, 3.0)), None),
    "floor 0.1 %": (replace(DEFAULT, log_floor_fraction=0.001), None),
    "contiguous folds": (replace(DEFAULT, cv_block_s=0.0), None),
    "glove from recording": (DEFAULT, "recording"),
    "trained in file order": (DEFAULT, None),
}
IN_FILE_ORDER = {"trained in file order"}  # trained on the file's order (the others: shuffled)
COLUMNS = (
    ("method1", "sigma"),
    ("method1", "epsilon"),
    ("method2", "basis1"),
    ("method2", "basis2"),
)


def krr_ratios(
    path: Path, params: LearnerParams, glove: str | None, train_order: str, order: str
) -> np.ndarray:
    """KRR's ratio to the mean predictor (4,) on one subject's file, its training and test
    sets' movements in ``train_order`` and ``order`` (`teleop evaluate --train-order`,
    `--test-order`)."""
    args = build_parser().parse_args(
        ["--train", str(path), "--train-reps", "1,3,4,6,8,9,10", "--test-reps", "2,5,7"]
        + ["--test-order", order, "--train-order", train_order]
    )
    options = replace(ReadOptions.from_args(args), glove_calibration=glove)
    subject = load_subject(path.stem, [path], [], args, options)
    human = human_map(load_hand(args.human), None)
    train, tests = subject.prepared(human, params)
    table = ratios(evaluate(train, tests, params, baseline=False))
    return np.array([table[t]["KRR"][c] for t, c in COLUMNS])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="a folder of NinaPro DB1 S<k>_A1_E1.mat files")
    ap.add_argument("--only", nargs="*", default=None, help="candidates to compare")
    ap.add_argument(
        "--test-order",
        choices=("shuffled", "recorded"),
        default="shuffled",
        help="the test sets' movements shuffled (the default, as teleop evaluate) or in the "
        "file's order, where a memory of seconds recalls the previous repetition",
    )
    args = ap.parse_args()
    files = sorted(args.folder.glob("S*_A1_E1.mat"))
    if len(files) < 3:
        sys.exit(f"error: {args.folder} needs at least 3 subjects' S<k>_A1_E1.mat files")
    names = args.only or list(CANDIDATES)
    scores: dict[str, dict[str, np.ndarray]] = {}
    with threadpool_limits(limits=1):
        for name in names:
            t = time.perf_counter()
            params, glove = CANDIDATES[name]
            train_order = "recorded" if name in IN_FILE_ORDER else "shuffled"
            scores[name] = {
                f.stem: krr_ratios(f, params, glove, train_order, args.test_order) for f in files
            }
            per = np.array(list(scores[name].values()))
            print(f"{name:22s} median {np.median(per, axis=0).round(3)} (sigma, epsilon, "
                  f"basis1, basis2) worst {per.max(axis=0).round(3)}  "
                  f"{time.perf_counter() - t:.0f} s", flush=True)  # fmt: skip
    held_out = []
    for f in files:
        others = [g.stem for g in files if g != f]
        chosen = min(names, key=lambda n: np.median([np.median(scores[n][o]) for o in others]))
        held_out.append(scores[chosen][f.stem])
        print(f"held out {f.stem}: chose {chosen!r} on the others; its ratios "
              f"{scores[chosen][f.stem].round(3)}")  # fmt: skip
    print(f"held-out median {np.median(held_out, axis=0).round(3)} (sigma, epsilon, basis1, "
          f"basis2), worst {np.max(held_out, axis=0).round(3)}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
