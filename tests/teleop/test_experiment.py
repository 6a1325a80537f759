"""`teleop experiment` end to end, short: one simulated novice picks and places the can with
the dataglove (no model to train) and with Method 1 (trained on its own synthetic session),
each through emg_source, decoder, mapper and robot_bridge over a real router, in lockstep
simulated time; the table, the chart and the CSV are written."""

import csv
import json
import os
import subprocess

import pytest

from tests.conftest import free_port, teleop


@pytest.mark.slow
def test_a_short_study_runs_end_to_end(tmp_path):
    out = tmp_path / "study"
    argv = teleop(
        "experiment", "--operators", "1", "--methods", "glove,hybrid", "--objects", "can",
        "--trial-timeout", "90", "--training-minutes", "1", "--out", str(out),
        "--port", str(free_port()), "--frames",
    )  # fmt: skip
    run = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert sorted(r["method"] for r in rows) == ["glove", "hybrid"]
    for r in rows:
        assert r["object"] == "can" and r["operator"] == "0"
        assert 0 < float(r["time_s"]) <= 90
        if r["success"] == "True":
            assert int(r["tries"]) >= 1
    table = json.loads((out / "table.json").read_text())
    assert [m["method"] for m in table["methods"]] == [r["method"] for r in rows]
    assert "in the paper" in table["ordering"]
    assert "37.6 +- 3.8" in (out / "table.md").read_text()
    assert (out / "times_per_object.png").stat().st_size > 1000
    assert any((out / "frames").rglob("*.png"))
    for service in ("emg_source", "decoder", "mapper", "robot_bridge"):
        log = (out / "logs" / "o0_hybrid" / f"{service}.log").read_text()
        assert "rejected': 0" in log and "errors': 0" in log, log[-2000:]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--methods", "hybrid,telepathy"], "--methods hybrid,telepathy"),
        (["--methods", "pca,pca"], "distinct"),
        (["--objects", "can,anvil"], "unknown objects ['anvil']"),
        (["--operators", "0"], "must be positive"),
        (["--gui"], "--gui needs a display"),
    ],
)
def test_bad_arguments_say_what_is_wrong(tmp_path, args, message):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    argv = teleop("experiment", "--out", str(tmp_path), "--port", str(free_port()), *args)
    run = subprocess.run(argv, capture_output=True, text=True, timeout=60, env=env)
    assert run.returncode != 0 and message in run.stderr, run.stderr
