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
