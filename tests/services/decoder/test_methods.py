"""The decoder method interface: estimators, registry, safe artifacts, plugins by import path."""

import subprocess
import time

import numpy as np
import pytest
from sklearn.base import clone

from common.codec import decode_any
from common.subspace import SubspaceMap
from services.decoder.artifact import ArtifactError
from services.decoder.methods import load_method, method_class, save_method
from services.emg_source.scenarios import training_protocol
from services.emg_source.session_file import record_synthetic
from tests.conftest import teleop

PLUGIN = "tests.services.decoder.plugin_example:ConstantMethod"


def test_builtin_methods_are_estimators():
    for name in ("hybrid", "pca", "glove"):
        cls = method_class(name)
        est = cls()
        assert cls.name == name and clone(est).get_params() == est.get_params()
    assert method_class("hybrid")(n_trees=7).get_params()["n_trees"] == 7
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        method_class("nope")
    with pytest.raises(ValueError, match="cannot import"):
        method_class("no.such.module:Thing")
    with pytest.raises(ValueError, match="not a DecoderMethod"):
        method_class("numpy:ndarray")


def test_fit_predict_save_load_round_trip(human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=1.0), seed=31)
    psi = SubspaceMap.for_hand(human).to_subspace(rec.glove_at_emg())
    method = method_class("hybrid")(
        n_trees=10, krr_max_samples=300, cv_folds=3, krr_alphas=(0.1,), krr_gammas=(0.03,)
    )
    method.fit(rec.emg, psi, labels=rec.labels, label_names=rec.label_names, rate_hz=200.0)
    out = method.predict(rec.emg[:400])
    assert out.shape == (400, 3) and np.all(np.isfinite(out))
    path = save_method(method, tmp_path / "h.npz")
    again = load_method(path, "hybrid")
    np.testing.assert_allclose(again.predict(rec.emg[:400]), out)
    with pytest.raises(ArtifactError, match="method 'hybrid', not 'pca'"):
        load_method(path, "pca")


def test_a_plugin_by_import_path_needs_trust_for_pickled_models(human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=32)
    rec_path = rec.save(tmp_path / "s.mcap")
    model = tmp_path / "c.npz"
    res = subprocess.run(
        teleop(
            "train", str(rec_path), "--method", PLUGIN, "--out", str(model), "--set", "scale=0.5"
        ),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    with pytest.raises(ArtifactError, match="--trust"):
        load_method(model, PLUGIN)
    assert load_method(model, PLUGIN, trust=True).scale == 0.5


@pytest.mark.slow
def test_the_decoder_service_runs_a_plugin_with_trust(human, router, session, spawn, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=33)
    model = tmp_path / "c.npz"
    method = method_class(PLUGIN)().fit(rec.emg, np.tile([0.2, 0.4, 0.6], (len(rec.emg), 1)))
    save_method(method, model)
    refused = subprocess.run(
        teleop("run", "decoder", "--method", PLUGIN, "--model", str(model), "--connect", router),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert refused.returncode != 0 and "--trust" in refused.stderr
    got = []
    session.declare_subscriber(
        "teleop/rig0/subspace",
        lambda s: got.append(decode_any(s.payload.to_bytes(), str(s.encoding))),
    )
    spawn(
        "run", "decoder", "--method", PLUGIN, "--model", str(model), "--trust", "--connect", router
    )
    time.sleep(3)
    spawn("run", "emg_source", "--connect", router)
    deadline = time.monotonic() + 20
    while len(got) < 20 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert len(got) >= 20
    assert got[-1].method == "constant" and got[-1].psi == pytest.approx([0.2, 0.4, 0.6])
