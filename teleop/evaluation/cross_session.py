"""The band put on again, offline: a Method 1 classifier trained on one session and scored on
later ones as the live decoder would meet them (``teleop evaluate --recalibrate K``).

Columns per later session: *as is*; *rotation-corrected* (the band's turn found from the first
K seconds and undone); *recalibrated* (the model updated with those K seconds, as `teleop train
--update` does: turn and gains undone, classifier grown again); *fresh* (a model of those K
seconds alone); *online* (as is, with the opt-in online gain adaptation running from the
session's start, `teleop run decoder --adapt`). The K seconds are each class's first
K / classes seconds of the session, as a guided recalibration prompts them, and are not scored.
Beside them: the same-session accuracy (leave one repetition of the training session out, or a
third of each class) and the staleness monitor's verdict on each scored stream (its mean top
probability over the model's held-out one).
Every model is the live one (learning.fit_classifier, recalibration.py, donning.py).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from common.recording import Recording
from services.decoder.donning import channel_profile, estimate_rotation, gain_change, to_model_frame
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    Progress,
    amplitude_floor,
    emg_features,
    fit_classifier,
    warm_up_samples,
)
from services.decoder.online_adaptation import LevelTracker, OnlineGain, session_level
from services.decoder.packed_models import PackedForest
from services.decoder.recalibration import (
    SessionAnchor,
    anchor_rows,
    held_out_confidence,
    updated_forest,
)
from services.decoder.staleness import DEFAULT_RATIO

Part = tuple[Recording, np.ndarray | None]  # a recording and the samples of it to use
COLUMNS = ("as_is", "rotation_corrected", "recalibrated", "fresh", "online")
FRAME = 2  # samples per live frame, for the online adaptation


@dataclass
class Stream:
    """The labelled samples of some parts: emg (n, C) as recorded, labels (n,) indices into
    the classes, ``segment`` (n,) which continuous stretch each sample is of, ``position``
    (n,) its sample index within it, ``rep`` (n,) its repetition (-1: unknown)."""

    emg: np.ndarray
    labels: np.ndarray
    segment: np.ndarray
    position: np.ndarray
    rep: np.ndarray
    rate_hz: float
    signal: str

    def subset(self, keep: np.ndarray) -> Stream:
        return Stream(self.emg[keep], self.labels[keep], self.segment[keep],
                      self.position[keep], self.rep[keep], self.rate_hz, self.signal)  # fmt: skip


def stream(parts: list[Part], classes: list[str]) -> Stream:
    """The samples of ``parts`` labelled with one of ``classes``, in recording order."""
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("emg", "labels", "seg", "pos", "rep")}
    segment = 0
    for rec, keep in parts:
        lut = np.array([classes.index(n) if n in classes else -1 for n in rec.label_names] + [-1])
        labels = lut[np.where(rec.labels >= 0, rec.labels, len(rec.label_names))]
        reps = np.asarray(rec.meta.get("repetitions", np.full(len(rec.emg), -1)))
        mask = np.ones(len(rec.emg), bool) if keep is None else np.asarray(keep, bool)
        for start, stop in rec.segments():
            chosen = mask[start:stop] & (labels[start:stop] >= 0)
            if not chosen.any():
                continue
            out["emg"].append(np.asarray(rec.emg[start:stop], float)[chosen])
            out["labels"].append(labels[start:stop][chosen])
            out["seg"].append(np.full(chosen.sum(), segment))
            out["pos"].append(np.flatnonzero(chosen))
            out["rep"].append(reps[start:stop][chosen])
            segment += 1
    if not out["emg"]:
        raise ValueError(f"no samples of the classes {', '.join(classes)}")
    rec = parts[0][0]
    return Stream(
        *(np.concatenate(out[k]) for k in ("emg", "labels", "seg", "pos", "rep")),
        rec.rate_hz,
        rec.signal,
    )  # type: ignore[call-arg]


def features(
    s: Stream,
    params: LearnerParams,
    floor: float,
    rotation: int = 0,
    log_gain: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Features of every continuous run of ``s`` (its band's ``rotation`` and electrodes'
    ``log_gain`` undone), the warm-up of each run left out: (m, F) and which samples of ``s``
    they are (m,)."""
    log_gain = np.zeros(s.emg.shape[1]) if log_gain is None else log_gain
    warm = warm_up_samples(s.rate_hz, params, None, s.signal)
    rows, which = [], []
    runs = np.flatnonzero(np.diff(s.segment, prepend=-1) | (np.diff(s.position, prepend=-2) != 1))
    for a, b in zip(runs, [*runs[1:], len(s.emg)], strict=True):
        if b - a <= warm:
            continue
        emg = to_model_frame(s.emg[a:b], rotation, log_gain)
        rows.append(emg_features(emg, s.rate_hz, params, params.features, s.signal, floor)[warm:])
        which.append(np.arange(a + warm, b))
    if not rows:
        raise ValueError(f"no continuous stretch is longer than the features' warm-up ({warm})")
    return np.vstack(rows), np.concatenate(which)


