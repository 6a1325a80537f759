"""`teleop evaluate` on one 2-minute training session and three test sessions, quiet and busy.

Run:  .venv/bin/python -m bench.evaluate_speed [--runs 3] [--no-busy]

Makes four synthetic Method 1 sessions (2 minutes each, with glove), then times the whole
`teleop evaluate` command (reading, features, the three regressors for two targets, the SVM,
the forest and the MAV baseline) ``--runs`` times on a quiet machine and ``--runs`` times with
a CPU hog on every core, alternating, and prints the medians, their ratio and the table's
scores (so a faster setting that costs accuracy shows). The command runs with its default
``--threads 1``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common.hand_model import load_hand
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic


def spin(stop) -> None:
    """Burn one core until ``stop`` is set."""
    while not stop.is_set():
        sum(i * i for i in range(10_000))


def evaluate_once(paths: list[Path], out: Path) -> float:
    """Wall seconds of one `teleop evaluate --train A --test B C D`."""
    cmd = [sys.executable, "-m", "teleop.cli", "evaluate", "--train", str(paths[0])]
    cmd += ["--test", *map(str, paths[1:]), "--json", str(out)]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--runs", type=int, default=3, help="runs per condition")
    ap.add_argument("--no-busy", action="store_true", help="skip the runs with a CPU hog")
    args = ap.parse_args()
    human = load_hand("human")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = [
            record_synthetic(human, training_protocol(2.0), seed=seed).save(
                folder / f"s{seed}.mcap"
            )
            for seed in (1, 2, 3, 4)
        ]
        out = folder / "table.json"
        times: dict[str, list[float]] = {"quiet": [], "busy": []}
        for _ in range(args.runs):
            times["quiet"].append(evaluate_once(paths, out))
            if args.no_busy:
                continue
            stop = multiprocessing.Event()
            hogs = [
                multiprocessing.Process(target=spin, args=(stop,), daemon=True)
                for _ in range(os.cpu_count() or 1)
            ]
            for h in hogs:
                h.start()
            try:
                times["busy"].append(evaluate_once(paths, out))
            finally:
                stop.set()
                for h in hogs:
                    h.join(5)
        table = json.loads(out.read_text())
    for name, values in times.items():
        if values:
            print(f"{name:6} median {statistics.median(values):6.1f} s  runs {values}")
    if times["busy"]:
        ratio = statistics.median(times["busy"]) / statistics.median(times["quiet"])
        print(f"busy / quiet: {ratio:.2f}")
    print("fit times of the last run (s):", table["fit_time_s"])
    print("KRR nRMSE method1:", table["regression"]["method1"]["KRR"])
    print("KRR nRMSE method2:", table["regression"]["method2"]["KRR"])
    print("classifiers method1:", table["classification"]["method1"])


if __name__ == "__main__":
    main()
