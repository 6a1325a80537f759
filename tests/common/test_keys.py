import pytest

from common.keys import KeySpace


def test_key_space_of_design_section_7():
    k = KeySpace()
    assert k.emg == "teleop/rig0/emg"
    assert k.subspace == "teleop/rig0/subspace"
    assert k.status("decoder") == "teleop/rig0/status/decoder"
    assert k.alive("decoder", "host-1") == "teleop/rig0/alive/decoder/host-1"
    assert KeySpace(prefix="lab/teleop", rig="b").command == "lab/teleop/b/command"


@pytest.mark.parametrize("rig", ["", "a/b", "*", "r$x", "two words"])
def test_bad_rig_ids_are_refused(rig):
    with pytest.raises(ValueError, match="rig id"):
        KeySpace(rig=rig)
