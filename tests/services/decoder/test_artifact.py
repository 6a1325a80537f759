import json

import numpy as np
import pytest

from services.decoder.artifact import ArtifactError, load_artifact, save_artifact
from services.decoder.methods.hybrid import HybridMethod


def test_round_trip_and_method_check(tmp_path):
    path = save_artifact(tmp_path / "m.npz", "other", {"w": np.arange(3)}, {"params": {}})
    header, arrays = load_artifact(path, "other")
    assert header["method"] == "other" and "numpy" in header["libraries"]
    np.testing.assert_array_equal(arrays["w"], np.arange(3))
    with pytest.raises(ArtifactError, match="model for method 'other', not 'hybrid'"):
        HybridMethod.load(path)


def test_bad_files_give_clear_errors(tmp_path):
    with pytest.raises(ArtifactError, match="does not exist"):
        load_artifact(tmp_path / "none.npz", "hybrid")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ArtifactError, match="not a teleop model"):
        load_artifact(junk, "hybrid")


def test_pickled_content_is_never_loaded(tmp_path):
    path = tmp_path / "evil.npz"
    np.savez(path, header=np.array([{"format": "teleop-model"}], dtype=object))
    with pytest.raises(ArtifactError):
        load_artifact(path, "hybrid")


@pytest.fixture(scope="module")
def model_file(tmp_path_factory, human):
    from common.subspace import SubspaceMap
    from services.emg_source.simulated_operator.scenarios import training_protocol
    from services.emg_source.simulated_operator.session_file import record_synthetic

    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=5)
    psi = SubspaceMap.for_hand(human).to_subspace(rec.glove_at_emg())
    method = HybridMethod(
        n_trees=5, krr_max_samples=200, cv_folds=2, krr_alphas=(0.1,), krr_gammas=(0.03,)
    )
    method.fit(rec.emg, psi, labels=rec.labels, label_names=rec.label_names, rate_hz=200.0)
    return method.save(tmp_path_factory.mktemp("model") / "m.npz")


def rewrite(path, out, header_change=None, array_change=None):
    """Repack a model file with its header or one array changed, the way a hand edit would."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays["header"]))
    if header_change:
        header.update(header_change)
    if array_change:
        arrays.update(array_change(arrays))
    arrays["header"] = np.array(json.dumps(header))
    np.savez_compressed(out, **arrays)
    return out


def test_a_truncated_model_file_is_refused_clearly(model_file, tmp_path):
    data = model_file.read_bytes()
    for size in (10, len(data) // 2, len(data) - 30):
        cut = tmp_path / f"cut{size}.npz"
        cut.write_bytes(data[:size])
        with pytest.raises(ArtifactError, match="damaged|not a teleop model") as exc:
            HybridMethod.load(cut)
        assert "allow_pickle" not in str(exc.value)


def test_pickled_content_is_refused_without_numpys_advice(tmp_path):
    path = tmp_path / "evil.npz"
    np.savez(path, header=np.array([{"format": "teleop-model"}], dtype=object))
    with pytest.raises(ArtifactError, match="pickled Python objects") as exc:
        HybridMethod.load(path)
    assert "allow_pickle" not in str(exc.value)


def test_a_tampered_model_file_is_refused(model_file, tmp_path):
    def nudge(arrays):
        return {"krr_dual": arrays["krr_dual"] * 1.01}

    edited = rewrite(model_file, tmp_path / "edited.npz", array_change=nudge)
    with pytest.raises(ArtifactError, match="do not match the digest"):
        HybridMethod.load(edited)


def test_a_header_claiming_another_method_channel_count_or_rate_is_refused(model_file, tmp_path):
    HybridMethod.load(model_file)  # the file itself is fine
    other = rewrite(model_file, tmp_path / "m1.npz", {"method": "pca"})
    with pytest.raises(ArtifactError, match="model for method 'pca', not 'hybrid'"):
        HybridMethod.load(other)
    for change, why in [
        ({"channels": 12}, "claims 12 channels, but its arrays do not decode"),
        ({"channels": 0}, "claims 0 channels"),
        ({"rate_hz": -200.0}, "which no stream has"),
    ]:
        bad = rewrite(model_file, tmp_path / "m2.npz", change)
        with pytest.raises(ArtifactError, match=why):
            HybridMethod.load(bad)


def test_the_decoder_service_refuses_a_tampered_model_before_it_starts(model_file, tmp_path):
    import subprocess

    from tests.conftest import teleop

    bad = rewrite(model_file, tmp_path / "m.npz", {"channels": 12})
    res = subprocess.run(
        teleop("run", "decoder", "--model", str(bad), "--connect-timeout", "1"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 1 and "claims 12 channels" in res.stderr
    assert "Traceback" not in res.stderr
