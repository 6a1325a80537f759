"""Run the synthetic operator offline (faster than real time) and save a recording."""

from __future__ import annotations

import time

import numpy as np

from common.hand_model import HandModel
from common.recording import Recording
from services.emg_source.simulated_operator.forward_model import AMPLIFIERS, Amplifier
from services.emg_source.simulated_operator.operator import (
    LABEL_NAMES,
    TYPICAL_HAND,
    HandDynamics,
    Segment,
    SyntheticOperator,
)


def record_synthetic(
    hand: HandModel,
    segments: list[Segment],
    operator: int = 0,
    seed: int = 0,
    fs_hz: float | None = None,
    glove_every: int | None = None,
    amplifier: Amplifier = AMPLIFIERS["myo"],
    band_turn: int = 0,
    dynamics: HandDynamics = TYPICAL_HAND,
) -> Recording:
    """Generate a whole script at ``fs_hz`` (default: the amplifier's rate) with the
    ``amplifier``'s electrodes and samples, the band turned by ``band_turn`` electrodes; glove
    kept every ``glove_every`` samples (default: 100 Hz); ``dynamics``: the operator's hand."""
    fs_hz = fs_hz or amplifier.rate_hz
    glove_every = glove_every or max(1, round(fs_hz / 100.0))
    op = SyntheticOperator(
        hand,
        segments,
        operator=operator,
        seed=seed,
        fs_hz=fs_hz,
        amplifier=amplifier,
        band_turn=band_turn,
        dynamics=dynamics,
    )
    chunk = op.generate(op.total_samples)
    t0 = time.time_ns()
    stamps = t0 + np.rint(np.arange(len(chunk.emg)) * 1e9 / fs_hz).astype(np.int64)
    return Recording(
        emg=chunk.emg,
        emg_stamp_ns=stamps,
        labels=chunk.labels,
        glove_rad=chunk.glove_rad[::glove_every],
        glove_stamp_ns=stamps[::glove_every],
        rate_hz=fs_hz,
        label_names=LABEL_NAMES,
        glove_layout=hand.name,
        meta={
            "source": "synthetic",
            "operator": operator,
            "seed": seed,
            "amplifier": amplifier.name,
        },
        sample_type=amplifier.sample_type,
        units=amplifier.units,
    )
