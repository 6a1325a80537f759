"""The simulated study earns its result: the same operator model, given a method that works
and one that does not, tells them apart. In-process sessions (teleop/study/in_process_study.py) on
the real rig: pybullet, the four nodes, the novice seeing only what a person sees."""

import numpy as np
import pytest

from common.hand_model import load_hand
from common.method_registry import method_card, method_class
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.emg_source.simulated_operator.session_file import record_synthetic
from teleop.study.in_process_study import SessionJob, run_session

OBJECTS = "can,cup_large,wood_block"
NOISE = "tests.teleop.noise_method:NoiseMethod"
# two sessions of three objects: one session's outcome hangs on chaotic contacts (a method
# may be as quick as the glove on three lucky trials), the pair holds the mean apart
SEEDS = (500, 501)


def session(name: str, decoder=None, seed: int = SEEDS[0], timeout_s: float = 60.0) -> list:
    job = SessionJob(operator=0, method=name, objects=OBJECTS, seed=seed, trial_timeout_s=timeout_s)
    return run_session(job, method=decoder)


def summary(results) -> tuple[int, float]:
    return sum(r.success for r in results), float(np.mean([r.time_s for r in results]))


@pytest.fixture(scope="module")
def glove() -> dict[int, list]:
    return {seed: session("glove", seed=seed) for seed in SEEDS}


@pytest.mark.slow
def test_a_decoder_that_outputs_noise_loses_clearly(glove):
    placed, mean_s = summary(session(NOISE, timeout_s=40.0))  # it times out: 40 s is enough
    reference = summary(glove[SEEDS[0]])
    assert reference[0] >= 2 and placed <= reference[0] - 2, (reference, placed)
    assert mean_s > 1.5 * reference[1], (reference, mean_s)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hybrid", "pca", "pose_force"])
def test_the_glove_on_a_calibrated_operator_beats_each_emg_method(glove, name):
    """Trained as the study trains them: a 2-minute synthetic session of the method's own."""
    human = load_hand("human_cyberglove22")
    scenario = SCENARIOS[method_card(name).training_scenario][0](2.0)
    rec = record_synthetic(human, scenario, operator=0, seed=1)
    method = fit_recording(method_class(name)(), rec, SubspaceMap.for_hand(human))
    placed, mean_s = summary([r for seed in SEEDS for r in session(name, method, seed)])
    reference = summary([r for seed in SEEDS for r in glove[seed]])
    assert reference[0] >= placed and reference[1] < mean_s, (reference, placed, mean_s)
