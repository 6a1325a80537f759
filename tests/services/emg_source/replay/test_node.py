"""The replay source's node logic on an in-memory bus: it waits for a subscriber, replays every
sample in order on a clock sped up by --speed, and the gesture labels and glove with them."""

import numpy as np

from common.messages import EmgFrame, GestureLabel, GloveFrame
from services.emg_source.replay.source import ReplaySource
from services.emg_source.simulated_operator.operator import Segment
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.memory import KEYS, Rig


def replay(human, speed, wait_s=1.0):
    rec = record_synthetic(human, [Segment("free", 0.3), Segment("spread", 0.2)], seed=4)
    rig = Rig()
    rt = rig.runtime("emg_source")
    src = ReplaySource(rt, rec, 2, speed, wait_s)
    rt.every(src.period_s, src.tick)
    return rig, rt, rec


def test_replays_every_sample_labels_and_glove_at_the_speed_asked(human):
    rig, rt, rec = replay(human, speed=2.0)
    tap = rig.tap(KEYS.everything)  # a subscriber: it starts at once
    rig.advance(0.3, step_s=0.0025)
    assert rt.stopped
    frames = tap.of(EmgFrame)
    np.testing.assert_array_equal(np.concatenate([f.samples for f in frames]), rec.emg)
    assert set(np.diff([f.stamp_ns for f in frames])) == {5_000_000}  # 2 x 200 Hz frames
    labels = [(g.label, g.phase) for g in tap.of(GestureLabel)]
    assert labels == [("spread", "start")]  # the spread lasts to the end of the file
    assert len(tap.of(GloveFrame)) == len(rec.glove_rad)


def test_waits_for_a_subscriber_then_replays_anyway(human):
    rig, rt, rec = replay(human, speed=0, wait_s=1.0)
    rig.advance(0.5)
    assert rt.counters["published"] == 0  # nobody listens yet, and it waits
    tap = rig.tap(KEYS.emg)
    rig.advance(0.5)
    assert rt.stopped and sum(len(f.samples) for f in tap.messages) == len(rec.emg)
    rig, rt, rec = replay(human, speed=0, wait_s=1.0)
    rig.advance(1.5)  # nobody ever listens: after --wait it replays all the same
    assert rt.stopped and rt.counters["published"] > len(rec.emg) // 2
