"""The lockstep clock's rule: which command acts at a simulated time, and when the simulation
may step there."""

from services.robot_bridge.sim.lockstep import CommandTimeline


def test_the_simulation_waits_for_the_command_that_acts_at_its_next_step():
    tl: CommandTimeline[str] = CommandTimeline(latency_s=0.015)
    assert not tl.ready(0.0)  # nothing yet
    tl.add(0.0, "a")
    assert tl.ready(0.01) and tl.ready(0.015) and not tl.ready(0.02)
    tl.add(0.01, "b")
    assert tl.ready(0.025) and not tl.ready(0.03)


def test_the_newest_command_stamped_a_latency_earlier_acts():
    tl: CommandTimeline[str] = CommandTimeline(latency_s=0.015)
    for k, name in enumerate("abcd"):
        tl.add(0.01 * k, name)  # stamps 0, 10, 20, 30 ms
    assert tl.due(0.01) is None  # 0 ms acts from 15 ms on
    assert tl.due(0.02) == "a"
    assert tl.due(0.04) == "c"  # b is superseded within one step
    assert tl.due(0.04) is None  # nothing new
    assert tl.due(0.05) == "d"


def test_a_late_command_is_dropped_and_counted():
    tl: CommandTimeline[str] = CommandTimeline(latency_s=0.0)
    tl.add(0.02, "new")
    tl.add(0.01, "late")
    assert tl.out_of_order == 1 and tl.due(1.0) == "new"
