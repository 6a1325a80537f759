"""A test repetition's movements in a shuffled order, so that no feature's memory recalls the
same movement's previous repetition.

A NinaPro-style protocol does each movement's repetitions one after the other: in the file's
order the last seconds before a test repetition are the same movement's previous (training)
repetition, and a feature that remembers a few seconds learns to recall it, which no live
operator repeats for it. Shuffling the test set's stretches (each one movement's repetition and
the rest after it) keeps every sample and its target and takes that memory away. The training
set is shuffled alike, so the model does not learn the file's order as a cue either.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from common.recording import Recording


def shuffled_movements(rec: Recording, keep: np.ndarray, seed: int) -> Recording:
    """The ``keep`` samples (N,) bool of ``rec`` as a recording of their own, their continuous
    stretches (split where the repetition number changes, when the recording has them) in an
    order drawn with ``seed``: stamps (s) evenly at the recording's rate, the glove sampled at
    the EMG, a stretch that began a file (a segment) still beginning one."""
    runs = stretches(rec, keep)
    if not runs:
        raise ValueError("the test set has no samples")
    joins = segment_starts(rec)
    order = np.random.default_rng(seed).permutation(len(runs))
    idx = np.concatenate([np.arange(*runs[i]) for i in order])
    lengths = np.array([runs[i][1] - runs[i][0] for i in order])
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    stamps = rec.emg_stamp_ns[0] + np.round(np.arange(len(idx)) * 1e9 / rec.rate_hz)
    stamps = stamps.astype(np.int64)
    meta = dict(rec.meta)
    meta["segment_starts"] = [
        int(s) for s, i in zip(starts, order, strict=True) if s > 0 and runs[i][0] in joins
    ]
    if "repetitions" in meta:
        meta["repetitions"] = np.asarray(meta["repetitions"])[idx]
    glove = rec.glove_at_emg()[idx] if rec.has_glove else rec.glove_rad[:0]
    return replace(
        rec,
        emg=rec.emg[idx],
        emg_stamp_ns=stamps,
        labels=rec.labels[idx],
        glove_rad=glove,
        glove_stamp_ns=stamps if rec.has_glove else rec.glove_stamp_ns[:0],
        meta=meta,
    )


def split_at_changes(runs: list[tuple[int, int]], values: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) runs cut wherever ``values`` (N,) changes inside one."""
    out = []
    for start, stop in runs:
        cuts = np.flatnonzero(values[start + 1 : stop] != values[start : stop - 1]) + start + 1
        bounds = [start, *cuts.tolist(), stop]
        out += list(zip(bounds[:-1], bounds[1:], strict=False))
    return out


def order_matters(rec: Recording, keep: np.ndarray) -> bool:
    """Whether the features of the ``keep`` samples (N,) bool depend on the order of their
    stretches: some stretch does not begin a segment (a file of its own), so its features
    carry the memory of what came before it. Reordering whole segments changes nothing but
    the rows' order."""
    joins = segment_starts(rec)
    return any(start not in joins for start, _ in stretches(rec, keep))


def stretches(rec: Recording, keep: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of the continuous stretches of the ``keep`` samples, split where the
    repetition number changes when the recording has them."""
    runs = rec.segments(keep)
    if "repetitions" in rec.meta:
        runs = split_at_changes(runs, np.asarray(rec.meta["repetitions"]))
    return runs


def segment_starts(rec: Recording) -> set[int]:
    """The samples that begin a segment of ``rec`` (a file of its own), 0 included."""
    return {0, *rec.meta.get("segment_starts", [])}
