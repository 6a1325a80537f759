"""`teleop train`: fit a decoder model from a recording and save it (no pickle)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.recording import RecordingError
from common.recording_files import load_recording
from services.decoder import pca_method
from services.decoder.hybrid import KRR_SOLVERS, METHOD, HybridParams, fit_hybrid


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop train",
        description=(
            "Fit Method 1 (random forest + RBF kernel ridge) from a recording with EMG, glove "
            "angles and gesture labels, e.g. one saved by "
            "`teleop run emg_source --scenario training --offline --save FILE`."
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
        choices=[METHOD, pca_method.METHOD],
        default=METHOD,
        help="hybrid: Method 1; pca: Method 2",
    )
    ap.add_argument("--variance", type=float, default=0.9, help="pca: variance the PCA keeps")
    ap.add_argument(
        "--krr-solver",
        choices=KRR_SOLVERS,
        default="subsample",
        help="subsample: exact KRR on --krr-max-samples; nystroem or exact: refit on all",
    )
    ap.add_argument("--human", default="human", help="human hand model of the glove")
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
    ap.add_argument("--trees", type=int, default=100, help="random forest size")
    ap.add_argument("--krr-max-samples", type=int, default=2000, help="KRR training samples")
    ap.add_argument(
        "--no-rotation-augment",
        action="store_true",
        help="do not teach the classifier rotated armband placements",
    )
    ap.add_argument("--seed", type=int, default=0)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rec = load_recording(args.recording)
        human = human_map(load_hand(args.human), args.calibration)
        params = HybridParams(
            filter_window_s=args.filter_window,
            filter_cutoff_hz=args.filter_cutoff,
            n_trees=args.trees,
            krr_max_samples=args.krr_max_samples,
            rotation_augment=not args.no_rotation_augment,
            krr_solver=args.krr_solver,
            seed=args.seed,
        )
        if rec.glove_layout and rec.glove_layout != human.model.name:
            raise SystemExit(
                f"error: the recording's glove layout is {rec.glove_layout!r}, "
                f"the human model is {human.model.name!r} (pass --human)"
            )

        def progress(m: str) -> None:
            print(f"  {m}", flush=True)

        if args.method == METHOD:
            model = fit_hybrid(rec, human, params, progress=progress)
        else:
            model = pca_method.fit_pca(rec, human, params, args.variance, progress=progress)
    except (RecordingError, HandModelError, CalibrationError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    model.save(args.out)
    s = model.summary
    print(json.dumps({k: v for k, v in s.items() if k != "recording_meta"}))
    print(f"saved {args.method} model to {args.out} (fitted in {s['fit_time_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
