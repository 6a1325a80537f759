"""Method 1's regressor at the real size: subsample (default) vs Nystroem vs exact KRR.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/krr_scaling.py [--no-exact]
Trains on a 2-minute synthetic session, tests on another one; prints fit time and nRMSE of
sigma and epsilon per solver, and the ratio to exact KRR fitted on all normal samples (alpha and
gamma come from the same cross-validation for all three). Exact KRR needs ~2.6 GB here.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import emg_features, regression_mask
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic


def nrmse(pred: np.ndarray, true: np.ndarray) -> float:
    return float(np.sqrt(np.mean((pred - true) ** 2)) / (true.max() - true.min()))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-exact", action="store_true", help="skip exact KRR on all samples")
    args = ap.parse_args()
    human = load_hand("human")
    hm = SubspaceMap.for_hand(human)
    train = record_synthetic(human, training_protocol(), seed=1)
    test = record_synthetic(human, training_protocol(), seed=2)
    solvers = ["subsample", "nystroem"] + ([] if args.no_exact else ["exact"])
    rows = {}
    for solver in solvers:
        t = time.perf_counter()
        model = fit_recording(HybridMethod(krr_solver=solver), train, hm)
        fit_s = time.perf_counter() - t
        params = LearnerParams.of(model.get_params())
        x = emg_features(test.emg, test.rate_hz, params)
        y = hm.to_subspace(test.glove_at_emg())[:, 1:]
        mask = regression_mask(test.labels, 0, test.rate_hz, params)
        pred = model.krr_.predict(x[mask])
        rows[solver] = (
            fit_s,
            nrmse(pred[:, 0], y[mask, 0]),
            nrmse(pred[:, 1], y[mask, 1]),
            model.summary_["regression_samples"],
        )
        print(
            f"{solver:<10} fit {fit_s:6.1f} s (whole Method 1)  regression samples "
            f"{rows[solver][3]:>6}  nRMSE sigma {rows[solver][1]:.4f}  "
            f"epsilon {rows[solver][2]:.4f}",
            flush=True,
        )
    if "exact" in rows:
        for solver in solvers[:-1]:
            ratio = [rows[solver][k] / rows["exact"][k] for k in (1, 2)]
            print(f"{solver} / exact nRMSE: sigma {ratio[0]:.3f}, epsilon {ratio[1]:.3f}")


if __name__ == "__main__":
    main()
