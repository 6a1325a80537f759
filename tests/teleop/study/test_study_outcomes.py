"""The simulated study earns its result by mechanism, not by ranking: the same operator model,
given a decoder that outputs noise, a dataglove, and a decoder that gives exactly what the
operator means, orders them as their decoding does. In-process sessions
(teleop/study/in_process_study.py) on the real rig: pybullet, the four nodes, the novice seeing
only what a person sees. Which EMG method is fastest is the study's prediction, not a test."""

import numpy as np
import pytest

from teleop.study.in_process_study import SessionJob, run_session

OBJECTS = "can,cup_large,wood_block"
NOISE = "tests.teleop.noise_method:NoiseMethod"
# two sessions of three objects: one session's outcome hangs on chaotic contacts, the pair
# holds the means apart
SEEDS = (500, 501)
# what a perfect decoder of the glove's natural hand gives: the shape the operator means, the
# hand's wobble and the glove's noise taken out (operator 0 makes the nominal poses, so the
# glove's default calibration is exactly its own)
PERFECT = (("hold_tremor", 0.0), ("glove_noise_rad", 0.0))


def session(name: str, decoder=None, seed: int = SEEDS[0], timeout_s: float = 60.0, constants=None):
    job = SessionJob(0, name, OBJECTS, seed, trial_timeout_s=timeout_s, constants=constants)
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
def test_a_perfect_decoder_is_at_least_as_fast_as_the_glove(glove):
    perfect = summary([r for seed in SEEDS for r in session("glove", None, seed, 60.0, PERFECT)])
    reference = summary([r for seed in SEEDS for r in glove[seed]])
    assert perfect[0] >= reference[0] and perfect[1] <= reference[1], (reference, perfect)
