"""Each frame decoded with the robot state stamped at least the delay before it, however frames
and states interleave; a frame whose state does not come goes on after the wait, counted."""

import random

import pytest

from services.decoder.state_at_frame import StateAtFrame

MS = 1_000_000  # ns


def test_a_frame_waits_for_its_state_and_gets_the_newest_one_stamped_the_delay_before_it():
    sync = StateAtFrame(delay_s=0.016, wait_s=0.5)
    sync.add_state(0, False)
    sync.add_state(20 * MS, True)
    sync.add_frame("f40", 40 * MS, now_s=0.0)  # wants the state of 24 ms: not known yet
    assert list(sync.ready(0.0)) == [] and sync.waiting == 1
    sync.add_state(40 * MS, False)  # stamped after 24 ms: the one of 20 ms was the newest
    assert list(sync.ready(0.0)) == [("f40", True, False)] and sync.waiting == 0


def test_a_state_stamped_exactly_the_delay_before_the_frame_is_its_state():
    sync = StateAtFrame(delay_s=0.020, wait_s=0.5)
    sync.add_state(0, False)
    sync.add_frame("f", 20 * MS, now_s=0.0)
    assert list(sync.ready(0.0)) == [("f", False, False)]


def pairing(events: list[tuple[str, int, bool]]) -> list[tuple[int, bool]]:
    sync: StateAtFrame[int] = StateAtFrame(delay_s=0.016, wait_s=0.5)
    out = []
    for kind, stamp, stalled in events:
        if kind == "state":
            sync.add_state(stamp, stalled)
        else:
            sync.add_frame(stamp, stamp, now_s=0.0)
        out += [(frame, flag) for frame, flag, _ in sync.ready(0.0)]
    return out


def interleave(rng: random.Random, a: list, b: list) -> list:
    """``a`` and ``b`` merged at random, each in its own order."""
    a, b, out = list(a), list(b), []
    while a or b:
        out.append((a if a and (not b or rng.random() < 0.5) else b).pop(0))
    return out


def test_the_pairing_is_the_same_however_frames_and_states_interleave():
    rng = random.Random(7)
    states = [("state", t * 20 * MS, rng.random() < 0.4) for t in range(60)]  # 50 Hz
    frames = [("frame", t * 10 * MS, False) for t in range(100)]  # 100 frames/s
    want = []
    for _, stamp, _ in frames:
        due = stamp - 16 * MS
        older = [flag for _, s, flag in states if s <= due]
        want.append((stamp, older[-1] if older else False))
    for _ in range(20):
        assert pairing(interleave(rng, frames, states)) == want


def test_a_frame_whose_state_does_not_come_goes_on_after_the_wait_with_the_newest_state():
    sync = StateAtFrame(delay_s=0.016, wait_s=0.5)
    sync.add_state(0, True)
    sync.add_frame("f1", 100 * MS, now_s=10.0)
    sync.add_frame("f2", 110 * MS, now_s=10.2)
    assert list(sync.ready(10.49)) == []
    assert list(sync.ready(10.5)) == [("f1", True, True)]
    assert list(sync.ready(10.7)) == [("f2", True, True)] and sync.cut == 2


def test_frames_after_one_whose_decoding_failed_stay_for_the_next_call():
    sync = StateAtFrame(delay_s=0.0, wait_s=0.5)
    sync.add_frame("f1", 0, now_s=0.0)
    sync.add_frame("f2", 0, now_s=0.0)
    sync.add_state(0, True)
    for frame, _, _ in sync.ready(0.0):
        assert frame == "f1"
        break  # as when the step raised
    assert sync.waiting == 1 and list(sync.ready(0.0)) == [("f2", True, False)]


def test_a_robot_clock_that_starts_again_starts_the_match_afresh():
    sync = StateAtFrame(delay_s=0.0, wait_s=0.5)
    sync.add_state(500 * MS, True)
    sync.add_state(0, False)  # the bridge restarted: its time begins at 0 again
    assert sync.restarts == 1
    sync.add_frame("f", 0, now_s=0.0)
    assert list(sync.ready(0.0)) == [("f", False, False)]


@pytest.mark.parametrize("delay_s, wait_s", [(-0.001, 0.5), (0.016, 0.0)])
def test_a_negative_delay_or_no_wait_is_refused(delay_s, wait_s):
    with pytest.raises(ValueError, match="delay"):
        StateAtFrame(delay_s, wait_s)