def adapted(s: Stream, level: np.ndarray) -> Stream:
    """``s`` as the opt-in online adaptation (online_adaptation.py) hands it to the models,
    frame by frame in time order from the session's start."""
    gain = OnlineGain(LevelTracker(level, s.rate_hz, s.signal))
    out = np.empty_like(s.emg)
    for i in range(0, len(s.emg), FRAME):
        out[i : i + FRAME] = gain.apply(s.emg[i : i + FRAME])
    return replace(s, emg=out)


def first_seconds(s: Stream, seconds: float, classes: int) -> np.ndarray:
    """Which samples of ``s`` are each class's first ``seconds / classes`` s (bool (n,))."""
    budget = round(seconds / classes * s.rate_hz)
    out = np.zeros(len(s.emg), bool)
    for k in range(classes):
        idx = np.flatnonzero(s.labels == k)
        out[idx[:budget]] = True
    return out


class Model:
    """A Method 1 classifier of a stream as the decoder keeps it: forest and anchor."""

    def __init__(self, s: Stream, params: LearnerParams, classes: int, progress: Progress):
        self.params, self.floor = params, amplitude_floor(s.emg, s.rate_hz, params, s.signal)
        x, which = features(s, params, self.floor)
        y = s.labels[which]
        channels = s.emg.shape[1]
        self.forest = fit_classifier(x, y, params, channels, progress)
        keep_x, keep_y = anchor_rows(x, y)
        self.anchor = SessionAnchor(
            keep_x,
            keep_y,
            channel_profile(s.emg, s.labels, classes, s.signal),
            held_out_confidence(x, y, params, channels, s.rate_hz),
        )

    def accuracy(
        self,
        forest: PackedForest,
        s: Stream,
        scored: np.ndarray,
        rotation: int,
        log_gain: np.ndarray | None = None,
    ):
        """Accuracy on the ``scored`` samples of ``s`` and their mean top probability."""
        x, which = features(s, self.params, self.floor, rotation, log_gain)
        keep = scored[which]
        proba = forest.predict_proba(x[keep])
        hit = forest.classes[np.argmax(proba, axis=1)] == s.labels[which][keep]
        return float(hit.mean()), float(proba.max(axis=1).mean())


