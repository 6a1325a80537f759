"""How much faster than real time the pick-and-place study runs on this machine.

Run:  .venv/bin/python bench/pick_place_speed.py [--repeats 3]
Prints (a) the rig alone: simulated seconds per wall second of the arm, the hand and an object
(100 Hz control, 5 physics steps each, the arm's inverse kinematics every period), median of
the repeats; (b) the whole pipeline: `teleop experiment` with one operator, the dataglove and
three objects (emg_source, decoder, mapper, robot_bridge over a router, lockstep), its
simulated time over its wall time, median of the repeats.
"""

from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from services.robot_bridge.sim.objects import BY_NAME
from services.robot_bridge.sim.pick_place_scene import PickPlaceScene


def rig_alone(seconds: float = 5.0) -> float:
    scene = PickPlaceScene()
    scene.load(BY_NAME["can"])
    t = time.perf_counter()
    for k in range(round(seconds * 100)):
        scene.set_wrist_target([0.05 + 0.1 * np.sin(k / 100), -0.15, 0.8])
        scene.step(5)
        scene.observe(k / 100)
    wall = time.perf_counter() - t
    scene.close()
    return seconds / wall


def pipeline() -> float:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with tempfile.TemporaryDirectory() as d:
        argv = [sys.executable, "-m", "teleop.cli", "experiment", "--operators", "1",
                "--methods", "glove", "--objects", "3", "--out", d,
                "--port", str(port)]  # fmt: skip
        subprocess.run(argv, check=True, capture_output=True)
        run = json.loads((Path(d) / "table.json").read_text())["run"]
    return run["simulated_time_s"] / run["wall_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    alone = [rig_alone() for _ in range(args.repeats)]
    print(f"rig alone: {np.median(alone):.1f}x real time (median of {args.repeats})")
    whole = [pipeline() for _ in range(args.repeats)]
    print(f"whole pipeline (glove, 3 objects): {np.median(whole):.1f}x real time, "
          f"wall time included start-up (median of {args.repeats})")  # fmt: skip


if __name__ == "__main__":
    main()
