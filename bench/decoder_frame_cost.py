"""Per-frame cost of every decoding method's streaming step, and of scikit-learn's predict.

Run:  .venv/bin/python bench/decoder_frame_cost.py [--frames 4000] [--minutes 2]
Trains each method on its synthetic training session (as `teleop demo` does), then times one
decoder step per frame (features, models, median, state machine: all a live frame costs
inside the decoder) over the session's own frames of 2 samples at 200 Hz, and prints the
median and p99 per method, with warm caches (back to back), paced as live (one frame every
10 ms, the process idle in between, as a decoder between Myo frames) and with cold caches (64 MB
written between frames). The paced rows have a floor: one empty compiled call and one small
numpy call timed the same way say what any call costs on this machine after 10 ms of other
work, before any arithmetic; Method 1 paced once more, busy-waiting the 10 ms instead of
asleep, says how much of that is the process idling (its core and caches given to others).
For Method 1 it also times the forest and kernel ridge it was packed from, called through
scikit-learn on the same features, and prints the ratio.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit
from threadpoolctl import threadpool_limits

from common.hand_model import load_hand
from common.method_registry import method_class
from common.subspace import SubspaceMap
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import emg_features, fit_kernel_ridge, regression_mask, training_rows
from services.decoder.methods.base import fit_recording
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.emg_source.simulated_operator.session_file import record_synthetic

EMG_METHODS = ("hybrid", "pca", "matrone", "pose_force")


def pct(seconds: list[float]) -> str:
    v = np.asarray(seconds) * 1e3
    return f"p50 {np.median(v):.3f} ms, p99 {np.percentile(v, 99):.3f} ms"


PACE_S = 0.01  # a Myo frame of 2 samples every 10 ms


@njit(cache=True)
def _empty(x: np.ndarray) -> None:
    """The floor of a compiled call: does nothing with x."""


def timed(step, frames, cold: bool = False, paced: str = "") -> list[float]:
    """Seconds per call; ``cold``: 64 MB written between calls, so that the models and the
    interpreter come from memory, not the caches; ``paced``: one call every ``PACE_S``, the
    process asleep in between (``"sleep"``) or busy-waiting (``"spin"``)."""
    junk = np.zeros(8_000_000) if cold else None
    out = []
    for f in frames:
        if junk is not None:
            junk += 1.0
        if paced == "sleep":
            time.sleep(PACE_S)
        elif paced == "spin":
            until = time.perf_counter() + PACE_S
            while time.perf_counter() < until:
                pass
        t = time.perf_counter()
        step(f)
        out.append(time.perf_counter() - t)
    return out


def sklearn_cost(rec, hm: SubspaceMap, model, frames: int) -> list[float]:
    """scikit-learn's forest and kernel ridge with the settings ``model`` chose, one sample
    at a time."""
    from sklearn.ensemble import RandomForestClassifier

    from services.decoder.learning import kernel_ridge

    params = LearnerParams.of(model.get_params())
    x = emg_features(rec.emg, rec.rate_hz, params)
    xs, labels = training_rows(x, rec.labels, params)
    rf = RandomForestClassifier(params.n_trees, min_samples_leaf=params.min_samples_leaf,
                                n_jobs=1, random_state=params.seed).fit(xs, labels)  # fmt: skip
    mask = regression_mask(rec.labels, 0, rec.rate_hz, params)
    y = hm.to_subspace(rec.glove_at_emg())[:, 1:]
    _, chosen = fit_kernel_ridge(x, y, mask, params, lambda _: None, rec.rate_hz)
    idx = np.flatnonzero(mask)[:: max(1, mask.sum() // params.krr_max_samples)]
    krr = kernel_ridge(chosen["krr_alpha"], chosen["krr_gamma"]).fit(x[idx], y[idx])
    rows = x[len(x) // 2 :][:frames]
    return timed(lambda r: (rf.predict_proba(r[None]), krr.predict(r[None])), rows)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--frames", type=int, default=4000, help="frames timed per method")
    ap.add_argument("--minutes", type=float, default=2.0, help="training session length")
    args = ap.parse_args()
    threadpool_limits(1)
    human = load_hand("human")
    hm = SubspaceMap.for_hand(human)
    results: dict[str, list[float]] = {}
    hybrid = hybrid_rec = None
    for name in EMG_METHODS:
        cls = method_class(name)
        rec = record_synthetic(human, SCENARIOS[cls.card.training_scenario][0](args.minutes))
        model = fit_recording(cls(), rec, hm)
        frames = rec.emg[: len(rec.emg) // 2 * 2].reshape(-1, 2, rec.emg.shape[1])
        frames = np.resize(frames, (args.frames, 2, rec.emg.shape[1]))
        step = model.stepper()
        results[name] = timed(lambda f, s=step: s.step(f, False), frames)
        results[f"{name} (paced)"] = timed(
            lambda f, s=step: s.step(f, False), frames[:500], paced="sleep"
        )
        results[f"{name} (cold)"] = timed(lambda f, s=step: s.step(f, False), frames[:1000], True)
        if name == "hybrid":
            hybrid, hybrid_rec = model, rec
            results["hybrid (paced, busy-waiting)"] = timed(
                lambda f, s=step: s.step(f, False), frames[:500], paced="spin"
            )
    glove = method_class("glove")().fit().stepper()
    angles = np.resize(hybrid_rec.glove_rad, (args.frames, hybrid_rec.glove_rad.shape[1]))
    results["glove"] = timed(lambda a: glove.step(a, False), angles)
    results["glove (paced)"] = timed(lambda a: glove.step(a, False), angles[:500], paced="sleep")
    results["glove (cold)"] = timed(lambda a: glove.step(a, False), angles[:1000], True)
    _empty(angles[0])
    results["floor: empty compiled call (paced)"] = timed(_empty, angles[:500], paced="sleep")
    results["floor: one np.add (paced)"] = timed(
        lambda a: np.add(a, 1.0), angles[:500], paced="sleep"
    )
    print("decoder step per frame (2 samples x 8 channels at 200 Hz; glove: one reading):")
    for name, values in results.items():
        print(f"  {name:<36} {pct(values)}")
    sk = sklearn_cost(hybrid_rec, hm, hybrid, args.frames)
    print(f"  scikit-learn forest + kernel ridge predict only, one sample: {pct(sk)}")
    print(f"  ratio of medians, scikit-learn predict / whole hybrid step: "
          f"{np.median(sk) / np.median(results['hybrid']):.0f}x")  # fmt: skip


if __name__ == "__main__":
    main()
