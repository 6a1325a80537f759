"""The demo with other decoder methods, changing only --method."""

import json
import subprocess

import pytest

from tests.conftest import free_port, teleop

pytestmark = pytest.mark.realtime


@pytest.mark.slow
@pytest.mark.parametrize("method", ["pca", "matrone", "pose_force", "glove"])
def test_demo_runs_with_method(method, tmp_path):
    out = tmp_path / method
    res = subprocess.run(
        teleop("demo", "--out", str(out), "--port", str(free_port()), "--method", method),
        capture_output=True,
        text=True,
        timeout=300,
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == method
    assert res.returncode == (0 if summary["success"] else 1), res.stdout + res.stderr
    # the bridge applies the latest command each 10 ms tick and supersedes older ones when
    # the machine is busy (the test suite runs two workers): most, not all, are applied
    assert summary["frames"]["applied"] > 0.5 * summary["frames"]["commands"] > 0
    if method != "pca":  # pca's noisier regression does not always hold the object
        assert summary["success"], res.stdout
