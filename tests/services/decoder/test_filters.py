import numpy as np

from services.decoder.filters import EnvelopeFilter, RunningMedian


def test_envelope_is_causal():
    x = np.zeros((400, 8))
    x[200, 3] = 100.0
    y = EnvelopeFilter(200.0, 8)(x)
    assert np.all(y[:200] == 0.0)
    assert y[200:, 3].max() > 0 and np.all(y[:, [0, 1, 2, 4, 5, 6, 7]] == 0)


def test_envelope_is_stateful_chunks_equal_whole():
    rng = np.random.default_rng(0)
    x = rng.integers(-128, 128, size=(1001, 8))
    whole = EnvelopeFilter(200.0, 8)(x)
    f = EnvelopeFilter(200.0, 8)
    parts = [f(x[i : i + 2]) for i in range(0, len(x), 2)]
    np.testing.assert_allclose(np.concatenate(parts), whole, atol=1e-9)


def test_envelope_follows_amplitude_with_half_window_delay():
    f = EnvelopeFilter(200.0, 1, window_s=0.5)
    assert f.delay_s == 0.25
    rng = np.random.default_rng(1)
    x = np.r_[rng.normal(0, 5, 1000), rng.normal(0, 20, 1000)][:, None]
    y = f(x)[:, 0]
    assert 3 < y[800:1000].mean() < 5 and 14 < y[1800:].mean() < 18


def test_running_median_window():
    m = RunningMedian(3)
    out = [float(m(np.array([v]))[0]) for v in (1, 100, 2, 3, 50, 4)]
    assert out == [1, 50.5, 2, 3, 3, 4]


def test_envelope_chunks_of_every_size_equal_whole():
    """Frames of a few samples, of up to the filter's length and longer take different
    paths; all give the whole stream's envelope."""
    rng = np.random.default_rng(2)
    x = rng.normal(0, 30, size=(3000, 4))
    whole = EnvelopeFilter(2000.0, 4, window_s=0.05, cutoff_hz=40.0)(x)  # 101 taps
    for size in (1, 27, 33, 100, 101, 250):
        f = EnvelopeFilter(2000.0, 4, window_s=0.05, cutoff_hz=40.0)
        parts = np.concatenate([f(x[i : i + size]) for i in range(0, len(x), size)])
        np.testing.assert_allclose(parts, whole, atol=1e-9)
