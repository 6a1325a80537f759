"""emg_source wiring of the pick-and-place study: the novice operator (novice.py) watches the
robot's state, and its EMG, glove angles and wrist pose go out as from any synthetic source.

With ``--clock wall`` it runs in real time. With ``--clock sim`` (lockstep with the bridge's
``--clock sim``) its stamps are simulation time and it runs ``--lookahead`` seconds ahead of the
newest robot state it has seen, no further: the operator sees the rig that late (its visual
latency), and the pipeline runs as fast as the machine allows.
"""

from __future__ import annotations

import logging

import numpy as np

from common.messages import RobotState
from common.runtime import ServiceRuntime
from services.emg_source.simulated_operator.novice import NoviceOperator
from services.emg_source.simulated_operator.operator import SyntheticOperator
from services.emg_source.simulated_operator.operator_constants import OperatorModel, Traits
from services.emg_source.simulated_operator.perception import Perception
from services.emg_source.simulated_operator.synthetic_source import SourceSettings, SyntheticSource

log = logging.getLogger("emg_source")
DECISION_S = 0.02  # the operator decides what to do next every 20 ms of its time


def yaw_palm_down_xyzw(yaw_rad: float) -> list[float]:
    """Palm facing down, turned ``yaw_rad`` about the vertical: (x, y, z, w)."""
    return [float(np.cos(yaw_rad / 2)), float(np.sin(yaw_rad / 2)), 0.0, 0.0]


class StudySource(SyntheticSource):
    """A synthetic source whose chunks come from the novice's decisions."""

    def __init__(
        self,
        rt: ServiceRuntime,
        op: SyntheticOperator,
        settings: SourceSettings,
        technique: str,
        sim_clock: bool = False,
        lookahead_s: float = 0.1,
        model: OperatorModel | None = None,
        experience: int = 0,
    ):
        """``technique``: the method whose instructions the novice follows; ``sim_clock``: stamp
        in simulated time, ``lookahead_s`` ahead of the newest robot state (part of its visual
        delay); ``model``: the operator constants; ``experience``: trials done before."""
        super().__init__(rt, op, settings)
        traits = Traits.for_operator(settings.operator, model)
        self.policy = NoviceOperator(
            technique, traits, settings.seed, op.emg.drift.shape[0], experience
        )
        rng = np.random.default_rng([settings.seed, 3])
        delay = traits.visual_delay_s - (lookahead_s if sim_clock else 0.0)
        self.perception = Perception(traits, rng, delay)
        self.sim_clock = sim_clock
        self.lookahead_s = lookahead_s
        self.seen_s: float | None = None
        self.started = False
        self.logged = 0
        if self.sim_clock:
            self.t0_ns = 0
        rt.subscribe(rt.keys.state, RobotState, self.on_state)
        rt.info["technique"] = technique

    def on_state(self, msg: RobotState) -> None:
        self.perception.add(msg)
        self.seen_s = msg.stamp_ns / 1e9
        if self.sim_clock:
            self.tick()

    def tick(self) -> None:
        if not self.sim_clock:
            super().tick()
            return
        if self.seen_s is None:
            return
        if not self.started:
            wanted = self.tracker.has_subscribers and (
                self.emg.has_subscribers or self.glove.has_subscribers
            )
            if not wanted:
                return
            self.started = True
            log.info("decoder, mapper and robot are up: the study starts")
        horizon = self.seen_s + self.lookahead_s
        while self.sample / self.rate_hz < horizon:
            if not self._publish_frame():
                return

    def _states_clock(self, t_s: float) -> float:
        """The robot states' time at the operator's time ``t_s`` (s since the first sample)."""
        if self.sim_clock or self.t0_ns is None:
            return t_s
        return (self.t0_ns + t_s * 1e9) / 1e9

    def _refill(self) -> None:
        fs = self.rate_hz
        n = max(self.k, round(fs * DECISION_S))
        n -= n % self.k
        t = self.op.sample / fs
        self.policy.update(self.perception.see(self._states_clock(t)), t)
        self.op.act(self.policy.segment)
        self.op.emg.drift = self.policy.drift
        self.palm_xyzw = yaw_palm_down_xyzw(self.policy.yaw_rad)
        wrist = self.policy.wrist_path(t + np.arange(n) / fs)
        self.buffer = self.op.generate(n, wrist)
        self.offset = 0
        for t_s, what in self.policy.log[self.logged :]:
            log.info("t=%.2f s trial %s: %s", t_s, self.policy.trial, what)
        self.logged = len(self.policy.log)
        self.rt.info["phase"] = self.policy.phase
        self._keep(self.buffer)
