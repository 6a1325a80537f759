"""Write reference.npz: LibEMG's own time-domain features of two real recordings.

Run once with LibEMG's source at hand (not a dependency of the project):

    pip download libemg==2.0.3 --no-deps -d /tmp/libemg && tar xzf /tmp/libemg/*.tar.gz -C /tmp
    python tests/data/libemg_features/make_reference.py /tmp/libemg-2.0.3/libemg

LibEMG's feature module imports librosa and pywt for features not used here; they are stubbed.
Windows as LibEMG's ``get_windows``: 40 samples (200 ms at 200 Hz), every 5 samples.
"""

import importlib.util
import sys
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "libemg_myo"
FILES = ("R_0_C_0_EMG.csv", "R_3_C_1_EMG.csv")
FEATURES = ("MAV", "RMS", "WL", "ZC", "SSC", "VAR", "M0", "M2", "M4", "SPARSI", "IRF", "WLF")
WINDOW, INCREMENT = 40, 5


def main(libemg_dir: str) -> None:
    sys.modules["librosa"] = types.SimpleNamespace(lpc=None)
    sys.modules["pywt"] = types.SimpleNamespace(wavedec=None, upcoef=None)
    spec = importlib.util.spec_from_file_location("fe", Path(libemg_dir) / "feature_extractor.py")
    fe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fe)
    extractor = fe.FeatureExtractor()
    out = {}
    for name in FILES:
        data = np.loadtxt(DATA / name, delimiter=",")
        starts = np.arange(0, len(data) - WINDOW + 1, INCREMENT)
        windows = np.stack([data[s : s + WINDOW].T for s in starts])
        feats = extractor.extract_features(list(FEATURES), windows)
        key = name.removesuffix(".csv")
        out[f"{key}/window_end"] = starts + WINDOW - 1
        for f in FEATURES:
            out[f"{key}/{f}"] = np.asarray(feats[f], float)
    np.savez_compressed(HERE / "reference.npz", **out)


if __name__ == "__main__":
    main(sys.argv[1])
