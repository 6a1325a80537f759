"""The synthetic source's node logic on an in-memory bus, driven by a manual clock."""

import json
import subprocess

import numpy as np

from common.messages import EmgFrame, GestureLabel, GloveFrame, TrackerPose
from common.recording_files import load_recording
from services.emg_source.simulated_operator.operator import Segment, SyntheticOperator
from services.emg_source.simulated_operator.synthetic_source import (
    MAX_CATCH_UP_FRAMES,
    SourceSettings,
    SyntheticSource,
)
from tests.conftest import teleop
from tests.memory import KEYS, Rig


def source(human, segments=None, **settings):
    rig = Rig()
    rt = rig.runtime("emg_source")
    s = SourceSettings(**settings)
    src = SyntheticSource(rt, SyntheticOperator(human, segments, 0, 1, s.rate_hz), s)
    rt.every(s.samples_per_frame / s.rate_hz, src.tick)
    return rig, rt, src


def test_publishes_myo_frames_glove_and_pose_at_their_rates(human):
    rig, _, _ = source(human)
    tap = rig.tap(KEYS.everything)
    rig.advance(1.0)
    emg = tap.of(EmgFrame)
    assert 99 <= len(emg) <= 101  # one per 10 ms
    assert all(len(f.samples) == 2 and f.channels == 8 for f in emg)
    assert [f.seq for f in emg] == list(range(len(emg)))
    assert set(np.diff([f.stamp_ns for f in emg])) == {10_000_000}
    glove, pose = tap.of(GloveFrame), tap.of(TrackerPose)
    assert len(glove) == len(pose) == (len(emg) + 1) // 2  # 50 Hz: every other frame
    assert glove[1].stamp_ns - glove[0].stamp_ns == 20_000_000


def test_a_source_that_fell_behind_catches_up_without_losing_a_sample(human):
    steady_rig, _, _ = source(human)
    steady = steady_rig.tap(KEYS.emg)
    steady_rig.advance(1.1)
    rig, rt, src = source(human)
    tap = rig.tap(KEYS.emg)
    rig.advance(0.1)
    before = len(tap.messages)
    rig.advance(0.5, step_s=0.5)  # the machine stalled for half a second
    assert len(tap.messages) - before == MAX_CATCH_UP_FRAMES  # one tick publishes this many
    rig.advance(0.5)
    frames = tap.of(EmgFrame)
    assert [f.seq for f in frames] == list(range(len(frames)))
    assert abs(len(frames) - len(steady.messages)) <= 1  # caught up: nothing lost
    n = min(len(frames), len(steady.messages))
    assert [f.samples for f in frames[:n]] == [f.samples for f in steady.messages[:n]]
    assert set(np.diff([f.stamp_ns for f in frames])) == {10_000_000}  # on the source clock


def test_a_finite_scenario_stops_and_is_saved_whole(human, tmp_path):
    segments = [Segment("free", 0.3), Segment("spread", 0.2)]
    rig, rt, src = source(human, segments, save=tmp_path / "s.mcap")
    tap = rig.tap(KEYS.emg)
    rig.advance(1.0)
    assert rt.stopped and len(tap.messages) == 50  # 0.5 s of 2-sample frames
    src.save()
    rec = load_recording(tmp_path / "s.mcap")
    assert len(rec.emg) == 100 and rec.rate_hz == 200.0
    np.testing.assert_array_equal(rec.emg[:2], tap.messages[0].samples)


def test_prompted_gestures_are_performed_and_unknown_ones_rejected(human):
    rig, rt, src = source(human, prompted=True)
    label = dict(seq=0, stamp_ns=0, published_ns=0)
    rig.put(KEYS.gesture, GestureLabel(label="wiggle", phase="start", **label))
    rig.put(KEYS.gesture, GestureLabel(label="spread", phase="start", **label))
    rig.settle()
    assert rt.counters["rejected"] == 1 and not rt.stopped
    rig.put(KEYS.gesture, GestureLabel(label="spread", phase="done", **label))
    rig.settle()
    assert rt.stopped


def test_offline_session_of_another_amplifier(tmp_path):
    out = tmp_path / "trigno.mcap"
    res = subprocess.run(
        teleop(
            "run",
            "emg_source",
            "--amplifier",
            "trigno16",
            "--scenario",
            "training",
            "--minutes",
            "0.1",
            "--offline",
            "--save",
            str(out),
        ),  # fmt: skip
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    rec = load_recording(out)
    assert rec.rate_hz == 2000.0 and rec.emg.shape == (12000, 16)
    assert rec.sample_type == "float32" and rec.units == "V"
    assert 1e-7 < float(np.abs(rec.emg).mean()) < 1e-3  # volts, not counts


def test_an_offline_session_is_made_by_the_person_its_constants_describe(tmp_path):
    """`--operator-constants` sets the hand of a training session too (the study trains each
    person on its own): a power pose curled further reads on the glove from the first grip
    on, and not before."""
    constants = tmp_path / "curled.json"
    constants.write_text(json.dumps({"power_pose_curl": 0.9}))
    recs = []
    for extra in ([], ["--operator-constants", str(constants)]):
        out = tmp_path / f"pose{len(recs)}.mcap"
        argv = teleop("run", "emg_source", "--scenario", "pose_training", "--offline",
                      "--save", str(out), *extra)  # fmt: skip
        res = subprocess.run(argv, capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        recs.append(load_recording(out))
    typical, curled = recs
    first_grip = typical.glove_stamp_ns[0] + 4.0e9  # after the first free motion (s -> ns)
    before = typical.glove_stamp_ns < first_grip
    assert np.array_equal(typical.glove_rad[before], curled.glove_rad[before])
    gap = np.degrees(np.abs(curled.glove_rad - typical.glove_rad).max(axis=1))
    assert gap[~before].max() > 10.0
