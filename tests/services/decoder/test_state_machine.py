import numpy as np
import pytest

from services.decoder.state_machine import HybridStateMachine, StateMachineConfig

DT = 0.01
REG = np.array([0.6, 0.3])


def run(sm, gesture, seconds, stalled=False, reg=REG):
    out = None
    for _ in range(round(seconds / DT)):
        out = sm.step(gesture, reg, stalled, DT)
    return out


def machine(**kw):
    return HybridStateMachine(StateMachineConfig(settle_s=0.0, **kw))


def test_normal_follows_the_regressor_and_alpha_starts_at_its_minimum():
    sm = machine()
    psi = run(sm, "normal", 0.1, reg=np.array([0.7, 0.2]))
    np.testing.assert_allclose(psi, [0.0, 0.7, 0.2])
    assert sm.mode == "normal"


def test_spread_moves_alpha_at_delta_and_freezes_sigma_epsilon():
    sm = machine(spread_rate_per_s=0.5, min_gesture_s=0.1)
    run(sm, "normal", 1.0)
    psi = run(sm, "spread", 1.1, reg=np.array([0.0, 0.9]))
    assert sm.mode == "spread"
    assert psi[0] == pytest.approx(0.5 * 1.0, abs=0.02)  # 0.1 s of debounce
    np.testing.assert_allclose(psi[1:], REG)
    psi = run(sm, "normal", 0.5)  # the release is debounced too: 0.1 s more spreading
    assert sm.mode == "normal" and psi[0] == pytest.approx(0.55, abs=0.02)


def test_alpha_bounces_at_its_limits():
    sm = machine(spread_rate_per_s=1.0, min_gesture_s=0.0)
    run(sm, "normal", 0.1)
    trace = [sm.step("spread", REG, False, DT)[0] for _ in range(150)]
    assert max(trace) == pytest.approx(1.0)
    assert trace[-1] == pytest.approx(0.5, abs=0.03)  # 1.0 up, then 0.5 back down
    assert min(trace[110:]) < 1.0


def test_contraction_ramps_sigma_down_until_stall_then_second_contraction_releases():
    sm = machine(close_rate_per_s=0.3, min_gesture_s=0.1)
    run(sm, "normal", 1.0)
    run(sm, "contraction", 0.3)
    assert sm.mode == "closing"
    psi = run(sm, "normal", 1.0, reg=np.array([0.9, 0.9]))  # regressor ignored
    assert psi[1] == pytest.approx(0.6 - 0.3 * 1.2, abs=0.02)
    assert psi[2] == pytest.approx(0.3)
    held = run(sm, "normal", 0.5, stalled=True)
    assert sm.mode == "holding"
    assert run(sm, "normal", 0.5, stalled=True)[1] == pytest.approx(held[1])
    run(sm, "contraction", 0.3, stalled=True)
    psi = run(sm, "normal", 0.2, reg=np.array([0.8, 0.1]))
    assert sm.mode == "normal"
    np.testing.assert_allclose(psi[1:], [0.8, 0.1])


def test_brief_flicker_is_not_a_gesture():
    sm = machine(min_gesture_s=0.15)
    run(sm, "normal", 0.5)
    run(sm, "contraction", 0.1)
    run(sm, "normal", 0.5)
    assert sm.mode == "normal"


def test_closing_stops_at_the_closed_limit():
    sm = machine(close_rate_per_s=1.0, min_gesture_s=0.0, sigma_limits=(-0.05, 1.0))
    run(sm, "normal", 0.1)
    run(sm, "contraction", 0.1)
    assert run(sm, "normal", 3.0)[1] == pytest.approx(-0.05)


def test_freeze_restores_values_from_before_the_gesture_onset():
    sm = machine(min_gesture_s=0.1, freeze_lookback_s=0.2)
    run(sm, "normal", 1.0)
    run(sm, "normal", 0.1, reg=np.array([0.0, 0.0]))  # the regressor reacts to gesture EMG
    psi = run(sm, "spread", 0.3, reg=np.array([0.0, 0.0]))
    np.testing.assert_allclose(psi[1:], REG)


def test_bad_rates_are_refused():
    with pytest.raises(ValueError):
        StateMachineConfig(spread_rate_per_s=0)
