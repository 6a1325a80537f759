"""One session of the pick-and-place study in one process: the novice's emg_source, the
decoder, the mapper and the robot bridge on the study rig, their nodes on an in-memory bus in
simulated time (a manual clock that jumps from one due task to the next), as
teleop/in_process.py runs the demo. The same node logic as the services run over zenoh, without
the lockstep's round trips: `teleop experiment --in-process` runs its sessions this way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from common.bus import MemoryBus, MemoryNetwork
from common.clock import ManualClock
from common.hand_model import load_hand
from common.keys import KeySpace
from common.method_registry import method_card, method_class
from common.runtime import ServiceRuntime
from services.decoder.methods.base import DecoderMethod, load_method
from services.decoder.node import attach
from services.emg_source.simulated_operator.operator import SyntheticOperator
from services.emg_source.simulated_operator.operator_constants import OperatorModel, Traits
from services.emg_source.simulated_operator.synthetic_source import SourceSettings
from services.emg_source.simulated_operator.wiring import Study, build_source
from services.mapper.node import build_mapper
from services.robot_bridge.sim.node import SimRig, build_bridge
from services.robot_bridge.sim.pick_place_trials import TrialResult
from teleop.in_process import ORDER, step_runtimes
from teleop.study.plan import STUDY_ARMS, STUDY_HUMAN


@dataclass(frozen=True)
class SessionJob:
    """One operator using one method on the objects (names separated by commas)."""

    operator: int
    method: str
    objects: str
    seed: int
    model: Path | None = None  # the trained model, or a glove method's operator calibration
    trial_timeout_s: float = 240.0
    practice: int = 0
    experience: int = 0  # trials of the study the operator did before this session
    constants: tuple[tuple[str, float], ...] | None = None  # operator model values
    human: str = STUDY_HUMAN
    arm: str = STUDY_ARMS[0]  # the rig's arm, one of STUDY_ARMS


def build_method(job: SessionJob) -> DecoderMethod:
    """The session's decoder: its trained model loaded, or a method that learns nothing
    configured (with the operator's calibration when it reads the glove)."""
    if method_card(job.method).targets == "none":
        cls = method_class(job.method)
        known = cls().get_params()
        given = {"human": job.human, "calibration": job.model and str(job.model)}
        return cls(**{k: v for k, v in given.items() if k in known}).fit()
    if job.model is None:
        raise ValueError(f"method {job.method} needs a trained model")
    return load_method(job.model, job.method)


def run_session(
    job: SessionJob,
    on_trial: Callable[[TrialResult], None] | None = None,
    method: DecoderMethod | None = None,
) -> list[TrialResult]:
    """Every trial of ``job`` (``method``: the decoder to use instead of ``job.model``)."""
    net, clock, keys = MemoryNetwork(), ManualClock(), KeySpace()
    # every message kept, as `teleop experiment` runs its processes with --congestion block
    rts = {
        name: ServiceRuntime(
            name, MemoryBus(net), keys, instance=f"{name}-0", clock=clock, block=True
        )
        for name in ORDER
    }
    scene, trials = SimRig(
        "pick_place", job.objects, job.trial_timeout_s, job.practice, arm=job.arm
    ).build()
    assert trials is not None  # the pick-and-place rig has them
    build_bridge(rts["robot_bridge"], scene, trials)
    build_mapper(rts["mapper"])
    method = method or build_method(job)
    attach(rts["decoder"], method, method.stepper())
    settings = SourceSettings(operator=job.operator, seed=job.seed)
    model = OperatorModel(dict(job.constants)) if job.constants else None
    study = Study(job.method, model, job.experience)
    hand = Traits.for_operator(job.operator, model).hand_dynamics()
    op = SyntheticOperator(
        load_hand(job.human), None, job.operator, job.seed, settings.rate_hz, dynamics=hand
    )
    build_source(rts["emg_source"], op, settings, study)
    limit_s = clock.now_s + len(trials.objects) * (job.trial_timeout_s + 30.0)
    reported = 0
    try:
        while not trials.finished and clock.now_s < limit_s:
            step_runtimes(clock, rts)
            if on_trial is not None:
                for result in trials.results[reported:]:
                    on_trial(result)
            reported = len(trials.results)
    finally:
        for rt in rts.values():
            rt.close()
        scene.close()
    if not trials.finished:
        raise RuntimeError(f"session o{job.operator}_{job.method} did not finish its trials")
    return trials.results
