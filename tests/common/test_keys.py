import pytest

from common.keys import KeySpace


def test_key_space_of_the_architecture():
    k = KeySpace()
    assert k.emg == "teleop/rig0/emg"
    assert k.subspace == "teleop/rig0/subspace"
    assert k.status("decoder") == "teleop/rig0/status/decoder"
    assert k.alive("decoder", "host-1") == "teleop/rig0/alive/decoder/host-1"
    assert KeySpace(prefix="lab/teleop", rig="b").command == "lab/teleop/b/command"
    assert k.alive_of("decoder") == "teleop/rig0/alive/decoder/*"
    assert k.alive_of() == "teleop/rig0/alive/**"
    assert k.of_every_rig("task") == "teleop/*/task"
    assert k.of_every_rig("status/*") == "teleop/*/status/*"
    with pytest.raises(ValueError, match="unknown topic"):
        k.of_every_rig("nope")


@pytest.mark.parametrize("rig", ["", "a/b", "*", "r$x", "two words"])
def test_bad_rig_ids_are_refused(rig):
    with pytest.raises(ValueError, match="rig id"):
        KeySpace(rig=rig)
