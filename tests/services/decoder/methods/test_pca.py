"""Method 2: PCA subspace of the glove, KRR from EMG, back-projection into T."""

import numpy as np
import pytest

from common.subspace import SubspaceMap
from services.decoder.artifact import ArtifactError
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.decoder.methods.pca import PcaMethod
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic


@pytest.mark.slow
def test_pca_decoder_follows_the_hand_on_another_session(human, tmp_path):
    hm = SubspaceMap.for_hand(human)
    method = PcaMethod(human=human.name, krr_max_samples=1000, cv_folds=3)
    fit_recording(method, record_synthetic(human, training_protocol(), seed=21), hm)
    assert 1 <= method.basis_.components.shape[0] <= 5
    assert method.summary_["explained_variance"] >= 0.9
    path = method.save(tmp_path / "pca.npz")
    loaded = PcaMethod.load(path)
    with pytest.raises(ArtifactError, match="method 'pca', not 'hybrid'"):
        HybridMethod.load(path)

    test = record_synthetic(human, training_protocol(minutes=1), seed=22)
    decoder = loaded.stepper()
    psi = np.array([decoder.step(test.emg[i : i + 2]).psi for i in range(0, len(test.emg), 2)])
    truth = hm.to_subspace(test.glove_at_emg())[::2]
    normal = test.labels[::2] == 0
    normal[:100] = False
    err = np.sqrt(np.mean((psi[normal, 1] - truth[normal, 1]) ** 2))
    baseline = np.sqrt(np.mean((truth[normal, 1] - truth[normal, 1].mean()) ** 2))
    assert err < 0.5 * baseline  # sigma follows the operator's hand size
    assert np.corrcoef(psi[normal, 1], truth[normal, 1])[0, 1] > 0.85
    # the back-projection is the human model's projection of the PCA reconstruction
    coords = np.array([[0.1, -0.2][: loaded.basis_.components.shape[0]]])
    q = loaded.basis_.mean_rad + coords @ loaded.basis_.components
    np.testing.assert_allclose(loaded.basis_.to_subspace(coords), hm.to_subspace(q))
