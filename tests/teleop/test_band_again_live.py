"""The band put on again, live: the decoder's status advises a recalibration (teleop ps shows
it), `teleop collect --recalibrate` records the 15 s, `teleop train --update` finds the turn,
and the updated model fits the band again (its status ``ok`` after a 20 s window)."""

import json
import subprocess

import pytest

from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import teleop, wait_for

pytestmark = [pytest.mark.realtime, pytest.mark.slow]
OPERATOR, TURN = "2", 2


def decoder_row(router: str) -> dict | None:
    res = subprocess.run(
        teleop("ps", "--json", "--connect", router), capture_output=True, text=True, timeout=30
    )
    rows = [r for r in json.loads(res.stdout or "[]") if r["service"] == "decoder" and r["pid"]]
    return rows[0] if rows else None


def test_stale_advice_recalibration_and_the_band_fitting_again(router, spawn, human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=1.0), operator=int(OPERATOR), seed=31)
    model = fit_recording(HybridMethod(), rec, SubspaceMap.for_hand(human)).save(tmp_path / "m.npz")
    spawn("run", "emg_source", "--scenario", "prompted", "--operator", OPERATOR, "--band-turn",
          str(TURN), "--seed", "32", "--connect", router)  # fmt: skip
    decoder = spawn("run", "decoder", "--model", str(model), "--connect", router)
    row = wait_for(
        lambda: (r := decoder_row(router)) and "recalibrat" in str(r.get("note")) and r,
        120,
        "the decoder advising a recalibration in teleop ps",
    )
    assert row["info"]["band_rotation_electrodes"] == 0
    short = tmp_path / "short.mcap"
    res = subprocess.run(
        teleop("collect", "--recalibrate", "--out", str(short), "--countdown", "1",
               "--rate-tolerance", "0.2", "--connect", router),
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    assert "SPREAD" in res.stdout and "CONTRACT" in res.stdout
    updated = tmp_path / "updated.npz"
    res = subprocess.run(
        teleop("train", str(short), "--update", str(model), "--out", str(updated)),
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0 and f"turned +{TURN} electrodes" in res.stdout, res.stderr
    decoder.terminate()
    decoder.wait(10)
    # the prompted operator leaves when collect is done: the same band, moving freely
    spawn("run", "emg_source", "--scenario", "free", "--operator", OPERATOR, "--band-turn",
          str(TURN), "--seed", "33", "--connect", router)  # fmt: skip
    spawn("run", "decoder", "--model", str(updated), "--connect", router)
    row = wait_for(
        lambda: (
            (r := decoder_row(router)) and str(r["info"].get("donning", "")).startswith("ok") and r
        ),
        120,
        lambda: f"the updated model's decoder saying the band fits: {decoder_row(router)}",
    )
    assert row["info"]["band_rotation_electrodes"] == TURN and not row.get("note")
