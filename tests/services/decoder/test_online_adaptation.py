"""The opt-in online gain adaptation: a weaker or louder electrode is brought back to the
session's level, slowly and within its bounds."""

import numpy as np
import pytest

from services.decoder.online_adaptation import (
    DEFAULT_BOUND,
    LevelTracker,
    OnlineGain,
    session_level,
)


def run(gain: OnlineGain, emg: np.ndarray, frame: int = 2) -> np.ndarray:
    return np.vstack([gain.apply(emg[i : i + frame]) for i in range(0, len(emg), frame)])


def test_a_changed_contact_is_re_centred_within_the_bounds():
    rng = np.random.default_rng(0)
    rate = 200.0
    level = np.log(np.full(4, 10.0))  # the session: RMS 10 on every electrode
    emg = rng.standard_normal((int(300 * rate), 4)) * 10.0 * np.array([1.0, 0.7, 1.4, 0.1])
    gain = OnlineGain(LevelTracker(level, rate, time_constant_s=20.0))
    out = run(gain, emg)
    np.testing.assert_allclose(np.exp(gain.levels.change[:3]), [1.0, 0.7, 1.4], rtol=0.08)
    late = np.sqrt(np.mean(out[-int(30 * rate) :] ** 2, axis=0))
    np.testing.assert_allclose(late[:3], 10.0, rtol=0.08)
    # a nearly dead electrode is lifted only as far as the bound allows
    assert late[3] == pytest.approx(1.0 * np.exp(DEFAULT_BOUND), rel=0.08)
    # slowly: the first seconds pass almost unchanged
    early = np.sqrt(np.mean(out[: int(2 * rate)] ** 2, axis=0))
    np.testing.assert_allclose(early / np.array([10.0, 7.0, 14.0, 1.0]), 1.0, rtol=0.15)


def test_the_level_of_a_session_is_its_class_balanced_mean():
    profile = np.array([[0.0, 1.0], [2.0, np.nan], [4.0, 3.0]])
    np.testing.assert_allclose(session_level(profile), [2.0, 2.0])
