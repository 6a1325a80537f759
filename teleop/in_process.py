"""The pipeline in one process: the four services' nodes on an in-memory bus, in simulated
time (a manual clock that jumps from one due task to the next). No router, no network, no
waiting: the same node logic as the services run over zenoh, deterministic and as fast as the
machine allows. `teleop demo --in-process` runs it; tests use it to check every method's grasp.
"""

from __future__ import annotations

from collections.abc import Callable

from common.bus import MemoryBus, MemoryNetwork
from common.clock import ManualClock
from common.hand_model import HandModel
from common.keys import KeySpace
from common.runtime import ServiceRuntime
from services.decoder.methods.base import DecoderMethod
from services.decoder.node import attach
from services.emg_source.simulated_operator.forward_model import AMPLIFIERS, Amplifier
from services.emg_source.simulated_operator.operator import Segment, SyntheticOperator
from services.emg_source.simulated_operator.synthetic_source import SourceSettings
from services.emg_source.simulated_operator.wiring import build_source
from services.mapper.node import MapperSettings, build_mapper
from services.robot_bridge.sim.node import SimRig, build_bridge
from teleop.run_report import Capture

ORDER = ("emg_source", "decoder", "mapper", "robot_bridge")  # upstream first, each instant


def step_runtimes(clock: ManualClock, runtimes: dict[str, ServiceRuntime]) -> None:
    """Jump ``clock`` to the next due task; run what is due, then every message it caused,
    until no runtime has any left."""
    clock.now_s = min(rt.next_due_s() for rt in runtimes.values())
    for rt in runtimes.values():
        rt.run_due()
        while sum(r.process() for r in runtimes.values()):
            pass


class InProcessPipeline:
    """emg_source (a synthetic operator) -> decoder -> mapper -> robot_bridge (pybullet)."""

    def __init__(
        self,
        method: DecoderMethod,
        segments: list[Segment],
        human: HandModel,
        robot_hand: str = "schunk_sdh",
        operator: int = 0,
        seed: int = 0,
        keys: KeySpace | None = None,
        stepper_options: dict | None = None,
        amplifier: Amplifier = AMPLIFIERS["myo"],
    ) -> None:
        """``segments``: the operator's scenario; ``human``: the glove's hand model;
        ``amplifier``: what the EMG looks like (its rate, 100 frames/s)."""
        self.network = MemoryNetwork()
        self.clock = ManualClock()
        self.keys = keys or KeySpace()
        self.runtimes = {name: self._runtime(name) for name in ORDER}
        rt = self.runtimes
        self.sim, _ = SimRig().build()
        build_bridge(rt["robot_bridge"], self.sim)
        build_mapper(rt["mapper"], MapperSettings(robot_hand))
        attach(rt["decoder"], method, method.stepper(**(stepper_options or {})))
        settings = SourceSettings(
            rate_hz=amplifier.rate_hz,
            samples_per_frame=amplifier.samples_per_frame,
            operator=operator,
            seed=seed,
        )
        op = SyntheticOperator(
            human, segments, operator, seed, settings.rate_hz, amplifier=amplifier
        )
        self.source = build_source(rt["emg_source"], op, settings)

    def _runtime(self, name: str) -> ServiceRuntime:
        return ServiceRuntime(
            name, MemoryBus(self.network), self.keys, instance=f"{name}-0", clock=self.clock
        )

    def tap(self, key: str, on_payload: Callable[[str, bytes, str], None]) -> None:
        """Hand every payload published under ``key`` to ``on_payload(key, payload, enc)``."""
        MemoryBus(self.network).subscribe(key, on_payload)

    def step(self) -> None:
        """Jump the clock to the next due task; run what is due, then every message it
        caused, until no runtime has any left."""
        step_runtimes(self.clock, self.runtimes)

    def run(self, after_source_s: float = 1.0, limit_s: float = 600.0) -> None:
        """Until the operator's scenario is over and ``after_source_s`` more (simulated s)."""
        start = self.clock.now_s
        while not self.runtimes["emg_source"].stopped and self.clock.now_s - start < limit_s:
            self.step()
        end = self.clock.now_s + after_source_s
        while self.clock.now_s < end:
            self.step()

    def run_captured(self, capture: Capture) -> None:
        """:meth:`run`, with every payload of the rig kept in ``capture`` meanwhile."""
        self.tap(self.keys.everything, capture.on_payload)
        capture.start()
        self.run()
        capture.stop()

    def close(self) -> None:
        for rt in self.runtimes.values():
            rt.close()
        self.sim.close()
