"""The delay the decoder's filters add, and what a shorter one costs in accuracy.

Run:  .venv/bin/python bench/decoder_lag.py [--operators 2] [--minutes 2]
For the paper setting (0.5 s envelope FIR at 2 Hz, 0.2 s median) and the low-lag one
(`teleop train --low-lag`, services/decoder/settings.py), prints
* the lag: a step in EMG amplitude (x10) through the envelope filter and the running median
  as a live frame of 2 samples at 200 Hz sees them, until the output is half-way (ms);
* on synthetic sessions (a training and a test session per operator): Method 1's nRMSE of
  (sigma, epsilon) against the glove, decoded frame by frame as live, and the lag of the
  decoded sigma behind the glove's (the shift of largest cross-correlation, ms);
* on the real Myo recordings in tests/data/libemg_myo (no glove: gestures only): the gesture
  accuracy of a classifier trained on repetitions 0-2 and tested on 3, frame by frame.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.decoder.filters import EnvelopeFilter, RunningMedian
from services.decoder.methods.base import fit_recording, nrmse
from services.decoder.methods.hybrid import HybridMethod
from services.decoder.settings import DECODER_SETTINGS
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.emg_source.simulated_operator.session_file import record_synthetic

REAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "libemg_myo"
RATE_HZ = 200.0


def step_lag_ms(settings: dict, rate_hz: float = RATE_HZ) -> float:
    """Half-rise time of envelope + median for an amplitude step, frames of 2 samples."""
    rng = np.random.default_rng(0)
    x = np.r_[rng.normal(0, 3, 800), rng.normal(0, 30, 800)][:, None]
    env = EnvelopeFilter(rate_hz, 1, settings["filter_window_s"], settings["filter_cutoff_hz"])
    median = RunningMedian(round(settings["median_window_s"] * rate_hz / 2))
    out = np.array([median(env(x[i : i + 2])[-1])[0] for i in range(0, len(x), 2)])
    before, after = out[200:400].mean(), out[-100:].mean()
    return float(np.argmax(out[400:] >= (before + after) / 2) * 2 / rate_hz * 1e3)


def xcorr_lag_ms(decoded: np.ndarray, truth: np.ndarray, rate_hz: float = RATE_HZ) -> float:
    """Shift (ms, 0..1 s) of ``decoded`` behind ``truth`` with the largest correlation."""
    a, b = decoded - decoded.mean(), truth - truth.mean()
    shifts = range(int(rate_hz))
    corr = [np.dot(a[s:], b[: len(b) - s]) for s in shifts]
    return float(np.argmax(corr) / rate_hz * 1e3)


def synthetic(settings: dict, operators: int, minutes: float) -> tuple[float, float]:
    human = load_hand("human")
    hm = SubspaceMap.for_hand(human)
    protocol = SCENARIOS["training"][0](minutes)
    errors, lags = [], []
    for o in range(operators):
        train = record_synthetic(human, protocol, operator=o, seed=10 + o)
        test = record_synthetic(human, protocol, operator=o, seed=50 + o)
        model = fit_recording(HybridMethod(**settings), train, hm)
        psi = model.predict(test.emg)
        truth = hm.to_subspace(test.glove_at_emg())
        errors.append(nrmse(psi[:, 1:], truth[:, 1:]).mean())
        lags.append(xcorr_lag_ms(psi[:, 1], truth[:, 1]))
    return float(np.mean(errors)), float(np.median(lags))


def real(settings: dict) -> float:
    """Gesture accuracy on the LibEMG Myo recordings: rest, open (spread), close."""
    classes = {2: 0, 1: 1, 0: 2}  # file class -> normal, spread, contraction

    def session(reps):
        parts = [(np.loadtxt(REAL / f"R_{r}_C_{c}_EMG.csv", delimiter=","), k)
                 for r in reps for c, k in classes.items()]  # fmt: skip
        emg = np.concatenate([p for p, _ in parts])
        labels = np.concatenate([np.full(len(p), k) for p, k in parts])
        return emg, labels

    x, y = session((0, 1, 2))
    names = ("normal", "spread", "contraction")
    model = HybridMethod(**settings, rotation_augment=False)
    model.fit(x, None, labels=y, label_names=names, rate_hz=RATE_HZ)
    xt, yt = session((3,))
    _, gesture = model.decode(xt)
    return float((gesture.astype(str) == np.asarray(names)[yt]).mean())


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--operators", type=int, default=2, help="synthetic operators")
    ap.add_argument("--minutes", type=float, default=2.0, help="length of each session")
    args = ap.parse_args()
    threadpool_limits(1)
    rows = {}
    for name, settings in DECODER_SETTINGS.items():
        err, lag = synthetic(settings, args.operators, args.minutes)
        rows[name] = (step_lag_ms(settings), err, lag, real(settings))
        print(f"{name:<8} {settings}\n  filter + median lag {rows[name][0]:.0f} ms; synthetic: "
              f"nRMSE {err:.4f}, sigma {lag:.0f} ms behind the glove; real Myo gesture "
              f"accuracy {rows[name][3]:.3f}", flush=True)  # fmt: skip
    paper, low = rows["paper"], rows["low-lag"]
    print(f"low-lag / paper: lag {low[0] / paper[0]:.2f}x, nRMSE {low[1] / paper[1]:.3f}x, "
          f"real gesture accuracy {low[3] / paper[3]:.3f}x")  # fmt: skip


if __name__ == "__main__":
    main()
