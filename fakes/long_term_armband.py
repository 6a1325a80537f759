"""Small sessions in the layout of the long-term armband dataset (Kanoga et al. 2020):
``sub<S>/day<D>/D<D>M<m>T<t>.csv``, each a 1.5 s segment at 200 Hz of 8 channels, one file per
motion m and trial t. Made by the synthetic operator (motion 1 free motion, 2 spread, 3
contraction), the band put on again every day and turned by a given number of electrodes.
Not real data: for tests that must run without ../shared."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from common.hand_model import HandModel
from services.emg_source.simulated_operator.operator import Segment
from services.emg_source.simulated_operator.session_file import record_synthetic

SEGMENT_S = 1.5  # the dataset's
MOTIONS = {1: "free", 2: "spread", 3: "contraction"}


def write_day(
    folder: Path,
    human: HandModel,
    day: int,
    turn: int = 0,
    trials: int = 4,
    operator: int = 3,
    segment_s: float = SEGMENT_S,
) -> Path:
    """One day's folder: every motion's ``trials`` segments of ``segment_s``, the band turned
    by ``turn`` electrodes."""
    out = folder / f"day{day}"
    out.mkdir(parents=True, exist_ok=True)
    script = [Segment(kind, segment_s) for _ in range(trials) for kind in MOTIONS.values()]  # type: ignore[arg-type]
    rec = record_synthetic(human, script, operator=operator, seed=100 + day, band_turn=turn)
    n = round(segment_s * rec.rate_hz)
    for i, (t, m) in enumerate((t, m) for t in range(1, trials + 1) for m in MOTIONS):
        rows = rec.emg[i * n : (i + 1) * n].astype(float) / 128.0  # the dataset's floats
        np.savetxt(out / f"D{day}M{m}T{t}.csv", rows, delimiter=",", fmt="%.5f")
    return out
