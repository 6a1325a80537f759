"""How long every `teleop <command> --help` and one bad-argument error of each take, wall s.

Run:  .venv/bin/python bench/cli_help_time.py [--repeats 5]

Each is a fresh `python -m teleop ...` process (what a user waits for), timed `--repeats` times;
printed: the median and the slowest of each, and `python -c pass` beside them as the floor
(the interpreter's own start). The target is under 1 s each.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from teleop.cli import COMMANDS, SERVICES

BAD_ARGUMENT = "--no-such-option"


def invocations() -> list[list[str]]:
    """Every command's and service's --help, and a bad option for each."""
    names = [[c] for c in COMMANDS if c != "run"] + [["run", s] for s in SERVICES]
    return [n + ["--help"] for n in names] + [n + [BAD_ARGUMENT] for n in names]


def wall_s(argv: list[str]) -> tuple[float, int]:
    """Wall time s of one process and its exit code."""
    t = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, check=False)
    return time.perf_counter() - t, done.returncode


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs of each (default 5)")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    floor = [wall_s([sys.executable, "-c", "pass"])[0] for _ in range(args.repeats)]
    print(f"{'python -c pass (floor)':42s} median {statistics.median(floor):.2f} s")
    slowest = 0.0
    for argv in invocations():
        runs = [wall_s([sys.executable, "-m", "teleop", *argv]) for _ in range(args.repeats)]
        times = [t for t, _ in runs]
        codes = sorted({c for _, c in runs})
        slowest = max(slowest, statistics.median(times))
        print(
            f"teleop {' '.join(argv):35s} median {statistics.median(times):.2f} s  "
            f"max {max(times):.2f} s  exit {codes}",
            flush=True,
        )
    print(f"slowest median {slowest:.2f} s (target < 1 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
