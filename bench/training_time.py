"""Method 1's training time on a 2-minute session, and what it costs in accuracy.

Run:  .venv/bin/python bench/training_time.py [--operators 2] [--minutes 2]
        [--set NAME=VALUE ...]
For each synthetic operator: a training and a test session of ``--minutes``; Method 1 is
fitted (cross-validation included, one BLAS thread) with today's defaults and with each
--set variant (default: every tree on all rows, the setting before ``tree_max_samples``), and
decodes the test session frame by frame as live. Prints, per variant, the median fit time, the
mean nRMSE of (sigma, epsilon) against the glove and the gesture accuracy; ratios to the
defaults come from the same run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording, nrmse
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.emg_source.simulated_operator.session_file import record_synthetic


def setting(text: str) -> tuple[str, object]:
    name, _, value = text.partition("=")
    if not value:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=VALUE")
    return name, None if value == "None" else type(HybridMethod().get_params()[name])(value)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--operators", type=int, default=2, help="synthetic operators")
    ap.add_argument("--minutes", type=float, default=2.0, help="length of each session")
    ap.add_argument("--set", type=setting, action="append", metavar="NAME=VALUE",
                    help="a variant of one setting (repeat for more)")  # fmt: skip
    args = ap.parse_args()
    threadpool_limits(1)
    human = load_hand("human")
    hm = SubspaceMap.for_hand(human)
    protocol = SCENARIOS["training"][0](args.minutes)
    sessions = [
        (record_synthetic(human, protocol, operator=o, seed=10 + o),
         record_synthetic(human, protocol, operator=o, seed=50 + o))
        for o in range(args.operators)
    ]  # fmt: skip
    variants = {"defaults": {}}
    for name, value in args.set or [("tree_max_samples", None)]:
        variants[f"{name}={value}"] = {name: value}
    rows = {}
    for label, params in variants.items():
        fit_s, errors, accuracy = [], [], []
        for train, test in sessions:
            t = time.perf_counter()
            model = fit_recording(HybridMethod(**params), train, hm)
            fit_s.append(time.perf_counter() - t)
            psi, gesture = model.decode(test.emg)
            truth = hm.to_subspace(test.glove_at_emg())
            errors.append(nrmse(psi[:, 1:], truth[:, 1:]).mean())
            known = test.labels >= 0
            named = np.asarray(test.label_names)[test.labels[known]]
            accuracy.append((gesture[known].astype(str) == named).mean())
        rows[label] = (np.median(fit_s), np.mean(errors), np.mean(accuracy))
        print(f"{label:<24} fit {rows[label][0]:5.2f} s  nRMSE {rows[label][1]:.4f}  "
              f"gesture accuracy {rows[label][2]:.3f}", flush=True)  # fmt: skip
    base = rows["defaults"]
    for label, (fit, err, _) in rows.items():
        if label != "defaults":
            print(f"{label}: fit {fit / base[0]:.2f}x the defaults' time, "
                  f"nRMSE {err / base[1]:.3f}x")  # fmt: skip


if __name__ == "__main__":
    main()
