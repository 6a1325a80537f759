"""What the simulated operator sees of the rig: an :class:`Observation` with only what a person
watching the robot can see, late and noisy. Pure: no I/O.

The robot's state carries more (contact counts, whether the scorer counts the object lifted,
the hand's joint angles); :class:`Perception` reads only the fields named in
:data:`OBSERVED_FIELDS`, so the operator model cannot use simulator ground truth (tested by
construction); of the state itself only its stamp and how fast the fingers move (a person
sees motion). Seen distances get noise (operator_constants.py); the view
is the newest state at least ``visual_delay_s`` old.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from common.messages import RobotState, TaskState
from services.emg_source.simulated_operator.operator_constants import Traits

OBSERVED_FIELDS = (
    "trial",
    "object_position_m",
    "object_extent_m",
    "object_lying",
    "goal_position_m",
    "wrist_position_m",
    "finger_gaps_m",
    "hand_opening_m",
    "finger_spread",
)  # of TaskState; also the state's stamp: when the rig looked like this


@dataclass(frozen=True)
class Observation:
    """The rig as the operator sees it (world frame, m; ``t_s``: when it looked like this)."""

    t_s: float
    trial: int
    object_m: np.ndarray  # its centre
    extent_m: np.ndarray  # its bounding box, as it lies
    lying: bool  # a long object on its side
    goal_m: np.ndarray  # x, y and the height of the surface it goes on
    wrist_m: np.ndarray  # the robot's wrist
    gaps_m: np.ndarray  # each robot finger's distance from the object
    opening_m: float  # how wide the robot hand is open (fingertip to fingertip)
    spread: float  # how far the robot's fingers are turned apart, 0..1
    finger_speed_rad_s: float  # how fast the robot's fingers move (the fastest joint)

    @property
    def bottom_z_m(self) -> float:
        """The height of the object's underside."""
        return float(self.object_m[2] - self.extent_m[2] / 2)


class Perception:
    """Turns robot states into observations, ``traits.visual_delay_s`` late, with noise."""

    def __init__(self, traits: Traits, rng: np.random.Generator, delay_s: float | None = None):
        """``delay_s``: the delay this perception adds (default the operator's visual delay;
        less when the states already arrive late)."""
        self.traits, self.rng = traits, rng
        self.delay_s = traits.visual_delay_s if delay_s is None else max(delay_s, 0.0)
        self._states: deque[tuple[float, TaskState, float]] = deque()

    def add(self, state: RobotState) -> None:
        """Keep a state of the study rig (others, and states without a trial, are ignored)."""
        task = state.task
        if task is None or task.trial is None or task.object_position_m is None:
            return
        speed = max((abs(v) for v in state.velocities_rad_s), default=0.0)
        self._states.append((state.stamp_ns / 1e9, task, speed))

    def see(self, t_s: float) -> Observation | None:
        """What the operator sees at ``t_s`` (s, the states' clock); None before any view."""
        while len(self._states) > 1 and self._states[1][0] <= t_s - self.delay_s:
            self._states.popleft()
        if not self._states or self._states[0][0] > t_s - self.delay_s:
            return None
        return self.observe(*self._states[0])

    def observe(self, stamp_s: float, task: TaskState, speed_rad_s: float) -> Observation:
        """One noisy look at ``task`` (reads only OBSERVED_FIELDS) and fingers moving at
        ``speed_rad_s``."""
        seen = {name: getattr(task, name) for name in OBSERVED_FIELDS}
        tr, rng = self.traits, self.rng

        def position(xyz) -> np.ndarray:
            return np.asarray(xyz, float) + tr.position_noise_m * rng.standard_normal(3)

        def distance(d: np.ndarray) -> np.ndarray:
            d = np.asarray(d, float)
            sd = tr.gap_noise_m + tr.gap_weber * d
            return np.maximum(d + sd * rng.standard_normal(d.shape), 0.0)

        gaps = seen["finger_gaps_m"] or [np.inf]
        spread = seen["finger_spread"] or 0.0
        return Observation(
            t_s=stamp_s,
            trial=int(seen["trial"]),
            object_m=position(seen["object_position_m"]),
            extent_m=np.asarray(seen["object_extent_m"], float),
            lying=bool(seen["object_lying"]),
            goal_m=np.asarray(seen["goal_position_m"], float),
            wrist_m=position(seen["wrist_position_m"]),
            gaps_m=distance(np.asarray(gaps, float)),
            opening_m=float(distance(np.array(seen["hand_opening_m"] or 0.0))),
            finger_speed_rad_s=speed_rad_s * float(rng.lognormal(0.0, tr.speed_noise)),
            spread=float(np.clip(spread + tr.spread_noise * rng.standard_normal(), 0.0, 1.0)),
        )