def later_session(
    model: Model, s: Stream, seconds: float, classes: int, known_turn: int | None
) -> dict:
    """The four columns on a later session ``s``, the rotation found and the staleness
    verdict of the unadapted model on the scored samples."""
    recal = first_seconds(s, seconds, classes)
    scored = ~recal
    rotation = estimate_rotation(model.anchor.profile, channel_profile(
        s.emg[recal], s.labels[recal], classes, s.signal))  # fmt: skip
    k = rotation.electrodes
    as_is, confidence = model.accuracy(model.forest, s, scored, 0)
    turned = model.accuracy(model.forest, s, scored, k)[0] if k else as_is
    back = to_model_frame(s.emg[recal], k, np.zeros(s.emg.shape[1]))
    log_gain = gain_change(
        model.anchor.profile, channel_profile(back, s.labels[recal], classes, s.signal)
    )
    x, which = features(s.subset(recal), model.params, model.floor, k, log_gain)
    y = s.labels[recal][which]
    channels = s.emg.shape[1]
    updated, _ = updated_forest(model.anchor, x, y, model.params, channels)
    xf, wf = features(s.subset(recal), model.params, model.floor)
    fresh = fit_classifier(xf, s.labels[recal][wf], model.params, channels)
    row = {
        "as_is": as_is,
        "rotation_corrected": turned,
        "recalibrated": model.accuracy(updated, s, scored, k, log_gain)[0],
        "fresh": model.accuracy(fresh, s, scored, 0)[0],
        "online": model.accuracy(
            model.forest, adapted(s, session_level(model.anchor.profile)), scored, 0
        )[0],
        "rotation_electrodes": k,
        "rotation_clarity": rotation.clarity,
        "confidence": confidence,
        "confidence_ratio": confidence / model.anchor.confidence,
        "stale": confidence < DEFAULT_RATIO * model.anchor.confidence,
        "recalibration_s": float(recal.sum() / s.rate_hz),
    }
    if known_turn is not None:
        row["rotation_known"] = known_turn
    return row


def same_session(
    s: Stream, params: LearnerParams, classes: int, progress: Progress
) -> tuple[float, list[float]]:
    """Accuracy of the training session on its own held-out repetitions (or, with fewer than
    two, on each third of every class's samples), and each held-out one's confidence over its
    fold model's reference (the staleness monitor fires under ``DEFAULT_RATIO``)."""
    reps = sorted(set(s.rep.tolist()) - {-1})
    if len(reps) >= 2:
        folds = [s.rep == r for r in reps]
    else:  # each class's samples in three stretches, one of each held out in turn
        third = np.zeros(len(s.emg), int)
        for k in range(classes):
            idx = np.flatnonzero(s.labels == k)
            third[idx] = np.arange(len(idx)) * 3 // max(1, len(idx))
        folds = [third == k for k in range(3)]
    hits, ratios = [], []
    for k, test in enumerate(folds):
        train = s.subset(~test)
        if len(np.unique(train.labels)) < 2:
            continue
        progress(f"same-session fold {k + 1}/{len(folds)}")
        fold = Model(train, params, classes, lambda _: None)
        acc, confidence = fold.accuracy(fold.forest, s.subset(test), np.ones(test.sum(), bool), 0)
        hits.append(acc)
        ratios.append(confidence / fold.anchor.confidence)
    return float(np.mean(hits)) if hits else float("nan"), ratios


def evaluate_sessions(
    train: list[Part],
    tests: list[Part],
    params: LearnerParams,
    seconds: float,
    progress: Progress = lambda _: None,
    known_turn: int | None = None,
) -> dict:
    """The cross-session table of one subject: trained on ``train``, each of ``tests``
    (their channels turned by ``known_turn`` electrodes first when given) scored in the
    four columns with ``seconds`` of it for recalibration; the same-session accuracy and
    the staleness verdicts."""
    recs = [rec for rec, _ in train]
    classes = sorted({n for rec in recs for n in rec.label_names})
    s_train = stream(train, classes)
    present = sorted(set(s_train.labels.tolist()))
    classes = [classes[k] for k in present]
    s_train = stream(train, classes)
    progress(f"cross-session: {len(classes)} classes ({', '.join(classes)})")
    model = Model(s_train, params, len(classes), progress)
    same, same_ratios = same_session(s_train, params, len(classes), progress)
    rows = []
    for k, part in enumerate(tests):
        progress(f"cross-session: later session {k + 1}/{len(tests)}")
        s = stream([part], classes)
        if known_turn:
            s.emg = np.roll(s.emg, known_turn, axis=1)
        rows.append(later_session(model, s, seconds, len(classes), known_turn))
    return {
        "classes": classes,
        "recalibration_s": seconds,
        "same_session": same,
        "same_session_confidence_ratio": same_ratios,
        "same_session_stale": [r < DEFAULT_RATIO for r in same_ratios],
        "reference_confidence": model.anchor.confidence,
        "sessions": rows,
        **{c: float(np.mean([r[c] for r in rows])) for c in COLUMNS},
    }


