"""How long the band's recalibration takes: `teleop train --update` on 15 s of a turned band.

Run:  .venv/bin/python bench/recalibration_time.py [--runs 5] [--minutes 2]
A Method 1 model is fitted on a synthetic ``--minutes`` session (not timed); a 15 s
recalibration of the band turned by two electrodes is recorded; then, ``--runs`` times, the
update in process (rotation estimate, features, forest) and once the whole command as a user
runs it (start-up, imports, reading, saving). Prints the medians and the slowest run, in
seconds. Target: the whole command under 10 s on the 2-core test machine.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording, update_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import (
    recalibration_protocol,
    training_protocol,
)
from services.emg_source.simulated_operator.session_file import record_synthetic


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="in-process updates timed")
    ap.add_argument("--minutes", type=float, default=2.0, help="the model's training session")
    args = ap.parse_args()
    human = load_hand("human")
    with threadpool_limits(limits=1), tempfile.TemporaryDirectory() as tmp:
        rec = record_synthetic(human, training_protocol(minutes=args.minutes), operator=1, seed=1)
        model = fit_recording(HybridMethod(), rec, SubspaceMap.for_hand(human))
        short = record_synthetic(human, recalibration_protocol(), operator=1, seed=2, band_turn=2)
        times = []
        for _ in range(args.runs):
            t = time.perf_counter()
            new = update_recording(model, short)
            times.append(time.perf_counter() - t)
        assert new.anchor_.rotation == 2, "the turn was not found"
        model_path, short_path = Path(tmp) / "m.npz", Path(tmp) / "short.mcap"
        model.save(model_path)
        short.save(short_path)
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "teleop.cli", "train", str(short_path), "--update",
             str(model_path), "--out", str(Path(tmp) / "new.npz")],
            check=True, capture_output=True,
        )  # fmt: skip
        command_s = time.perf_counter() - t
    print(f"update in process: median {np.median(times):.2f} s, slowest {max(times):.2f} s "
          f"({args.runs} runs)")  # fmt: skip
    print(f"teleop train --update, the whole command: {command_s:.2f} s (target: under 10 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
