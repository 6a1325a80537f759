import numpy as np

from services.robot_bridge.stall import StallDetector, StallRule


def test_stall_needs_all_three_conditions_for_the_hold_time():
    det = StallDetector(np.array([2.0, 2.0]), {"a": [0], "b": [1]}, StallRule(hold_s=0.05))
    pos, target = np.array([0.0, 0.0]), np.array([0.2, 0.2])
    stalled_effort = np.array([2.0, 0.5])  # joint 1 pushes too weakly
    for _ in range(4):
        flags = det.update(pos, np.zeros(2), stalled_effort, target, 0.01)
    assert flags == {"a": False, "b": False}
    flags = det.update(pos, np.zeros(2), stalled_effort, target, 0.01)
    assert flags == {"a": True, "b": False}
    moving = det.update(pos, np.array([0.2, 0.0]), stalled_effort, target, 0.01)
    assert moving["a"] is False
    reached = det.joint_stalled(pos, np.zeros(2), stalled_effort, pos + 0.01)
    assert not reached.any()
