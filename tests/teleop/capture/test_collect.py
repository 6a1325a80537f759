"""`teleop collect` with the synthetic operator following its prompts."""

import json
import subprocess

import numpy as np
import pytest

from common.recording_files import load_recording
from tests.conftest import teleop

pytestmark = pytest.mark.realtime


SHORT = ["--minutes", "0.25", "--interval", "7", "--hold", "2", "--repeats", "1"]  # 15 s
# 20 %: a busy machine (other jobs, the suite's other worker) slows the live source, and its
# frames are sent with congestion control DROP (collect's own default tolerance: 5 %); counts
# of samples get the same margin
LOADED = 0.2
TOLERANCE = ["--rate-tolerance", str(LOADED)]


def run(argv: list[str]) -> subprocess.CompletedProcess:
    res = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    return res


@pytest.mark.slow
def test_collect_prompts_labels_and_checks_rates(router, spawn, tmp_path):
    spawn(
        "run", "emg_source", "--scenario", "prompted", "--glove-rate-hz", "50", "--connect", router
    )
    out = tmp_path / "session.mcap"
    res = run(
        teleop(
            "collect",
            "--out",
            str(out),
            *SHORT,
            *TOLERANCE,
            "--countdown",
            "1",
            "--connect",
            router,
        )
    )
    assert "SPREAD" in res.stdout and "CONTRACT" in res.stdout and "relax" in res.stdout
    rec = load_recording(out)
    assert (1 - LOADED) * 3000 < len(rec.emg) < 1.05 * 3000 and rec.has_glove
    for name in ("spread", "contraction"):
        held = (rec.labels == rec.label_names.index(name)).sum() / rec.rate_hz
        assert held == pytest.approx(2.0, rel=LOADED)
    # the operator really did the gestures when labelled: contraction is loud
    loud = np.abs(rec.emg[rec.labels == rec.label_names.index("contraction")].astype(float)).mean()
    quiet = np.abs(rec.emg[rec.labels == rec.label_names.index("normal")].astype(float)).mean()
    assert loud > 2 * quiet


def test_collect_reports_missing_data(router, tmp_path):
    res = subprocess.run(
        teleop(
            "collect",
            "--out",
            str(tmp_path / "s.mcap"),
            "--minutes",
            "0.1",
            "--interval",
            "6",
            "--hold",
            "1",
            "--repeats",
            "1",
            "--countdown",
            "0.5",
            "--wait",
            "1",
            "--connect",
            router,
        ),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 1 and "no EMG arrived within 1 s" in res.stderr


@pytest.mark.slow
def test_collect_wrist_motions_for_method_3_then_variance_check(router, spawn, tmp_path):
    spawn("run", "emg_source", "--scenario", "prompted", "--connect", router)
    out = tmp_path / "wrist.mcap"
    wrist = [
        "--minutes",
        "0.47",
        "--interval",
        "7",
        "--hold",
        "2.5",
        "--repeats",
        "1",
        "--countdown",
        "1",
    ]
    gestures = ["--gestures", "flexion,extension,abduction,adduction"]
    res = run(
        teleop("collect", "--out", str(out), *wrist, *gestures, *TOLERANCE, "--connect", router)
    )
    assert "FLEX your wrist" in res.stdout and "LITTLE FINGER" in res.stdout
    rec = load_recording(out)
    for name in ("flexion", "extension", "abduction", "adduction"):
        held = (rec.labels == rec.label_names.index(name)).sum() / rec.rate_hz
        assert held == pytest.approx(2.5, rel=LOADED)
    model = tmp_path / "m3.npz"
    run(teleop("train", str(out), "--method", "matrone", "--out", str(model)))
    table = tmp_path / "v.json"
    res = run(teleop("variance-check", str(out), "--model", str(model), "--json", str(table)))
    assert "C1 follows flexion/extension:" in res.stdout and "C2 follows" in res.stdout
    rows = json.loads(table.read_text())["rows"]
    # the operator followed the prompts: its wrist moved along C1 when told to flex and extend
    assert rows["flexion/extension"]["var_c1"] > 2 * rows["rest"]["var_c1"], rows


def test_collect_refuses_unknown_gestures(tmp_path):
    res = subprocess.run(
        teleop("collect", "--out", str(tmp_path / "x.mcap"), "--gestures", "spread,wave"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "--gestures 'spread,wave'" in res.stderr
