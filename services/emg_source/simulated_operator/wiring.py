"""The simulated operator as a live source on a runtime (zenoh or in-memory): the one wiring of
it that the service's main, the in-process pipeline and the study use."""

from __future__ import annotations

from dataclasses import dataclass

from common.runtime import ServiceRuntime
from services.emg_source.simulated_operator.operator import SyntheticOperator
from services.emg_source.simulated_operator.operator_constants import OperatorModel
from services.emg_source.simulated_operator.study_source import StudySource
from services.emg_source.simulated_operator.synthetic_source import SourceSettings, SyntheticSource

LOCKSTEP_TICK_S = 0.05  # on the simulated clock the source is polled this often (wall s)


@dataclass(frozen=True)
class Study:
    """The pick-and-place study's novice: ``technique``, the method whose instructions it
    follows; ``model``, the operator constants (None: the typical ones); ``experience``, the
    trials it did before this session."""

    technique: str
    model: OperatorModel | None = None
    experience: int = 0


def build_source(
    rt: ServiceRuntime,
    op: SyntheticOperator,
    settings: SourceSettings,
    study: Study | None = None,
    sim_clock: bool = False,
    lookahead_s: float = 0.1,
) -> SyntheticSource:
    """``op``'s source on ``rt``, ticking once a frame (every :data:`LOCKSTEP_TICK_S` on the
    simulated clock, ``sim_clock``, where it runs ``lookahead_s`` ahead of the newest robot
    state); with ``study``, the novice watches the rig and acts (study_source.py)."""
    if study is None:
        src = SyntheticSource(rt, op, settings)
    else:
        src = StudySource(
            rt, op, settings, study.technique, sim_clock, lookahead_s, study.model,
            study.experience,
        )  # fmt: skip
    period = LOCKSTEP_TICK_S if sim_clock else settings.samples_per_frame / settings.rate_hz
    rt.every(period, src.tick)
    return src
