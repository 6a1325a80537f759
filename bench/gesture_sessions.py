"""Method 1's gesture classifier on real armband sessions of later days, against a plain
"MAV 200 ms + random forest", all fitted and scored on the same samples.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/gesture_sessions.py \
          ../shared/data/kanoga_longterm/data

The folder holds sub<S>/day<D>/D<D>M<m>T<t>.csv (Kanoga et al. 2020: 1.5 s segments at 200 Hz
of an 8-channel band, taken off and put on again every day). Per subject: trained on day 1,
scored on days 2-5, for two sets of motions (rest, hand close, wrist flexion and extension;
motions 1-8). Printed: mean accuracy over subjects and days of the default classifier (TDPSD,
no rotations), the paper's (the envelope, every rotation of the band), the envelope without
rotations, and the baseline.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from threadpoolctl import threadpool_limits

from services.decoder.learner_params import PAPER, LearnerParams
from services.decoder.learning import (
    block_scale,
    emg_features,
    random_forest,
    resolved_spec,
    training_rows,
    warm_up_samples,
)

RATE_HZ = 200.0
CHANNELS = 8
BASELINE = LearnerParams(features="mav", feature_window_s=0.2)
CONFIGS = {
    "default (tdpsd)": LearnerParams(features=resolved_spec("auto", "raw")),
    "paper (envelope + rotations)": PAPER,
    "envelope, no rotations": LearnerParams(features="envelope"),
}
MOTION_SETS = {"rest, close, flexion, extension": (1, 8, 2, 3), "motions 1-8": tuple(range(1, 9))}


def segments(folder: Path, subject: int, day: int, motions) -> list[tuple[np.ndarray, int]]:
    out = []
    for m in motions:
        for path in sorted((folder / f"sub{subject}" / f"day{day}").glob(f"D{day}M{m}T*.csv")):
            out.append((np.loadtxt(path, delimiter=","), m))
    return out


def features(parts, params: LearnerParams, warm: int) -> tuple[np.ndarray, np.ndarray]:
    """Each segment's features from its own start, its first ``warm`` samples left out."""
    x = [emg_features(e, RATE_HZ, params)[warm:] for e, _ in parts]
    y = [np.full(len(e) - warm, m) for e, m in parts]
    return np.vstack(x), np.concatenate(y)


def accuracy(params: LearnerParams | None, train, tests, warm: int) -> float:
    """Mean accuracy over the test days: a Method 1 forest (``params``) or the baseline."""
    p = params or BASELINE
    x, y = features(train, p, warm)
    if params is None:
        scale = block_scale(x, CHANNELS)
        model = RandomForestClassifier(n_jobs=1, random_state=0).fit(x / scale, y)
    else:
        xs, ys = training_rows(x, y, params, CHANNELS)
        scale = block_scale(xs, CHANNELS)
        model = random_forest(params).set_params(n_jobs=1).fit(xs / scale, ys)
    scores = []
    for parts in tests:
        xt, yt = features(parts, p, warm)
        scores.append(float((model.predict(xt / scale) == yt).mean()))
    return float(np.mean(scores))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="the dataset's data/ folder (sub1 ... sub5)")
    ap.add_argument("--days", default="2,3,4,5", help="test days (trained on day 1)")
    ap.add_argument(
        "--features", default="", help="more feature sets to compare, e.g. td,mav+wl (no rotations)"
    )
    args = ap.parse_args()
    configs = dict(CONFIGS)
    for spec in filter(None, args.features.split(",")):
        configs[f"{spec}, no rotations"] = LearnerParams(features=spec)
    subjects = sorted(int(p.name[3:]) for p in args.folder.glob("sub*") if p.name[3:].isdigit())
    if not subjects:
        sys.exit(f"error: {args.folder} has no sub<S> folders")
    days = [int(d) for d in args.days.split(",")]
    # the same scored samples for every row: the longest warm-up of them all
    warm = max(warm_up_samples(RATE_HZ, p) for p in [BASELINE, *configs.values()])
    with threadpool_limits(limits=1):
        for set_name, motions in MOTION_SETS.items():
            rows: dict[str, list[float]] = {}
            for s in subjects:
                train = segments(args.folder, s, 1, motions)
                tests = [segments(args.folder, s, d, motions) for d in days]
                for name, params in [*configs.items(), ("MAV 200 ms + RF", None)]:
                    rows.setdefault(name, []).append(accuracy(params, train, tests, warm))
            print(f"{set_name} (train day 1, test days {args.days}; {len(subjects)} subjects)")
            for name, values in rows.items():
                print(f"  {name:30s} mean {np.mean(values):.3f}  per subject "
                      f"{np.round(values, 3).tolist()}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
