"""The one-call frame path equals the envelope of the whole stream and scikit-learn's forest
and kernel ridge on it, for every frame length and with either model missing."""

import numpy as np
import pytest
from scipy import signal
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_ridge import KernelRidge
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from services.decoder.features import EnvelopeFeatures, WindowFeatures
from services.decoder.frame_models import FrameModels
from services.decoder.packed_models import PackedForest, PackedKernelRidge

RATE_HZ, CHANNELS = 200.0, 8


@pytest.fixture(scope="module")
def stream_and_models():
    rng = np.random.default_rng(3)
    emg = rng.integers(-128, 128, size=(1200, CHANNELS)).astype(float)
    emg[600:] *= 0.2
    env = EnvelopeFeatures(RATE_HZ, CHANNELS, 0.5, 2.0)(emg)
    labels = (env[:, 0] > np.median(env[:, 0])).astype(int) + (env[:, 3] > env[:, 4])
    rf = RandomForestClassifier(13, min_samples_leaf=5, random_state=0).fit(env, labels)
    y = np.c_[env[:, 1] / 50, env[:, 2] * env[:, 5] / 2500]
    krr = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", alpha=0.1, gamma=0.1))
    krr.fit(env[::4], y[::4])
    return emg, env, rf, krr


def frames(emg: np.ndarray, k: int):
    return [emg[i : i + k] for i in range(0, len(emg) - k + 1, k)]


@pytest.mark.parametrize("k", [1, 2, 5, 20, 32, 33, 150])
def test_each_frame_equals_the_whole_stream_through_scikit_learn(stream_and_models, k):
    emg, env, rf, krr = stream_and_models
    models = FrameModels(
        EnvelopeFeatures(RATE_HZ, CHANNELS, 0.5, 2.0),
        PackedForest.from_sklearn(rf),
        PackedKernelRidge.from_sklearn(krr),
    )
    for i, frame in enumerate(frames(emg, k)):
        got = models(frame)
        newest = env[(i + 1) * k - 1][None]
        np.testing.assert_allclose(got.envelope, newest, atol=1e-9)
        np.testing.assert_allclose(got.proba, rf.predict_proba(got.envelope)[0], atol=1e-12)
        np.testing.assert_allclose(got.regression, krr.predict(got.envelope)[0], atol=1e-9)


def test_either_model_may_be_missing(stream_and_models):
    emg, env, rf, krr = stream_and_models
    forest_only = FrameModels(
        EnvelopeFeatures(RATE_HZ, CHANNELS, 0.5, 2.0), PackedForest.from_sklearn(rf), None
    )
    krr_only = FrameModels(
        EnvelopeFeatures(RATE_HZ, CHANNELS, 0.5, 2.0), None, PackedKernelRidge.from_sklearn(krr)
    )
    for frame in frames(emg[:200], 2):
        a, b = forest_only(frame), krr_only(frame)
        assert a.regression is None and b.proba is None
        np.testing.assert_allclose(a.envelope, b.envelope)
        np.testing.assert_allclose(a.proba, rf.predict_proba(a.envelope)[0], atol=1e-12)
        np.testing.assert_allclose(b.regression, krr.predict(b.envelope)[0], atol=1e-9)


def test_the_envelope_is_the_rectified_fir_of_the_stream(stream_and_models):
    emg, env, _, _ = stream_and_models
    b = signal.firwin(101, 2.0, fs=RATE_HZ)
    np.testing.assert_allclose(env, signal.lfilter(b, [1.0], np.abs(emg), axis=0), atol=1e-9)


def test_windowed_features_take_the_separate_calls(stream_and_models):
    emg, _, _, _ = stream_and_models
    extractor = WindowFeatures(RATE_HZ, CHANNELS, ("mav", "wl"), 0.2)
    whole = WindowFeatures(RATE_HZ, CHANNELS, ("mav", "wl"), 0.2)(emg[:100])
    models = FrameModels(extractor, None, None)
    got = [models(f).envelope[0] for f in frames(emg[:100], 2)]
    np.testing.assert_allclose(np.array(got), whole[1::2], atol=1e-9)


def test_models_of_another_width_and_frames_of_another_channel_count_are_refused(
    stream_and_models,
):
    emg, _, rf, krr = stream_and_models
    wide = EnvelopeFeatures(RATE_HZ, 12, 0.5, 2.0)
    with pytest.raises(ValueError, match="the forest takes 8 features, not 12"):
        FrameModels(wide, PackedForest.from_sklearn(rf), None)
    with pytest.raises(ValueError, match="the regressor takes 8 features, not 12"):
        FrameModels(wide, None, PackedKernelRidge.from_sklearn(krr))
    models = FrameModels(EnvelopeFeatures(RATE_HZ, CHANNELS, 0.5, 2.0), None, None)
    with pytest.raises(ValueError, match=r"expected \(k, 8\) samples"):
        models(np.zeros((2, 12)))
