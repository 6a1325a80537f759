"""The paper's scoring rules: a drop and a knock-over are tries, the four-minute timeout."""

from services.robot_bridge.sim.trial_scoring import TIMEOUT_S, Observation, TrialScorer


def feed(scorer, phases, dt=0.1, t0=0.0):
    """phases: (duration_s, held, resting, upright, at_goal)."""
    t = t0
    kinds = []
    for duration, held, resting, upright, at_goal in phases:
        for _ in range(round(duration / dt)):
            kinds += [
                e.kind for e in scorer.update(Observation(t, held, resting, upright, at_goal))
            ]
            t += dt
    return kinds, t


ON_TABLE = (2.0, False, True, True, False)
CARRY = (3.0, True, False, True, False)
FALLING = (0.3, False, False, True, False)


def test_pick_and_place_is_one_try_and_a_success():
    s = TrialScorer()
    kinds, _ = feed(s, [ON_TABLE, CARRY, FALLING, (1.0, False, True, True, True)])
    assert kinds == ["picked", "placed"]
    assert s.done and s.success and s.tries == 1
    assert 5.0 < s.time_s < 6.0


def test_a_drop_counts_as_a_try_and_the_next_place_succeeds():
    s = TrialScorer()
    kinds, t = feed(s, [ON_TABLE, CARRY, FALLING, (1.0, False, True, True, False)])
    assert kinds == ["picked", "dropped"] and not s.done and s.tries == 1
    kinds, _ = feed(s, [CARRY, FALLING, (1.0, False, True, True, True)], t0=t)
    assert kinds == ["picked", "placed"] and s.success and s.tries == 2


def test_a_knock_over_is_a_try_and_asks_for_a_reset():
    s = TrialScorer()
    resets = []
    t = 0.0
    for upright in [True] * 20 + [False] * 10:
        s.update(Observation(t, False, True, upright, False))
        resets.append(s.reset_object)
        t += 0.1
    assert [e.kind for e in s.events] == ["knocked_over"] and s.tries == 1
    assert sum(resets) == 1  # once, not on every tick while it lies there
    feed(s, [ON_TABLE], t0=t)  # put back upright
    assert s.tries == 1


def test_dropping_it_on_its_side_is_one_try_with_a_reset():
    s = TrialScorer()
    kinds, _ = feed(s, [ON_TABLE, CARRY, FALLING, (1.0, False, True, False, True)])
    assert kinds == ["picked", "dropped"] and s.tries == 1  # at the goal but not upright


def test_timeout_fails_with_four_minutes():
    s = TrialScorer()
    kinds, _ = feed(s, [ON_TABLE, CARRY, FALLING, (1.0, False, True, True, False)], dt=0.5)
    kinds, _ = feed(s, [(TIMEOUT_S + 5, False, True, True, False)], dt=0.5, t0=10.0)
    assert kinds == ["timeout"] and s.done and not s.success
    assert s.time_s == TIMEOUT_S and s.tries == 1
    assert s.update(Observation(300.0, True, False, True, True)) == []  # over is over


def test_falling_off_the_table_is_a_try_and_asks_for_a_reset():
    s = TrialScorer()
    kinds, t = feed(s, [ON_TABLE, CARRY, FALLING])
    events = s.update(Observation(t, False, False, True, False, off_table=True))
    assert kinds == ["picked"] and [e.kind for e in events] == ["dropped"]
    assert s.reset_object and s.tries == 1 and not s.done
    pushed = s.update(Observation(t + 1, False, False, True, False, off_table=True))
    assert [e.kind for e in pushed] == ["knocked_over"] and s.tries == 2
