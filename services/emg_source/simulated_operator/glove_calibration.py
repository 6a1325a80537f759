"""A simulated operator calibrated for the glove as a participant is: the five poses of
`teleop calibrate`'s protocol, each reached in ``settle_s`` and held for ``hold_s`` while the
glove's angles are averaged (common/calibration.py makes the file). Pure: no I/O, no clock."""

from __future__ import annotations

from datetime import datetime, timezone

from common.calibration import HOLD_S, SETTLE_S, CalibrationFile, make_calibration
from common.hand_model import CALIBRATION_POSES, HandModel
from services.emg_source.simulated_operator.operator import (
    TYPICAL_HAND,
    HandDynamics,
    SyntheticOperator,
)


def calibrate_operator(
    hand: HandModel,
    operator: int,
    seed: int = 0,
    fs_hz: float = 200.0,
    settle_s: float = SETTLE_S,
    hold_s: float = HOLD_S,
    dynamics: HandDynamics = TYPICAL_HAND,
) -> CalibrationFile:
    """Operator ``operator``'s calibration of the human model ``hand``: their own poses (with
    the glove's noise and their tremor, ``dynamics``), not the model's nominal ones."""
    op = SyntheticOperator(hand, None, operator, seed, fs_hz, dynamics=dynamics)
    poses, noise = {}, {}
    for name in CALIBRATION_POSES:
        op.hold_pose(name)
        op.generate(round(settle_s * fs_hz))
        glove = op.generate(round(hold_s * fs_hz)).glove_rad
        poses[name], noise[name] = glove.mean(axis=0), float(glove.std(axis=0).max())
    created = datetime.now(timezone.utc).isoformat(timespec="seconds")
    return make_calibration(hand, poses, noise, f"simulated operator {operator}", created)
