"""Per-frame cost of the Method 1 decoder and the delay its filters add.

Run:  .venv/bin/python bench/decoder_frame_cost.py
Prints medians and p99 of (a) one decoder step with the packed models, (b) the same models'
predict calls through scikit-learn, over the same frames in one run, and (c) the time a step in
EMG amplitude takes to reach the envelope's half-way point for several filter windows.
"""

from __future__ import annotations

import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier
from sklearn.kernel_ridge import KernelRidge
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.decoder.filters import EnvelopeFilter
from services.decoder.learning import LearnerParams, emg_features, regression_mask
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.scenarios import training_protocol
from services.emg_source.session_file import record_synthetic


def pct(values: list[float]) -> str:
    v = np.asarray(values) * 1e3
    return f"median {np.median(v):.3f} ms, p99 {np.percentile(v, 99):.3f} ms"


def main() -> None:
    human = load_hand("human")
    rec = record_synthetic(human, training_protocol(), seed=1)
    hm = SubspaceMap.for_hand(human)
    model = fit_recording(HybridMethod(rotation_augment=False), rec, hm)
    params = LearnerParams.of(model.get_params())
    x = emg_features(rec.emg, rec.rate_hz, params)
    labelled = slice(100, None)
    rf = RandomForestClassifier(100, min_samples_leaf=5, random_state=0, n_jobs=1)
    rf.fit(x[labelled], rec.labels[labelled])
    mask = regression_mask(rec.labels, 0, rec.rate_hz, params)
    idx = np.flatnonzero(mask)[:: max(1, mask.sum() // params.krr_max_samples)]
    y = hm.to_subspace(rec.glove_at_emg())[:, 1:]
    krr = make_pipeline(StandardScaler(), KernelRidge(kernel="rbf", alpha=0.1, gamma=0.03))
    krr.fit(x[idx], y[idx])

    decoder = model.stepper()
    frames = rec.emg[: 2 * 1000].reshape(-1, 2, 8)
    packed, sk = [], []
    for f in frames:
        t = time.perf_counter()
        decoder.step(f, False)
        packed.append(time.perf_counter() - t)
    for row in x[100:1100]:
        t = time.perf_counter()
        rf.predict_proba(row[None])
        krr.predict(row[None])
        sk.append(time.perf_counter() - t)
    print(f"decoder step, packed models (filter+forest+KRR+median+state): {pct(packed)}")
    print(f"scikit-learn forest + KRR predict only (n_jobs=1):           {pct(sk)}")
    print(f"ratio of medians scikit-learn / packed step: {np.median(sk) / np.median(packed):.1f}")

    print("envelope delay to half of an amplitude step (200 Hz):")
    rng = np.random.default_rng(0)
    step = np.r_[rng.normal(0, 3, 400), rng.normal(0, 30, 400)][:, None]
    for window in (0.5, 0.3, 0.2, 0.1):
        env = EnvelopeFilter(200.0, 1, window_s=window, cutoff_hz=min(2.0 / window, 20.0))(step)
        half = (env[:400].mean() + env[600:].mean()) / 2
        delay = (np.argmax(env[400:, 0] >= half)) / 200.0
        print(f"  window {window:.1f} s: {delay * 1e3:.0f} ms (the 200 ms median adds ~100 ms)")


if __name__ == "__main__":
    main()
