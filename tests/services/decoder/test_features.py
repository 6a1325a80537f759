"""The windowed features against LibEMG's own (tests/data/libemg_features, computed by LibEMG
2.0.3 on the real recordings), and streaming against offline."""

from pathlib import Path

import numpy as np
import pytest

from services.decoder.feature_specs import FEATURE_SETS, feature_names
from services.decoder.features import feature_extractor

REFERENCE = Path(__file__).resolve().parents[2] / "data" / "libemg_features" / "reference.npz"
NAMES = ("MAV", "RMS", "WL", "ZC", "SSC", "VAR", "M0", "M2", "M4", "SPARSI", "IRF", "WLF")


@pytest.mark.parametrize("recording", ["R_0_C_0_EMG", "R_3_C_1_EMG"])
def test_matches_libemg_on_real_myo_data(libemg_dir, recording):
    ref = np.load(REFERENCE)
    emg = np.loadtxt(libemg_dir / f"{recording}.csv", delimiter=",")
    ends = ref[f"{recording}/window_end"]
    for name in NAMES:
        extractor = feature_extractor(name.lower(), 200.0, 8, 0.5, 2.0, 0.2)
        ours = extractor(emg)[ends]
        np.testing.assert_allclose(ours, ref[f"{recording}/{name}"], rtol=1e-7, atol=1e-9)


def test_groups_are_feature_major_blocks(libemg_dir):
    emg = np.loadtxt(libemg_dir / "R_1_C_2_EMG.csv", delimiter=",")
    td = feature_extractor("td", 200.0, 8, 0.5, 2.0, 0.2)(emg)
    assert td.shape == (len(emg), 32)
    mav = feature_extractor("mav", 200.0, 8, 0.5, 2.0, 0.2)(emg)
    wl = feature_extractor("wl", 200.0, 8, 0.5, 2.0, 0.2)(emg)
    np.testing.assert_allclose(td[:, :8], mav)
    np.testing.assert_allclose(td[:, 24:], wl)
    assert feature_names("td+rms") == ("mav", "zc", "ssc", "wl", "rms")


@pytest.mark.parametrize("spec", FEATURE_SETS)
def test_streaming_in_frames_equals_offline(spec):
    rng = np.random.default_rng(1)
    emg = rng.normal(0, 1e-4, (3000, 16))  # a 16-channel float stream in volts, 2 kHz
    whole = feature_extractor(spec, 2000.0, 16, 0.5, 2.0, 0.1)(emg)
    live = feature_extractor(spec, 2000.0, 16, 0.5, 2.0, 0.1)
    parts = np.vstack([live(emg[i : i + 20]) for i in range(0, len(emg), 20)])
    np.testing.assert_allclose(parts, whole, rtol=1e-6, atol=1e-12)
    assert np.all(np.isfinite(whole))


def test_bad_specs_say_what_is_known():
    with pytest.raises(ValueError, match="not one of envelope, mav"):
        feature_names("mav+foo")
    with pytest.raises(ValueError, match="do not combine"):
        feature_names("envelope+mav")


@pytest.mark.parametrize("spec", ["tdpsd", "td", "mav+wl", "envelope"])
def test_the_newest_window_of_a_frame_equals_the_whole_stream(spec):
    """What a live frame computes (its newest sample's features, TDPSD compiled) equals the
    features of the whole stream at that sample, from the first frames on."""
    x = np.random.default_rng(4).normal(size=(300, 8)) * 40
    whole = feature_extractor(spec, 200.0, 8, 0.5, 2.0, 0.2)(x)
    live = feature_extractor(spec, 200.0, 8, 0.5, 2.0, 0.2)
    newest = np.vstack([live.newest(x[i : i + 3]) for i in range(0, 300, 3)])
    np.testing.assert_allclose(newest, whole[2::3], rtol=1e-9, atol=1e-9)
