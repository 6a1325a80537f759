"""bench/soak.py for 5 minutes, with a recorder and the view: every window measured, every
service alive to the end. The figures an hour must meet are the bench's to show (README), not
this test's: a loaded CI box may lose a frame or slow a window, so the bounds here are loose."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

SOAK = Path(__file__).resolve().parents[2] / "bench" / "soak.py"


@pytest.mark.slow
def test_five_minutes_of_the_pipeline_measured_per_window(tmp_path):
    out = tmp_path / "soak.json"
    done = subprocess.run(
        [sys.executable, str(SOAK), "--minutes", "5", "--window-minutes", "1", "--recorder",
         "--view", "--json", str(out)],
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    windows, summary = result["windows"], result["summary"]
    assert len(windows) == 5 and summary["frames"] == sum(w["frames"] for w in windows)
    for w in windows:  # the synthetic Myo: 100 frames/s, a command per frame
        assert w["frames"] > 0.8 * 100 * 60 and w["commands"] > 0.8 * w["frames"], w
        assert set(w["services"]) == {
            "router", "robot_bridge", "mapper", "decoder", "emg_source", "record", "view",
            "foxglove_client",
        }  # fmt: skip
    assert summary["lost_frames"] <= 0.01 * summary["frames"], summary
    assert all(abs(g) < 50 for g in summary["memory_growth_mb"].values()), summary
    assert "lost" in done.stdout and "memory growth" in done.stdout
    emg = summary["view_messages"].get("/rig0/emg", 0)  # the view served the EMG throughout
    assert emg > 0.5 * summary["frames"], summary["view_messages"]
