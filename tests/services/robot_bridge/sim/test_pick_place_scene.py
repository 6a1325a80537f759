"""The study rig without operators: a scripted pick and place of the can across the line with
the arm's Cartesian controller and the SDH scores one successful try; tipping and carrying
the object are seen as such."""

import numpy as np
import pytest

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.robot_bridge.sim.objects import BY_NAME
from services.robot_bridge.sim.pick_place_scene import PickPlaceScene
from services.robot_bridge.sim.sdh_hand import HAND_JOINTS
from services.robot_bridge.sim.trial_scoring import TrialScorer

SDH = SubspaceMap.for_hand(load_hand("sdh"))
DOWN = [0, 0, 0, 1]  # wrist orientation with the palm facing down
CONTROL_S = 0.01


@pytest.fixture
def rig():
    s = PickPlaceScene()
    yield s
    s.close()


class Script:
    """Moves the wrist and the hand, ticks the scorer every control period."""

    def __init__(self, rig: PickPlaceScene) -> None:
        self.rig, self.scorer, self.t = rig, TrialScorer(), 0.0
        self.n = round(CONTROL_S / rig.layout.timestep_s)

    def hand(self, psi) -> None:
        self.rig.hand.set_targets(
            dict(zip(HAND_JOINTS, SDH.from_subspace(np.array(psi)), strict=True))
        )

    def run(self, seconds: float, wrist=None) -> None:
        if wrist is not None:
            self.rig.controller.set_target(wrist, DOWN)
        for _ in range(round(seconds / CONTROL_S)):
            self.rig.step(self.n)
            self.t += CONTROL_S
            self.scorer.update(self.rig.observe(self.t))


def test_scripted_pick_and_place_across_the_line_is_one_successful_try(rig):
    rig.load(BY_NAME["can"])
    s = Script(rig)
    top = rig.layout.table_top_z_m
    (x, y), goal_y = rig.layout.start_xy_m, 0.13
    s.hand([0.6, 0.7, 0.2])
    s.run(3.0, [x, y, top + 0.40])
    s.run(2.0, [x, y, top + 0.26])
    obs = rig.observe(s.t)
    assert obs.resting and obs.upright and not obs.held and not obs.at_goal
    sigma = 0.7
    for _ in range(400):
        if sum(rig.hand.stalled.values()) >= 2:
            break
        sigma -= 0.003
        s.hand([0.6, sigma, 0.2])
        s.run(0.02)
    s.run(0.5)
    s.run(2.0, [x, y, top + 0.40])
    assert rig.observe(s.t).held
    s.run(3.0, [x, goal_y, top + 0.40])
    s.run(2.0, [x, goal_y, top + 0.27])
    s.hand([0.6, 0.8, 0.1])
    s.run(1.5)
    s.run(1.5, [x, goal_y, top + 0.42])
    assert [e.kind for e in s.scorer.events] == ["picked", "placed"], s.scorer.events
    assert s.scorer.success and s.scorer.tries == 1
    assert rig.object_position_m()[1] > rig.layout.line_y_m


def test_a_tipped_object_is_not_upright_and_can_be_put_back(rig):
    rig.load(BY_NAME["bottle"])
    rig.step(200)
    assert rig.observe(0.4).upright
    rig.p.resetBasePositionAndOrientation(
        rig.object,
        [0.05, -0.15, rig.layout.table_top_z_m + 0.03],
        rig.p.getQuaternionFromEuler([np.pi / 2, 0, 0]),
    )
    rig.step(300)
    obs = rig.observe(1.0)
    assert obs.resting and not obs.upright
    rig.reset_object()
    rig.step(300)
    assert rig.observe(1.6).upright


def test_a_cup_is_at_its_goal_only_on_the_cup_before_it(rig):
    rig.load(BY_NAME["cup_medium"], base=BY_NAME["cup_large"])
    rig.step(200)
    assert not rig.observe(0.4).at_goal
    bx, by = rig.layout.stack_base_xy_m
    top = rig.layout.table_top_z_m + BY_NAME["cup_large"].top_height_m
    rig.p.resetBasePositionAndOrientation(
        rig.object, [bx, by, top + BY_NAME["cup_medium"].rest_height_m + 0.002], [0, 0, 0, 1]
    )
    rig.step(300)
    obs = rig.observe(1.0)
    assert obs.at_goal and obs.resting and obs.upright


def _peak_torques_closing_on_the_can(rig: PickPlaceScene, gradual: bool) -> np.ndarray:
    """Each hand joint's largest motor torque (N m) while the hand closes on the can:
    ``gradual``, in small steps until two fingers stall (as a glove stops at the touch);
    otherwise told at once to close fully (as Method 1's contraction ramps to the end)."""
    rig.load(BY_NAME["can"])
    s, top = Script(rig), rig.layout.table_top_z_m
    (x, y) = rig.layout.start_xy_m
    s.hand([0.6, 0.7, 0.2])
    s.run(3.0, [x, y, top + 0.40])
    s.run(2.0, [x, y, top + 0.26])
    peak, size = np.zeros(len(HAND_JOINTS)), 0.7
    for _ in range(300):
        if gradual and sum(rig.hand.stalled.values()) < 2:
            size -= 0.003
        s.hand([0.6, size if gradual else 0.0, 0.2])
        s.run(CONTROL_S)
        peak = np.maximum(peak, np.abs(rig.joint_state()[2]))
    return peak


def test_every_command_squeezes_within_the_same_force_caps(rig):
    """The grip's force limits are the hand's (its URDF's joint efforts) whatever sends the
    targets: closing in steps to the touch (a glove) and closing fully at once (Method 1)
    both stay within them and both press the proximal joints at the caps."""
    caps = rig.hand.force_limits
    proximal = [HAND_JOINTS.index(j) for j in ("f1_prox", "thumb_prox", "f2_prox")]
    for gradual in (True, False):
        peak = _peak_torques_closing_on_the_can(rig, gradual)
        assert (peak <= caps + 1e-6).all(), gradual
        assert peak[proximal] == pytest.approx(caps[proximal], rel=0.01), gradual
