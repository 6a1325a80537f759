from dataclasses import replace

import numpy as np

from common.recording import Recording
from teleop.evaluation.movement_order import order_matters, shuffled_movements

RATE_HZ = 100.0


def recording(runs: int = 6, length: int = 50, joins: list[int] | None = None) -> Recording:
    """Samples numbered in their EMG, glove and labels, ``runs`` stretches of ``length``
    samples kept of every other stretch."""
    n = 2 * runs * length
    emg = np.arange(n, dtype=float)[:, None] * np.ones((1, 2))
    stamps = (np.arange(n) * 1e9 / RATE_HZ).astype(np.int64) + 5_000
    return Recording(
        emg=emg,
        emg_stamp_ns=stamps,
        labels=(np.arange(n) // length % 7).astype(np.int16),
        glove_rad=emg[:, :1] * 1e-3,
        glove_stamp_ns=stamps,
        rate_hz=RATE_HZ,
        label_names=tuple(f"m{k}" for k in range(7)),
        glove_layout=None,
        meta={"repetitions": np.arange(n) // length, "segment_starts": joins or []},
    )


def test_every_kept_sample_once_its_stretch_whole_in_another_order():
    rec = recording()
    keep = rec.meta["repetitions"] % 2 == 1
    out = shuffled_movements(rec, keep, seed=3)
    samples = out.emg[:, 0]
    assert sorted(samples) == sorted(rec.emg[keep, 0])
    firsts = samples[::50]
    assert np.all(np.diff(samples.reshape(-1, 50), axis=1) == 1)  # stretches intact
    assert list(firsts) != sorted(firsts)  # in another order than the file's
    assert np.array_equal(out.labels, rec.labels[samples.astype(int)])
    assert np.allclose(out.glove_at_emg()[:, 0], samples * 1e-3)  # the glove with its EMG
    assert np.array_equal(out.meta["repetitions"], samples.astype(int) // 50)
    assert np.all(np.diff(out.emg_stamp_ns) == round(1e9 / RATE_HZ))
    assert out.meta["segment_starts"] == [] and len(out.segments()) == 1
    again = shuffled_movements(rec, keep, seed=3)
    assert np.array_equal(again.emg, out.emg)


def test_a_stretch_that_began_a_file_still_begins_a_segment():
    rec = recording(joins=[200, 400])  # files joined at those samples
    keep = rec.meta["repetitions"] % 2 == 0
    out = shuffled_movements(rec, keep, seed=1)
    begins = {int(out.emg[s, 0]) for s in out.meta["segment_starts"]}
    assert begins == {0, 200, 400} - {int(out.emg[0, 0])}
    assert all(out.emg[s - 1, 0] + 1 != out.emg[s, 0] for s in out.meta["segment_starts"])


def test_a_recording_without_a_glove_stays_without():
    rec = recording()
    rec = replace(rec, glove_rad=np.zeros((0, 1)), glove_stamp_ns=np.zeros(0, np.int64))
    out = shuffled_movements(rec, np.ones(len(rec.emg), bool), seed=0)
    assert not out.has_glove and len(out.emg) == len(rec.emg)


def test_a_kept_stretch_of_two_repetitions_is_shuffled_as_two():
    rec = recording()
    keep = rec.meta["repetitions"] < 4  # repetitions 0-3 in a row: one run of the file
    orders = {tuple(shuffled_movements(rec, keep, seed=s).emg[::50, 0]) for s in range(8)}
    assert all(sorted(o) == [0, 50, 100, 150] for o in orders)
    assert len(orders) > 1  # each repetition a stretch of its own, in several orders


def test_the_order_matters_only_where_a_stretch_follows_others_in_a_file():
    rec = recording()
    assert order_matters(rec, rec.meta["repetitions"] % 2 == 1)  # stretches inside the file
    files = recording(joins=[100 * k for k in range(1, 6)])  # each stretch pair a file
    assert not order_matters(files, files.meta["repetitions"] % 2 == 0)  # each begins one
    assert order_matters(files, files.meta["repetitions"] % 2 == 1)