def pool_sessions(tables: dict[str, dict]) -> dict:
    """Mean, sd and median over subjects of each column (each subject's mean over its later
    sessions), the rotation and staleness counts."""
    out: dict = {}
    for c in (*COLUMNS, "same_session"):
        values = np.array([t[c] for t in tables.values()])
        out[c] = {
            "mean": float(values.mean()),
            "sd": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
            "median": float(np.median(values)),
        }
    sessions = [r for t in tables.values() for r in t["sessions"]]
    known = [r for r in sessions if "rotation_known" in r]
    out["sessions"] = len(sessions)
    out["stale_sessions"] = sum(r["stale"] for r in sessions)
    out["same_session_segments"] = sum(len(t["same_session_stale"]) for t in tables.values())
    out["same_session_stale"] = sum(sum(t["same_session_stale"]) for t in tables.values())
    if known:
        out["rotation_found"] = sum(r["rotation_electrodes"] == r["rotation_known"] for r in known)
        out["rotation_known"] = len(known)
    return out


def render_sessions(table: dict, name: str = "") -> str:
    """The cross-session table as text."""
    head = (
        f"Cross-session{f' ({name})' if name else ''}: accuracy on later sessions, "
        f"{table['recalibration_s']:g} s of each for recalibration (not scored), "
        f"{len(table['classes'])} classes"
    )
    lines = [
        head,
        "  session                    as is  rotation-corr.  recalibrated  fresh  online  turn  "
        "stale",
    ]
    for k, r in enumerate(table["sessions"]):
        known = f" (known {r['rotation_known']:+d})" if "rotation_known" in r else ""
        lines.append(
            f"  {Path(str(table.get('tests', range(99))[k])).name:<26.26} {r['as_is']:6.1%} "
            f"{r['rotation_corrected']:14.1%} {r['recalibrated']:13.1%} {r['fresh']:6.1%} "
            f"{r['online']:7.1%} {r['rotation_electrodes']:+5d}{known}  "
            f"{'yes' if r['stale'] else 'no'}"
        )
    lines.append(
        f"  {'mean':<26} {table['as_is']:6.1%} {table['rotation_corrected']:14.1%} "
        f"{table['recalibrated']:13.1%} {table['fresh']:6.1%} {table['online']:7.1%}"
    )
    stale = sum(table["same_session_stale"])
    lines.append(
        f"  same session: {table['same_session']:.1%} (held-out repetitions; staleness fired on "
        f"{stale} of {len(table['same_session_stale'])})"
    )
    return "\n".join(lines)


def render_pooled(pooled: dict) -> str:
    """The per-column mean +- sd and median over subjects, and the counts."""
    lines = ["Cross-session over subjects: mean +- sd [median]"]
    for c in (*COLUMNS, "same_session"):
        v = pooled[c]
        lines.append(f"  {c.replace('_', ' '):<20} {v['mean']:6.1%} +- {v['sd']:5.1%} "
                     f"[{v['median']:.1%}]")  # fmt: skip
    lines.append(
        f"  staleness fired on {pooled['stale_sessions']} of {pooled['sessions']} later "
        f"sessions and {pooled['same_session_stale']} of {pooled['same_session_segments']} "
        "held-out same-session repetitions"
    )
    if "rotation_known" in pooled:
        lines.append(
            f"  rotation found on {pooled['rotation_found']} of {pooled['rotation_known']} "
            "sessions turned by a known amount"
        )
    return "\n".join(lines)
