import numpy as np
import pytest

from common.hand_model import load_hand
from services.mapper.core import HandMapper, PsiOutOfRange


def test_maps_psi_to_sdh_joints_within_limits():
    m = HandMapper(load_hand("schunk_sdh"))
    assert m.joint_names[0] == "knuckle"
    q = m.joints_for(np.array([1.0, -0.05, 1.0]))
    np.testing.assert_allclose(np.degrees(q), [90, 10, 90, 10, 90, 10, 90], atol=1e-6)
    q = m.joints_for(np.array([1.5, 1.5, -1.5]))
    assert np.all(q >= m.map.model.lower_rad) and np.all(q <= m.map.model.upper_rad)


@pytest.mark.parametrize("psi", [[np.nan, 0, 0], [0, 5.0, 0], [0, 0]])
def test_refuses_bad_psi(psi):
    with pytest.raises(PsiOutOfRange):
        HandMapper(load_hand("sdh")).joints_for(np.array(psi))
