"""The prompted timetables: the training protocol's holds and the short recalibration's."""

import pytest

from common.training_protocol import recalibration_schedule, training_schedule
from services.emg_source.simulated_operator.scenarios import recalibration_protocol


def test_a_recalibration_prompts_each_gesture_once_with_free_motion_around():
    holds, length_s = recalibration_schedule(hold_s=3.0, gestures=("spread", "contraction"))
    assert holds == [(3.0, 6.0, "spread"), (9.0, 12.0, "contraction")] and length_s == 15.0
    segments = recalibration_protocol()
    assert sum(s.duration_s for s in segments) == pytest.approx(length_s)
    assert [s.kind for s in segments] == ["free", "spread", "free", "contraction", "free"]
    with pytest.raises(ValueError, match="positive"):
        recalibration_schedule(hold_s=0.0)


def test_the_training_protocol_alternates_its_gestures():
    holds = training_schedule(minutes=1.0, interval_s=30.0, hold_s=3.0, repeats=2)
    assert [g for *_, g in holds] == ["spread", "spread", "contraction", "contraction"]
    assert all(end - start == 3.0 for start, end, _ in holds)
