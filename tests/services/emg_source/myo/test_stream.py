import numpy as np

from services.emg_source.myo import protocol
from services.emg_source.myo.stream import MyoStream

PERIOD_NS = 10_000_000  # one notification per 10 ms


def packets(n):
    rng = np.random.default_rng(0)
    samples = rng.integers(-128, 128, size=(2 * n, 8)).astype(np.int8)
    return samples, [protocol.encode_emg(samples[2 * i : 2 * i + 2]) for i in range(n)]


def feed(stream, order, data, t0=10**12, jitter=None):
    frames = []
    for k, i in enumerate(order):
        arrival = t0 + (i + 1) * PERIOD_NS + (0 if jitter is None else int(jitter[k]))
        frames += stream.push(i % 4, data[i], arrival)
    return frames


def test_decodes_in_order_with_a_steady_clock_despite_jitter():
    samples, data = packets(400)
    jitter = np.random.default_rng(1).uniform(0, 8e6, 400)  # up to 8 ms late
    frames = feed(MyoStream(), range(400), data, jitter=jitter)
    assert [f.seq for f in frames] == list(range(400))
    np.testing.assert_array_equal(np.concatenate([f.samples for f in frames]), samples)
    steps = np.diff([f.stamp_ns for f in frames])
    # 8 ms of arrival jitter; the stamps move only by the slow slew (1 ms per s)
    assert np.all(np.abs(steps - PERIOD_NS) < 30_000)


def test_duplicates_reordering_and_losses_are_counted():
    samples, data = packets(40)
    order = list(range(10)) + [9] + [11, 10] + list(range(12, 20)) + list(range(21, 40))
    s = MyoStream()
    frames = feed(s, order, data)
    seqs = [f.seq for f in frames]
    assert seqs == [i for i in range(40) if i != 20]
    assert s.counters.duplicates == 1 and s.counters.reordered == 1
    assert s.counters.samples_lost == 2 and s.counters.gaps == 1
    for f in frames:
        np.testing.assert_array_equal(f.samples, samples[2 * f.seq : 2 * f.seq + 2])


def test_a_silence_is_a_gap_counted_from_the_clock():
    samples, data = packets(300)
    s = MyoStream()
    frames = feed(s, range(100), data)
    s.reset()  # the link dropped and came back
    frames += feed(s, range(200, 300), data)
    assert [f.seq for f in frames][99:101] == [99, 200]
    assert s.counters.samples_lost == 2 * 100 and s.counters.resyncs == 1
    np.testing.assert_array_equal(frames[100].samples, samples[400:402])


def test_malformed_packets_are_counted():
    s = MyoStream()
    assert s.push(0, b"\x01\x02", 0) == [] and s.counters.malformed == 1
