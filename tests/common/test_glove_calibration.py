"""Raw glove readings to angles: the joint limits' default and a recording's own ranges."""

import numpy as np
import pytest

from common.glove_calibration import GloveCalibration
from common.hand_model import load_hand


def test_a_recordings_robust_range_spans_the_joint_limits():
    hand = load_hand("human_cyberglove22")
    rng = np.random.default_rng(0)
    raw = rng.uniform(60, 200, (5000, 22))
    raw[:, 3] = rng.uniform(100, 110, 5000)  # a sensor the recording hardly moved
    raw[10, 0] = 255  # a glitch
    angles = GloveCalibration.from_readings(raw, hand).angles(raw)
    lo, hi = np.percentile(angles, [1, 99], axis=0)
    moved = np.arange(22) != 3
    np.testing.assert_allclose(lo[moved], hand.lower_rad[moved], atol=1e-6)
    np.testing.assert_allclose(hi[moved], hand.upper_rad[moved], atol=1e-6)
    # the still sensor keeps a quarter of the byte range as its span: not blown up
    span = hand.upper_rad[3] - hand.lower_rad[3]
    assert np.ptp(angles[:, 3]) < 0.2 * span
    with pytest.raises(ValueError, match="expected \\(n, 22\\) glove readings"):
        GloveCalibration.from_readings(raw[:, :5], hand)


def test_the_default_spreads_the_byte_range_over_the_limits():
    hand = load_hand("human_cyberglove22")
    cal = GloveCalibration.default_for(hand)
    np.testing.assert_allclose(cal.angles(np.full(22, 1.0)), hand.lower_rad, atol=1e-9)
    np.testing.assert_allclose(cal.angles(np.full(22, 255.0)), hand.upper_rad, atol=1e-9)
