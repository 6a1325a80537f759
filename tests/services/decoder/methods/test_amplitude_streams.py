"""Models trained on an amplitude stream (a file in NinaPro DB1's layout): the stream kind and
log floor travel in the model file, the live stepper computes what training computed, and a
decoder refuses raw frames for such a model."""

import numpy as np
import pytest

from common.messages import EmgFrame
from common.recording_files import ReadOptions, read_recording
from fakes.db1_file import db1_like
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import emg_features
from services.decoder.methods.base import fit_recording, nrmse
from services.decoder.methods.pca import PcaMethod

SMALL = {"krr_max_samples": 800, "krr_cv_samples": 300}


@pytest.fixture(scope="module")
def db1(tmp_path_factory):
    path = db1_like(tmp_path_factory.mktemp("db1") / "S1_A1_E1.mat")
    return read_recording(path, ReadOptions())


def test_a_db1_file_is_read_as_an_amplitude(db1):
    assert db1.signal == "amplitude" and db1.rate_hz == 100.0 and db1.emg.shape[1] == 10
    assert any("RMS" in n for n in db1.meta["notices"])


def test_pca_on_an_amplitude_stream_keeps_its_kind_and_decodes_live_as_trained(db1, tmp_path):
    reps = np.asarray(db1.meta["repetitions"])
    method = fit_recording(PcaMethod(**SMALL), db1)
    assert method.signal_ == "amplitude" and method.amplitude_floor_ > 0
    loaded = PcaMethod.load(method.save(tmp_path / "m.npz"))
    assert loaded.signal_ == "amplitude" and loaded.stream().signal == "amplitude"
    assert loaded.amplitude_floor_ == pytest.approx(method.amplitude_floor_)
    # the stepper's regressor output, frame by frame, is the offline features' prediction
    params = LearnerParams.of(loaded.get_params())
    x = emg_features(db1.emg, 100.0, params, params.regression_features, "amplitude",
                     loaded.amplitude_floor_)  # fmt: skip
    offline = loaded.krr_.predict(x)
    step = loaded.stepper()
    live = [step.models(db1.emg[i : i + 5]).regression for i in range(0, 2000, 5)]
    np.testing.assert_allclose(live, offline[4:2000:5], atol=1e-9)
    # and it follows the glove: far better than its training mean on the last repetition
    test = reps == reps.max()
    truth = method.basis_.components @ (db1.glove_at_emg() - method.basis_.mean_rad).T
    base = nrmse(np.broadcast_to(truth.T[~test].mean(0), truth.T[test].shape), truth.T[test])
    assert np.all(nrmse(offline[test], truth.T[test]) < 0.6 * base)


def test_the_decoder_refuses_raw_frames_for_an_amplitude_model(db1):
    from services.decoder.node import stream_misfit

    method = fit_recording(PcaMethod(**SMALL), db1)
    frame = dict(seq=0, stamp_ns=0, rate_hz=100.0, channels=10, samples=[[0.1] * 10],
                 sample_type="float64", units="V", published_ns=0)  # fmt: skip
    stream = method.stream()
    assert "raw EMG, the model was trained on amplitude" in stream_misfit(stream, EmgFrame(**frame))
    assert stream_misfit(stream, EmgFrame(**frame, signal="amplitude")) == ""


def test_teleop_train_on_a_db1_file_and_with_paper(tmp_path):
    import subprocess

    from services.decoder.methods.base import load_method
    from tests.conftest import teleop

    path = db1_like(tmp_path / "S1_A1_E1.mat", movements=2, repetitions=3)
    for extra, features, center in (([], "context", True), (["--paper"], "envelope", False)):
        model = tmp_path / f"m{len(extra)}.npz"
        res = subprocess.run(
            teleop("train", str(path), "--method", "pca", "--out", str(model), *extra),
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        method = load_method(model, "pca")
        assert method.regression_features == features and method.krr_center == center
        assert method.signal_ == "amplitude" and "RMS" in res.stdout


def test_a_model_file_from_before_the_peak_holds_loads_without_them(db1, tmp_path):
    import json

    method = fit_recording(PcaMethod(**SMALL, context_hold_s=()), db1)
    path = method.save(tmp_path / "old.npz")
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays.pop("header")))
    del header["estimator_params"]["context_hold_s"]  # as files written before them
    np.savez_compressed(path, header=np.array(json.dumps(header)), **arrays)
    loaded = PcaMethod.load(path)  # the stream check decodes a frame: widths agree
    assert loaded.context_hold_s == ()
    x = db1.emg[:400]
    a, b = method.stepper(), loaded.stepper()
    np.testing.assert_allclose(
        [b.models(x[i : i + 5]).regression for i in range(0, 400, 5)],
        [a.models(x[i : i + 5]).regression for i in range(0, 400, 5)],
    )
    assert PcaMethod().context_hold_s == (3.0,)  # a new model holds peaks
