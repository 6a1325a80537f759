"""The staleness monitor: quiet while it fills its window and while the band fits, advising
once the live confidence stays under its share of the session's, clearing with hysteresis."""

import pytest

from services.decoder.staleness import DEFAULT_RATIO, StalenessMonitor


def feed(monitor, value, seconds, dt=0.01):
    for _ in range(round(seconds / dt)):
        monitor.add(value, dt)


def test_the_monitor_advises_on_a_drop_and_clears_after_a_recovery():
    m = StalenessMonitor(reference=0.9, window_s=10.0)
    feed(m, 0.5, 5.0)
    assert m.status().state == "watching" and "5 s seen" in m.status().describe()
    feed(m, 0.89, 25.0)
    assert m.status().state == "ok"
    feed(m, 0.9 * DEFAULT_RATIO - 0.05, 30.0)
    status = m.status()
    assert status.state == "advised" and "recalibrat" in status.describe()
    # just above the ratio is not enough to clear: the hysteresis holds the advice
    feed(m, 0.9 * (DEFAULT_RATIO + 0.01), 60.0)
    assert m.status().state == "advised"
    feed(m, 0.9, 60.0)
    assert m.status().state == "ok" and m.status().confidence == pytest.approx(0.9, abs=0.01)


def test_a_monitor_of_impossible_settings_says_so():
    with pytest.raises(ValueError, match="reference"):
        StalenessMonitor(reference=0.0)
    with pytest.raises(ValueError, match="ratio"):
        StalenessMonitor(reference=0.9, ratio=1.5)
