"""The band's rotation from class profiles: found for every turn, undone exactly."""

import numpy as np
import pytest

from services.decoder.donning import channel_profile, estimate_rotation, unrotate


def session(rng, turn=0, gain=1.0, n=600):
    """Three classes of raw EMG on 8 electrodes, each class loud on its own electrodes."""
    pattern = np.array(
        [[1, 1, 1, 1, 1, 1, 1, 1], [9, 5, 1, 1, 1, 1, 2, 4], [1, 2, 6, 9, 4, 1, 1, 1]]
    )
    labels = np.repeat(np.arange(3), n)
    emg = rng.standard_normal((3 * n, 8)) * pattern[labels] * gain + 0.5  # a DC offset too
    return np.roll(emg, turn, axis=1), labels


@pytest.mark.parametrize("turn", range(-3, 5))
def test_every_turn_of_the_band_is_found_and_undone(turn):
    rng = np.random.default_rng(turn + 10)
    ref = channel_profile(*session(rng), 3, "raw")
    emg, labels = session(rng, turn, gain=2.5)  # louder contact: not a rotation
    found = estimate_rotation(ref, channel_profile(emg, labels, 3, "raw"))
    assert found.electrodes == (turn if turn <= 4 else turn - 8)
    assert found.clarity > 3 and len(found.mismatch) == 8
    back = unrotate(emg, found.electrodes)
    louder = ref + np.log(2.5)
    np.testing.assert_allclose(channel_profile(back, labels, 3, "raw"), louder, atol=0.15)
    assert ("not turned" in found.describe()) == (turn == 0)


def test_classes_missing_on_one_side_are_left_out_and_none_in_common_is_an_error():
    rng = np.random.default_rng(0)
    ref = channel_profile(*session(rng), 3, "raw")
    emg, labels = session(rng, 2)
    partial = channel_profile(emg[labels == 1], labels[labels == 1], 3, "raw")
    assert np.isnan(partial[[0, 2]]).all()
    assert estimate_rotation(ref, partial).electrodes == 2
    with pytest.raises(ValueError, match="none of the classes"):
        estimate_rotation(ref[:1] * np.nan, partial)


def test_each_electrode_s_change_of_gain_is_found_within_its_bound_and_undone():
    from services.decoder.donning import GAIN_BOUND, gain_change, to_model_frame

    rng = np.random.default_rng(3)
    ref = channel_profile(*session(rng), 3, "raw")
    contact = np.array([1.0, 1.3, 0.8, 1.0, 1.0, 1.5, 1.0, 0.1])  # the last nearly lost
    emg, labels = session(rng, turn=1)
    emg = emg * np.roll(contact, 1)  # the band turned by one, its electrodes' contact changed
    back = to_model_frame(emg, 1, np.zeros(8))
    change = gain_change(ref, channel_profile(back, labels, 3, "raw"))
    np.testing.assert_allclose(change[:7], np.log(contact[:7]), atol=0.1)
    assert change[7] == pytest.approx(-GAIN_BOUND)
    fixed = channel_profile(to_model_frame(emg, 1, change), labels, 3, "raw")
    np.testing.assert_allclose(fixed[:, :7], ref[:, :7], atol=0.15)
