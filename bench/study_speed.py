"""How much faster than real time the whole pick-and-place study runs here, training included.

Run:  .venv/bin/python bench/study_speed.py [--repeats 2] [--operators 1] [--objects 4]
        [--methods hybrid,pca,pose_force,glove] [--jobs 2] [--modes in-process,zenoh]
Each repeat runs `teleop experiment` once per mode, alternating, in a fresh folder (so the
models are trained anew) and prints its simulated seconds (timed trials, practice left out)
per wall second (training, practice and report included), then the median per mode and the
hours the full study (5 operators x the methods x 13 objects) would take at that speed.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from teleop.launch.processes import free_port


def one_run(args, mode: str) -> tuple[float, float]:
    """(real-time factor, simulated s) of one study."""
    with tempfile.TemporaryDirectory() as d:
        argv = [sys.executable, "-m", "teleop.cli", "experiment", "--operators",
                str(args.operators), "--methods", args.methods, "--objects", str(args.objects),
                "--jobs", str(args.jobs), "--out", d, "--port", str(free_port())]  # fmt: skip
        if mode == "in-process":
            argv.append("--in-process")
        subprocess.run(argv, check=True, capture_output=True)
        run = json.loads((Path(d) / "table.json").read_text())["run"]
    return run["simulated_time_s"] / run["wall_time_s"], run["simulated_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--operators", type=int, default=1)
    ap.add_argument("--objects", type=int, default=4)
    ap.add_argument("--methods", default="hybrid,pca,pose_force,glove")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--modes", default="in-process,zenoh")
    args = ap.parse_args()
    modes = args.modes.split(",")
    factors: dict[str, list[float]] = {m: [] for m in modes}
    sims: dict[str, list[float]] = {m: [] for m in modes}
    for k in range(args.repeats):
        for mode in modes:
            factor, sim = one_run(args, mode)
            factors[mode].append(factor)
            sims[mode].append(sim)
            print(f"repeat {k + 1} {mode}: {sim:.0f} s simulated, {factor:.1f}x real time")
    methods = len(args.methods.split(","))
    for mode in modes:
        med = statistics.median(factors[mode])
        per_trial = statistics.median(sims[mode]) / (args.operators * methods * args.objects)
        full_h = 5 * methods * 13 * per_trial / med / 3600
        print(
            f"{mode}: median {med:.1f}x real time over {args.repeats} repeats; the full study "
            f"(5 operators x {methods} methods x 13 objects, {per_trial:.0f} s a trial) would "
            f"take about {full_h:.1f} h"
        )
    if len(modes) == 2:
        a, b = (statistics.median(factors[m]) for m in modes)
        print(f"{modes[0]} / {modes[1]}: {a / b:.2f}x")


if __name__ == "__main__":
    main()
