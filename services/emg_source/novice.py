"""A simulated novice operator of the pick-and-place study. Pure: no I/O.

It watches the rig (a :class:`SceneView` made from the robot's state, seen ``lookahead`` late),
plans reaches of its own wrist (minimum-jerk, like a human arm) above the object, down to grasp
height, up, across to the goal and down, shapes its hand for the object and works the robot
hand with its method's gestures (services/emg_source/techniques.py). It waits until it sees the
robot do what it asked (the wrist arrive, two fingers touch, the object come up, the fingers
let go) and retries when it sees a failure: no contact, the object not lifted, dropped or not
placed. Human-like errors, drawn per operator (:class:`Traits`): reaction delays, where the
wrist ends up (motor noise), slow drift of the EMG electrodes' contact, and now and then the
wrong gesture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.messages import RobotState
from services.emg_source.operator import Segment
from services.emg_source.techniques import Action, technique

GRASP_HEIGHT_M = 0.26  # wrist above the surface: fingertips just clear it
LOW_GRASP_HEIGHT_M = 0.25  # for objects lower than LOW_OBJECT_M: fingertips at the table
LOW_OBJECT_M = 0.05
PALM_CLEARANCE_M = 0.09  # wrist above an object's top: the palm clears it
LIFT_M = 0.10  # how far it lifts an object above where it was grasped
ARRIVED_M = 0.015  # the robot's wrist counts as there within this distance
MOVED_M = 0.03  # the object has moved (pushed, knocked over, put back) when this far from aim
AIM_M = 0.01  # a carried object further than this from the goal: it corrects the aim
CLEAR_M = 0.28  # wrist above an object's top when passing over it: the fingertips clear it
HAND_CLOSED = 0.35  # the robot hand looks closed above this closure
HOME_M = (0.05, -0.15, 0.80)  # where the wrist waits between trials (world frame)


@dataclass(frozen=True)
class Traits:
    """What makes one operator differ from another (seconds, metres)."""

    reaction_s: float  # mean delay from seeing something to acting on it
    motor_noise_m: float  # sd of where a reach ends, horizontally
    speed_m_s: float  # mean speed of a reach
    wrong_gesture_p: float  # chance of the wrong gesture when closing the hand
    drift_per_min: float  # sd of the electrodes' log-gain change per minute
    patience_s: float  # how long it waits for the hand before trying again

    @classmethod
    def for_operator(cls, operator: int) -> Traits:
        rng = np.random.default_rng([7, operator])
        return cls(
            reaction_s=float(rng.uniform(0.25, 0.5)),
            motor_noise_m=float(rng.uniform(0.003, 0.008)),
            speed_m_s=float(rng.uniform(0.12, 0.2)),
            wrong_gesture_p=float(rng.uniform(0.03, 0.12)),
            drift_per_min=float(rng.uniform(0.02, 0.06)),
            patience_s=float(rng.uniform(4.0, 6.0)),
        )


@dataclass(frozen=True)
class SceneView:
    """The rig as the operator sees it (world frame, m)."""

    t_s: float
    trial: int
    object_m: np.ndarray
    extent_m: np.ndarray
    lying: bool
    goal_m: np.ndarray  # x, y and the height of the surface it goes on
    wrist_m: np.ndarray  # the robot's wrist
    table_z_m: float
    contacts: int
    held: bool
    closure: float  # how closed the robot hand looks, 0 open .. 1 closed

    @classmethod
    def from_state(cls, msg: RobotState) -> SceneView | None:
        """None when the state shows no study trial (another scene, or between runs)."""
        t = msg.task
        if t is None or t.trial is None or t.object_position_m is None:
            return None
        obj = np.array(t.object_position_m)
        return cls(
            t_s=msg.stamp_ns / 1e9,
            trial=t.trial,
            object_m=obj,
            extent_m=np.array(t.object_extent_m),
            lying=bool(t.object_lying),
            goal_m=np.array(t.goal_position_m),
            wrist_m=np.array(t.wrist_position_m),
            table_z_m=float(obj[2] - t.object_height_m),
            contacts=t.fingers_in_contact,
            held=t.lifted,
            closure=t.hand_closure or 0.0,
        )


class Reach:
    """A minimum-jerk move of the wrist from ``start`` to ``end`` (m) beginning at ``t0_s``."""

    def __init__(self, start: np.ndarray, end: np.ndarray, t0_s: float, speed_m_s: float):
        self.start, self.end, self.t0_s = start, end, t0_s
        self.duration_s = 0.3 + float(np.linalg.norm(end - start)) / speed_m_s

    def at(self, t_s: np.ndarray) -> np.ndarray:
        """Positions (len(t_s), 3) at the times ``t_s`` (s)."""
        f = np.clip((np.asarray(t_s) - self.t0_s) / self.duration_s, 0.0, 1.0)[:, None]
        s = f**3 * (10 - 15 * f + 6 * f**2)
        return self.start + s * (self.end - self.start)

    def done(self, t_s: float) -> bool:
        return t_s >= self.t0_s + self.duration_s


class NoviceOperator:
    """Decides, at simulated time ``t_s``, what the hand does and where the wrist goes.

    Call :meth:`update` with the newest view (or None) before generating each chunk; read
    ``segment`` (the hand's behaviour), :meth:`wrist_path` and ``yaw_rad`` (about the vertical)
    and ``drift`` (per-channel EMG gain)."""

    def __init__(self, method: str, traits: Traits, seed: int = 0, channels: int = 8) -> None:
        self.method, self.traits = method, traits
        self.rng = np.random.default_rng(seed)
        self.drift = np.ones(channels)
        self.reach = Reach(np.array(HOME_M), np.array(HOME_M), 0.0, 1.0)
        self.yaw_rad = 0.0
        self.trial: int | None = None
        self.phase = "idle"
        self.steps: list[Action] = []
        self.step_until = 0.0
        self.tech = technique(method)
        self.segment: Segment = self.tech.open[0][0]
        self.aim_xy = np.array(HOME_M[:2])
        self.grasp_z = self.goal_wrist_z = 0.0
        self.reopened_at = -np.inf  # when it last opened a hand it saw closed
        self.wait_until = 0.0
        self.phase_started = 0.0
        self.seen_since: float | None = None
        self.attempts = 0
        self.log: list[tuple[float, str]] = []
        self._last_t = 0.0

    # -- what it does ----------------------------------------------------------------------
    def wrist_path(self, t_s: np.ndarray) -> np.ndarray:
        return self.reach.at(t_s)

    def _move(self, t_s: float, target: np.ndarray, noise: bool = True) -> None:
        goal = np.asarray(target, float).copy()
        if noise:
            goal[:2] += self.traits.motor_noise_m * self.rng.standard_normal(2)
            goal[2] += 0.3 * self.traits.motor_noise_m * self.rng.standard_normal()
        start = self.reach.at(np.array([t_s]))[0]
        speed = self.traits.speed_m_s * float(self.rng.uniform(0.8, 1.2))
        self.reach = Reach(start, goal, t_s, speed)

    def _perform(self, t_s: float, steps: list[Action]) -> None:
        self.steps = list(steps)
        self.step_until = t_s
        self._next_step(t_s)

    def _next_step(self, t_s: float) -> None:
        while self.steps and t_s >= self.step_until:
            seg, dur = self.steps.pop(0)
            self.segment = seg
            self.step_until = t_s + dur

    def _react(self) -> float:
        """One reaction delay (s): log-normal around the operator's mean."""
        return float(self.traits.reaction_s * self.rng.lognormal(0.0, 0.3))

    def _enter(self, t_s: float, phase: str) -> None:
        self.phase, self.phase_started, self.seen_since = phase, t_s, None
        self.log.append((round(t_s, 2), phase))

    # -- what it sees ----------------------------------------------------------------------
    def _saw(self, t_s: float, condition: bool) -> bool:
        """True once ``condition`` has been seen for one reaction delay."""
        if not condition:
            self.seen_since = None
            return False
        if self.seen_since is None:
            self.seen_since = t_s + self._react()
        return t_s >= self.seen_since

    def update(self, view: SceneView | None, t_s: float) -> None:
        dt = max(t_s - self._last_t, 0.0)
        self._last_t = t_s
        sd = self.traits.drift_per_min * np.sqrt(dt / 60.0)
        self.drift *= np.exp(sd * self.rng.standard_normal(self.drift.shape))
        self._next_step(t_s)
        if view is None:
            return
        if view.trial != self.trial:  # a new object on the table
            self.trial, self.attempts = view.trial, 0
            self._start_reach(t_s + self._react(), view)
            return
        getattr(self, f"_phase_{self.phase}")(view, t_s)

    # -- heights of the plan ---------------------------------------------------------------
    def _grasp_z(self, view: SceneView) -> float:
        top = float(view.extent_m[2])
        low = LOW_GRASP_HEIGHT_M if top < LOW_OBJECT_M else GRASP_HEIGHT_M
        return view.table_z_m + max(low, top + PALM_CLEARANCE_M)

    def _arrived(self, view: SceneView, t_s: float) -> bool:
        near = float(np.linalg.norm(view.wrist_m - self.reach.end)) < ARRIVED_M
        return self.reach.done(t_s) and near

    def _moved(self, view: SceneView) -> bool:
        """The object is no longer where it aimed (pushed, knocked over, put back)."""
        return float(np.linalg.norm(view.object_m[:2] - self.aim_xy)) > MOVED_M

    def _goal_wrist_xy(self, view: SceneView) -> np.ndarray:
        """Where the wrist goes so that the object, as it sits in the hand, lands on the goal."""
        in_hand = view.object_m[:2] - view.wrist_m[:2]
        return view.goal_m[:2] - in_hand

    # -- phases ----------------------------------------------------------------------------
    def _start_reach(self, t_s: float, view: SceneView) -> None:
        self.attempts += 1
        tech = technique(self.method, float(view.extent_m[:2].min()), float(view.extent_m[2]))
        self.tech = tech
        along_x = view.extent_m[0] >= view.extent_m[1]
        self.yaw_rad = np.pi / 2 if view.lying and along_x else 0.0  # fingers across it
        self.aim_xy = view.object_m[:2].copy()
        self.grasp_z = self._grasp_z(view)
        above = max(self.grasp_z + 0.12, view.table_z_m + float(view.extent_m[2]) + CLEAR_M)
        self._move(t_s, np.array([*self.aim_xy, above]))
        self._perform(t_s, tech.open)
        self.reopened_at = -np.inf
        self._enter(t_s, "reach")

    def _phase_idle(self, view: SceneView, t_s: float) -> None:
        pass

    def _phase_reach(self, view: SceneView, t_s: float) -> None:
        if not self._arrived(view, t_s):
            return
        if view.closure > HAND_CLOSED:  # the robot hand is still closed: open it first
            if not self.steps and t_s - self.reopened_at > self.traits.patience_s:
                self.reopened_at = t_s
                self._perform(t_s, self.tech.release)
                self.log.append((round(t_s, 2), "hand closed: open it"))
            return
        if self._saw(t_s, True):
            self.aim_xy = view.object_m[:2].copy()  # it looks again before going down
            self._move(t_s, np.array([*self.aim_xy, self.grasp_z]))
            self._enter(t_s, "descend")

    def _phase_descend(self, view: SceneView, t_s: float) -> None:
        if self._moved(view):
            self._give_up(t_s, view)
        elif self._saw(t_s, self._arrived(view, t_s)):
            wrong = self.rng.random() < self.traits.wrong_gesture_p
            self._perform(t_s, (self.tech.wrong_close if wrong else []) + self.tech.close)
            if wrong:
                self.log.append((round(t_s, 2), "wrong gesture"))
            self._enter(t_s, "close")

    def _phase_close(self, view: SceneView, t_s: float) -> None:
        if self._moved(view) and not view.held:
            self._give_up(t_s, view)
        elif not self.steps and self._saw(t_s, view.contacts >= 2):
            self._move(t_s, self.reach.end + [0, 0, LIFT_M], noise=False)
            self._enter(t_s, "lift")
        elif t_s - self.phase_started > self.traits.patience_s + 3.0:
            self._give_up(t_s, view)  # the hand did not close on it: open, up, again

    def _phase_lift(self, view: SceneView, t_s: float) -> None:
        if self._arrived(view, t_s) and self._saw(t_s, view.held):
            surface = view.goal_m[2]
            carry_z = self.grasp_z + LIFT_M + max(surface - view.table_z_m, 0.0)
            self._move(t_s, np.array([self.reach.end[0], self.reach.end[1], carry_z]), False)
            self.goal_wrist_z = carry_z
            self._enter(t_s, "carry")
        elif t_s - self.phase_started > self.traits.patience_s and not view.held:
            self._give_up(t_s, view)  # it stayed on the table or slipped out

    def _phase_carry(self, view: SceneView, t_s: float) -> None:
        if not view.held and t_s - self.phase_started > 1.0:
            if self._saw(t_s, True):
                self._give_up(t_s, view)  # dropped it
            return
        if not self._arrived(view, t_s) or not self._saw(t_s, True):
            return
        off = self._goal_wrist_xy(view) - view.wrist_m[:2]
        if float(np.linalg.norm(off)) > AIM_M:  # not above the goal yet: (re)aim
            self._move(t_s, np.array([*self._goal_wrist_xy(view), self.goal_wrist_z]))
            self.seen_since = None
        else:
            place_z = self.grasp_z + (view.goal_m[2] - view.table_z_m) + 0.01
            self._move(t_s, np.array([self.reach.end[0], self.reach.end[1], place_z]), False)
            self._enter(t_s, "lower")

    def _phase_lower(self, view: SceneView, t_s: float) -> None:
        on_goal = self.reach.done(t_s) and not view.held  # set down before the wrist got there
        if self._saw(t_s, self._arrived(view, t_s) or on_goal):
            self._perform(t_s, self.tech.release)
            self._enter(t_s, "release")

    def _phase_release(self, view: SceneView, t_s: float) -> None:
        if not self.steps and self._saw(t_s, view.contacts == 0):
            self._move(t_s, self.reach.end + [0, 0, 0.12], noise=False)
            self._enter(t_s, "retract")
        elif t_s - self.phase_started > self.traits.patience_s + 3.0:
            self._perform(t_s, self.tech.release)  # try again to let go
            self.phase_started = t_s

    def _phase_retract(self, view: SceneView, t_s: float) -> None:
        # the trial ends with the next object; still the same one: it was not placed
        if self.reach.done(t_s) and t_s - self.phase_started > 3.0:
            self._start_reach(t_s + self._react(), view)

    def _give_up(self, t_s: float, view: SceneView) -> None:
        self.log.append((round(t_s, 2), "try again"))
        closed = view.contacts > 0 or view.closure > HAND_CLOSED
        self._perform(t_s, self.tech.release if closed else self.tech.open)
        up = self.reach.at(np.array([t_s]))[0] + [0, 0, 0.1]
        self._move(t_s, up, noise=False)
        self._enter(t_s, "back_off")

    def _phase_back_off(self, view: SceneView, t_s: float) -> None:
        if self.reach.done(t_s) and self._saw(t_s, view.contacts == 0):
            self._start_reach(t_s, view)
