"""The regressors' log-amplitude context features: streaming equals offline, time constants
and peak holds in seconds, an amplitude never rectified again."""

import numpy as np
import pytest

from services.decoder.context_features import ContextFeatures, fitted_floor
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import extractor, resolved_spec


def features(rate_hz=100.0, kind="amplitude", taus=(0.1, 1.0), holds=()):
    return ContextFeatures(rate_hz, 3, kind, 0.01, taus, 0.1, 0.5, 2.0, holds)


@pytest.mark.parametrize("step", [1, 7, 40, 500])
def test_frame_by_frame_equals_the_whole_recording(step):
    x = np.abs(np.random.default_rng(0).normal(size=(500, 3)))
    x[200:] *= 0.01  # a contraction, then quiet: the holds fall
    whole = features(holds=(0.5, 3.0))(x)
    f = features(holds=(0.5, 3.0))
    chunks = np.vstack([f(x[i : i + step]) for i in range(0, 500, step)])
    np.testing.assert_allclose(chunks, whole, atol=1e-9)
    assert whole.shape == (500, 15)


def test_a_peak_hold_rises_at_once_and_falls_one_log_unit_per_hold_time():
    def hold_after_a_step(rate_hz):
        x = np.r_[np.full((int(rate_hz), 3), 1.0), np.zeros((int(3 * rate_hz), 3))]
        out = features(rate_hz, taus=(), holds=(2.0,))(x)
        z, h = out[:, :3], out[:, 3:]
        assert np.all(h >= z - 1e-12)  # never below the log amplitude
        peak = np.log(1.01)
        assert h[int(rate_hz) - 1, 0] == pytest.approx(peak)  # held as soon as reached
        return h[int(3 * rate_hz) - 1, 0], peak  # 2 s after the contraction stopped

    for rate in (100.0, 2000.0):
        held, peak = hold_after_a_step(rate)
        # 2 s (one hold time) after the end: one log unit lower, whatever the rate
        assert held == pytest.approx(peak - 1.0, abs=2.0 / rate)
    with pytest.raises(ValueError, match="peak holds must be positive seconds"):
        features(holds=(0.0,))


def test_an_amplitude_is_smoothed_not_rectified_and_logged_with_its_floor():
    x = np.full((50, 3), 0.5)
    x[:, 1] = 0.0
    out = features()(x)
    np.testing.assert_allclose(out[-1, :3], np.log([0.51, 0.01, 0.51]))
    # a negative "amplitude" (a bad sensor) is clipped, not turned positive
    assert features()(-x)[-1, 0] == pytest.approx(np.log(0.01))


def test_time_constants_are_seconds_at_any_rate():
    def after_one_tau(rate_hz):
        x = np.r_[np.zeros((int(rate_hz), 3)), np.ones((int(rate_hz), 3))]
        out = features(rate_hz, taus=(0.5,))(x)
        z0, z1 = np.log(0.01), np.log(1.01)
        return (out[int(1.5 * rate_hz) - 1, 3] - z0) / (z1 - z0)

    # one time constant after the step: the same share at every rate, near 1 - 1/e (a little
    # less: the 0.1 s moving average ramps the amplitude up first)
    shares = [after_one_tau(rate) for rate in (100.0, 200.0, 2000.0)]
    assert max(shares) - min(shares) < 0.01
    assert 1 - np.exp(-0.4 / 0.5) < shares[0] < 1 - np.exp(-1.0)


def test_raw_emg_is_rectified_by_the_envelope_first():
    rng = np.random.default_rng(1)
    raw = rng.normal(size=(400, 3))
    out = features(kind="raw")(raw)
    assert np.all(np.isfinite(out)) and out[200:, 0].mean() > np.log(0.3)


def test_floor_is_one_value_for_every_channel():
    a = np.abs(np.random.default_rng(2).normal(size=(1000, 4))) * [1, 2, 3, 4]
    floor = fitted_floor(a, 0.01)
    assert floor == pytest.approx(0.01 * np.median(np.percentile(a, 99, axis=0)))


def test_auto_features_follow_the_signal_and_unknown_ones_are_named():
    assert resolved_spec("auto", "raw") == "tdpsd"
    assert resolved_spec("auto", "amplitude") == "context"
    with pytest.raises(ValueError, match="signal 'rms' is not one of raw, amplitude"):
        resolved_spec("auto", "rms")
    with pytest.raises(ValueError, match="feature 'bogus'"):
        resolved_spec("bogus")
    params = LearnerParams()
    blocks = 1 + len(params.context_time_constants_s) + len(params.context_hold_s)
    assert extractor(100.0, 10, params, "context", "amplitude", 0.01).width == 10 * blocks
