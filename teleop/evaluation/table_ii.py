"""The paper's offline evaluation (Table II) on the user's own data. Pure: arrays in, table out.

Regressors (nRMSE = RMSE / (max - min) of the target, on normal-motion samples): kernel ridge
(KRR, cross-validated as in Method 1), NMF + linear regression (muscle synergies) and a latent
space model (PCA on the EMG, then linear regression), for Method 1's targets (sigma, epsilon)
and Method 2's (the first two PCA bases of the glove). Classifiers (accuracy, confusion
matrix): SVM (RBF) and random forest, for Method 1's classes (normal, spread, contraction) and
Method 4's (power, precision, pinch) when the data has them, trained like Method 1's classifier
(with every rotation of the armband unless ``rotation_augment`` is off). Scores are averaged
over the test sets. Baselines: the mean predictor, the majority class and a plain
mean-absolute-value feature on 200 ms windows with scikit-learn's default random forest, scored
on the same samples as the project's classifiers.

The classifiers learn from ``params.features``, the regressors from
``params.regression_features`` (learning.py). Features are computed causally over each
continuous stretch of a recording (a file of a CSV folder, a whole NinaPro file) as a live
decoder would see it, and then the selected samples (the training or test repetitions) are
taken; each stretch's warm-up is left out of training and scoring alike. The context
features' log floor is fitted on the training samples only.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from sklearn.decomposition import NMF, PCA
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import LinearRegression
from sklearn.metrics import confusion_matrix
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, MinMaxScaler, StandardScaler
from sklearn.svm import SVC

from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.learner_params import LearnerParams
from services.decoder.learning import (
    amplitude_floor,
    block_scale,
    cv_blocks,
    emg_features,
    grow_forest,
    krr_estimator,
    random_forest,
    regression_mask,
    resolved_spec,
    search_kernel_ridges,
    training_rows,
    warm_up_samples,
)
from services.decoder.methods.base import nrmse
from services.decoder.progress import Progress, Steps

METHOD1_CLASSES = ("normal", "spread", "contraction")
METHOD4_CLASSES = ("power", "precision", "pinch")
SVM_MAX_SAMPLES = 9_000  # rows the SVM learns from (its fit grows with their square)
TRACE_S = 60.0  # of the first test set, kept for the plots of KRR's predictions
LINEAR_MAX_SAMPLES = 20_000  # rows NMF + LR and LS learn from, evenly spaced (as good as all)
BASELINE = "MAV 200 ms + RF"
BASELINE_PARAMS = LearnerParams(features="mav", feature_window_s=0.2)
PAPER_CUTOFF_RATIO = 200.0 / 5000.0  # the paper's 200 Hz cut-off at its stated 5 kHz


def paper_filter(params: LearnerParams, rate_hz: float) -> LearnerParams:
    """The paper's filter as stated (0.5 s window, 200 Hz cut-off at 5 kHz sampling) on a
    stream of ``rate_hz``: the same normalised cut-off, 8 Hz on a 200 Hz Myo."""
    return replace(
        params,
        features="envelope",
        filter_window_s=0.5,
        filter_cutoff_hz=PAPER_CUTOFF_RATIO * rate_hz,
    )


@dataclass
class Prepared:
    x: np.ndarray  # the classifiers' features of the scored samples (n, F)
    xr: np.ndarray  # the regressors' features of the same samples (n, G)
    xb: np.ndarray  # the baseline's MAV features of the same samples (n, C)
    labels: np.ndarray  # label names per sample ("?" unlabelled)
    psi: np.ndarray | None  # (n, 3) or None without glove
    glove: np.ndarray | None
    regression: np.ndarray  # mask of normal-motion samples
    rate_hz: float = 200.0


def training_floor(
    parts: list[tuple[Recording, np.ndarray | None]], params: LearnerParams
) -> float:
    """The context features' log floor of the training samples of (recording, keep) parts."""
    emg = np.concatenate([rec.emg if keep is None else rec.emg[keep] for rec, keep in parts])
    return amplitude_floor(emg, parts[0][0].rate_hz, params, parts[0][0].signal)


def prepare(
    rec: Recording,
    human: SubspaceMap | None,
    params: LearnerParams,
    keep: np.ndarray | None = None,
    floor: float = 1.0,
) -> Prepared:
    """Features, labels and targets of the ``keep`` samples (default all): features over
    each continuous stretch of the recording, its warm-up left out; ``floor`` the context
    features' log floor (:func:`training_floor`)."""
    names = np.array(list(rec.label_names) + ["?"])
    all_labels = names[np.where(rec.labels >= 0, rec.labels, len(rec.label_names))]
    normal = rec.label_names.index("normal") if "normal" in rec.label_names else -1
    kind = rec.signal
    warm = max(
        warm_up_samples(rec.rate_hz, params, None, kind),
        warm_up_samples(rec.rate_hz, params, params.regression_features, kind),
        warm_up_samples(rec.rate_hz, BASELINE_PARAMS),
    )
    keep = np.ones(len(rec.emg), bool) if keep is None else np.asarray(keep, bool)
    glove_all = rec.glove_at_emg() if rec.has_glove and human is not None else None
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("x", "xr", "xb", "idx", "reg")}
    for start, stop in rec.segments():
        chosen = keep[start:stop].copy()
        chosen[:warm] = False
        if not chosen.any():
            continue
        emg = rec.emg[start:stop]

        def features(spec: str, p: LearnerParams = params, e: np.ndarray = emg) -> np.ndarray:
            return emg_features(e, rec.rate_hz, p, spec, kind, floor)

        x = features(params.features)
        same = resolved_spec(params.regression_features, kind) == resolved_spec(
            params.features, kind
        )
        parts["x"].append(x[chosen])
        parts["xr"].append((x if same else features(params.regression_features))[chosen])
        parts["xb"].append(features(BASELINE_PARAMS.features, BASELINE_PARAMS)[chosen])
        parts["idx"].append(np.flatnonzero(chosen) + start)
        if normal >= 0:
            reg = regression_mask(rec.labels[start:stop], normal, rec.rate_hz, params, kind)
        else:
            reg = all_labels[start:stop] != "?"
        parts["reg"].append(reg[chosen])
    if not parts["x"]:
        raise ValueError(
            f"no stretch of the recording is longer than the features' warm-up ({warm} samples)"
        )
    idx = np.concatenate(parts["idx"])
    glove = None if glove_all is None else glove_all[idx]
    return Prepared(
        np.concatenate(parts["x"]),
        np.concatenate(parts["xr"]),
        np.concatenate(parts["xb"]),
        all_labels[idx],
        None if glove is None else human.to_subspace(glove),
        glove,
        np.concatenate(parts["reg"]),
        rec.rate_hz,
    )


def _thin(n: int, most: int) -> np.ndarray:
    return np.linspace(0, n - 1, min(n, most)).astype(int)


Fitted = dict[str, tuple[object, slice]]  # target set -> (model, its columns of the output)


def regressors(
    params: LearnerParams, progress: Progress, positions: np.ndarray, rate_hz: float
) -> dict[str, Callable[[np.ndarray, dict[str, np.ndarray]], Fitted]]:
    """The regressors of Table II, each fitting every target set (name -> y (n, m)) on x;
    ``positions`` (n,): each training sample's place in the training data (for the KRR
    search's folds of whole stretches, learning.cv_blocks). Kernel ridge searches alpha and
    gamma per target set (all sets scored from the same solves) and fits the sets that chose
    the same pair as one model (one solve and one kernel per test set instead of two)."""

    def krr(x, ys):
        idx = _thin(len(x), params.krr_max_samples)
        cv = idx[_thin(len(idx), params.krr_cv_samples)]
        blocks = cv_blocks(positions[cv], rate_hz, params)
        choices = search_kernel_ridges(
            x[cv], {t: y[cv] for t, y in ys.items()}, params, progress, blocks
        )
        for tname, choice in choices.items():
            if choice.edge_warning:
                progress(f"warning: KRR {tname}: {choice.edge_warning}")
        out: Fitted = {}
        for pair in dict.fromkeys((c.alpha, c.gamma) for c in choices.values()):
            names = [t for t, c in choices.items() if (c.alpha, c.gamma) == pair]
            y = np.hstack([ys[t] for t in names])
            rows = idx if params.krr_solver == "subsample" else slice(None)  # else all samples
            model = krr_estimator(*pair, params, len(x)).fit(x[rows], y[rows])
            model.choices_ = choices
            start = 0
            for t in names:
                out[t] = (model, slice(start, start + ys[t].shape[1]))
                start += ys[t].shape[1]
        return out

    def each(fit):
        return lambda x, ys: {t: (fit(x, y), slice(None)) for t, y in ys.items()}

    def nmf(x, y):
        x, y = x[_thin(len(x), LINEAR_MAX_SAMPLES)], y[_thin(len(x), LINEAR_MAX_SAMPLES)]
        k = max(2, min(4, x.shape[1]))
        return make_pipeline(
            MinMaxScaler(clip=True),  # NMF needs non-negative inputs (log features are not)
            NMF(k, init="nndsvda", max_iter=500, random_state=params.seed),
            LinearRegression(),
        ).fit(x, y)

    def latent(x, y):
        x, y = x[_thin(len(x), LINEAR_MAX_SAMPLES)], y[_thin(len(x), LINEAR_MAX_SAMPLES)]
        return make_pipeline(
            StandardScaler(), PCA(0.95, svd_solver="full"), LinearRegression()
        ).fit(x, y)

    return {"KRR": krr, "NMF+LR": each(nmf), "LS": each(latent)}


def scaled(x: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Features divided by their block scale (learning.block_scale)."""
    return x / scale


def scaled_forest(forest: RandomForestClassifier, x, y, progress: Progress, channels: int):
    """``forest`` grown on x / its block scale, as a pipeline that scales its inputs alike."""
    scale = block_scale(x, channels)
    grow_forest(forest, x / scale, y, progress)
    return make_pipeline(FunctionTransformer(scaled, kw_args={"scale": scale}), forest)


def classifiers(params: LearnerParams, channels: int, progress: Progress) -> dict[str, Callable]:
    """Trained as Method 1 trains its classifier: with every rotation of the armband when
    ``params.rotation_augment`` (the default), so a new donning does not defeat them."""

    def svm(x, y):
        xs, ys = training_rows(
            x, y, replace(params, classifier_max_samples=SVM_MAX_SAMPLES), channels
        )
        return make_pipeline(StandardScaler(), SVC(kernel="rbf", C=10.0, gamma="scale")).fit(xs, ys)

    def rf(x, y):
        xs, ys = training_rows(x, y, params, channels)
        return scaled_forest(random_forest(params), xs, ys, progress, channels)

    return {"SVM": svm, "RF": rf}


def baseline_forest(x: np.ndarray, y: np.ndarray, seed: int, channels: int):
    """The plain baseline: scikit-learn's default random forest on MAV windows, no rotations
    (the features only rescaled: trees cannot split volts finer than 1e-7)."""
    forest = RandomForestClassifier(n_jobs=-1, random_state=seed)
    return scaled_forest(forest, x, y, lambda _: None, channels)


def planned_fits(train: list[Prepared], tests: list[Prepared], baseline: bool = True) -> int:
    """How many model fits :func:`evaluate` will make (for its progress line)."""
    fits = 0
    if all(p.psi is not None for p in train + tests):
        fits += 2 * 3
    labels = set(np.concatenate([p.labels for p in train]).tolist())
    for classes in (METHOD1_CLASSES, METHOD4_CLASSES):
        if len(labels & set(classes)) >= 2:
            fits += 3 if baseline else 2
    return max(fits, 1)


def evaluate(
    train: list[Prepared],
    tests: list[Prepared],
    params: LearnerParams,
    progress: Progress = lambda _: None,
    steps: Steps | None = None,
    baseline: bool = True,
) -> dict:
    """Table II of one subject as a dict: regression and classification rows, baselines
    (the MAV forest when ``baseline``), confusion matrices, fit times, notices. ``steps``
    counts the fits (one per model)."""
    table: dict = {
        "regression": {},
        "classification": {},
        "confusion": {},
        "fit_time_s": {},
        "notices": [],
    }
    steps = steps or Steps("evaluation", planned_fits(train, tests), progress)
    x_train = np.concatenate([p.x for p in train])
    xr_train = np.concatenate([p.xr for p in train])
    channels = train[0].xb.shape[1]
    # --- regression
    if all(p.psi is not None for p in train + tests):
        mask = np.concatenate([p.regression for p in train])
        psi_train = np.concatenate([p.psi for p in train])[mask]
        glove_train = np.concatenate([p.glove for p in train])[mask]
        bases = PCA(2).fit(glove_train)
        targets = {
            "method1": (psi_train[:, 1:], lambda p: p.psi[:, 1:], ("sigma", "epsilon")),
            "method2": (
                bases.transform(glove_train),
                lambda p: bases.transform(p.glove),
                ("basis1", "basis2"),
            ),
        }
        fits = regressors(params, progress, np.flatnonzero(mask), train[0].rate_hz)
        rows: dict[str, dict] = {tname: {} for tname in targets}
        for rname, fit in fits.items():
            progress(f"fitting {rname} for {', '.join(targets)} targets on {mask.sum()} samples")
            t = time.perf_counter()
            models = fit(xr_train[mask], {tname: v[0] for tname, v in targets.items()})
            predictions: dict[int, list[np.ndarray]] = {}
            for tname, (_, y_of, cols) in targets.items():
                model, columns = models[tname]
                if id(model) not in predictions:
                    predictions[id(model)] = [model.predict(p.xr[p.regression]) for p in tests]
                predicted = [q[:, columns] for q in predictions[id(model)]]
                steps.tick()
                if rname == "KRR":
                    choice = model.choices_[tname]
                    table.setdefault("krr", {})[tname] = {
                        "alpha": choice.alpha,
                        "gamma": choice.gamma,
                    }
                    if choice.edge_warning:
                        table["notices"].append(f"KRR {tname}: {choice.edge_warning}")
                    n = min(TRACE_S * tests[0].rate_hz, len(predicted[0]))
                    table.setdefault("traces", {})[tname] = {
                        "columns": list(cols),
                        "rate_hz": tests[0].rate_hz,
                        "predicted": predicted[0][: int(n)].round(5).tolist(),
                        "true": y_of(tests[0])[tests[0].regression][: int(n)].round(5).tolist(),
                    }
                scores = [
                    nrmse(q, y_of(p)[p.regression]) for q, p in zip(predicted, tests, strict=True)
                ]
                rows[tname][rname] = dict(
                    zip(cols, np.mean(scores, axis=0).round(4).tolist(), strict=True)
                )
            table["fit_time_s"][rname] = round(time.perf_counter() - t, 2)
        for tname, (y_train, y_of, cols) in targets.items():
            base = [
                nrmse(
                    np.full_like(y_of(p)[p.regression], y_train.mean(axis=0)), y_of(p)[p.regression]
                )
                for p in tests
            ]
            rows[tname]["mean predictor"] = dict(
                zip(cols, np.mean(base, axis=0).round(4).tolist(), strict=True)
            )
            table["regression"][tname] = rows[tname]
    else:
        table["notices"].append("the data has no glove: the regression rows are skipped")
    # --- classification
    y_train = np.concatenate([p.labels for p in train])
    xb_train = np.concatenate([p.xb for p in train])
    for cname, classes in (("method1", METHOD1_CLASSES), ("method4", METHOD4_CLASSES)):
        present = [c for c in classes if (y_train == c).any()]
        if not present:
            continue
        if len(present) < 2:
            table["notices"].append(
                f"{cname} classifiers need at least two of {', '.join(classes)}; the training "
                f"data has only {present[0]}: skipped"
            )
            continue
        keep = np.isin(y_train, present)
        # each test set that has these classes, with its samples of them
        scored = [(p, np.isin(p.labels, present)) for p in tests]
        scored = [(p, s) for p, s in scored if s.any()]
        if not scored:
            table["notices"].append(f"no test set has {cname} classes: skipped")
            continue
        rows, confusion = {}, {}
        fits = {n: (f, "x") for n, f in classifiers(params, channels, progress).items()}
        if baseline:
            fits[BASELINE] = (lambda x, y: baseline_forest(x, y, params.seed, channels), "xb")
        for name, (fit, features) in fits.items():
            progress(f"fitting {name} for {cname} classes on {keep.sum()} samples")
            t = time.perf_counter()
            train_x = xb_train if features == "xb" else x_train
            model = fit(train_x[keep], y_train[keep])
            table["fit_time_s"][f"{name} {cname}"] = round(time.perf_counter() - t, 2)
            steps.tick()
            preds = [model.predict(getattr(p, features)[s]) for p, s in scored]
            accs = [
                float((pr == p.labels[s]).mean()) for pr, (p, s) in zip(preds, scored, strict=True)
            ]
            rows[name] = round(float(np.mean(accs)), 4)
            truth = np.concatenate([p.labels[s] for p, s in scored])
            confusion[name] = confusion_matrix(
                truth, np.concatenate(preds), labels=present
            ).tolist()
        values, counts = np.unique(y_train[keep], return_counts=True)
        majority = values[np.argmax(counts)]
        rows["majority class"] = round(
            float(np.mean([(p.labels[s] == majority).mean() for p, s in scored])), 4
        )
        table["classification"][cname] = rows
        table["confusion"][cname] = {"classes": present, "matrices": confusion}
    if not table["classification"] and not any("classifiers need" in n for n in table["notices"]):
        found = sorted(set(y_train) - {"?"})
        table["notices"].append(
            f"no classes of Method 1 ({', '.join(METHOD1_CLASSES)}) or Method 4 "
            f"({', '.join(METHOD4_CLASSES)}) in the training data (its labels: "
            f"{', '.join(found) or 'none'}; name them with --classes): classifiers skipped"
        )
    return table


def _values(table: dict) -> dict[tuple[str, ...], float]:
    out = {}
    for tname, rows in table["regression"].items():
        for r, cols in rows.items():
            for c, v in cols.items():
                out[("regression", tname, r, c)] = v
    for cname, rows in table["classification"].items():
        for r, v in rows.items():
            out[("classification", cname, r)] = v
    return out


def ratios(table: dict) -> dict:
    """Each regressor's nRMSE over the mean predictor's, per target set, row and column: the
    normalisation-free score (1.0: no better than predicting the training mean)."""
    out: dict = {}
    for tname, rows in table["regression"].items():
        base = rows.get("mean predictor")
        if base is None:
            continue
        out[tname] = {
            r: {c: round(v / base[c], 4) if base[c] > 0 else float("nan") for c, v in cols.items()}
            for r, cols in rows.items()
            if r != "mean predictor"
        }
    return out


def ratio_spread(subjects: dict[str, dict]) -> dict:
    """Median, minimum and maximum over subjects of every ratio (:func:`ratios`) they share,
    and the subject of the maximum."""
    per = {name: ratios(t) for name, t in subjects.items()}
    first = next(iter(per.values()))
    out: dict = {}
    for tname, rows in first.items():
        for r, cols in rows.items():
            for c in cols:
                got = {
                    n: p[tname][r][c] for n, p in per.items() if c in p.get(tname, {}).get(r, {})
                }
                if len(got) < len(per):
                    continue
                values = np.array(list(got.values()))
                out.setdefault(tname, {}).setdefault(r, {})[c] = {
                    "median": round(float(np.median(values)), 4),
                    "min": round(float(values.min()), 4),
                    "max": round(float(values.max()), 4),
                    "worst": max(got, key=got.get),
                }
    return out


def pool(subjects: dict[str, dict]) -> dict:
    """Mean and standard deviation across subjects of every score the subjects share, the
    confusion matrices summed, and the median and range of the regressors' ratios to the mean
    predictor (``ratio_spread``); the shape of one subject's table plus ``sd``."""
    tables = list(subjects.values())
    shared = set.intersection(*(set(_values(t)) for t in tables))
    pooled: dict = {"regression": {}, "classification": {}, "sd": {}, "confusion": {}}
    pooled["ratio_spread"] = ratio_spread(subjects)
    for key in (k for k in _values(tables[0]) if k in shared):
        values = np.array([_values(t)[key] for t in tables])
        mean, sd = round(float(values.mean()), 4), round(float(values.std(ddof=1)), 4)
        node, sd_node = pooled[key[0]], pooled["sd"].setdefault(key[0], {})
        for part in key[1:-1]:
            node, sd_node = node.setdefault(part, {}), sd_node.setdefault(part, {})
        node[key[-1]], sd_node[key[-1]] = mean, sd
    for cname in set.intersection(*(set(t["confusion"]) for t in tables)):
        classes = tables[0]["confusion"][cname]["classes"]
        if all(t["confusion"][cname]["classes"] == classes for t in tables):
            names = tables[0]["confusion"][cname]["matrices"]
            pooled["confusion"][cname] = {
                "classes": classes,
                "matrices": {
                    n: np.sum([t["confusion"][cname]["matrices"][n] for t in tables], 0).tolist()
                    for n in names
                },
            }
    return pooled


def render(table: dict) -> str:
    """The table as text: a subject's, or the pooled mean +- sd of several."""
    sd = table.get("sd", {})
    lines = [
        "Table II: nRMSE of the regressors (and its ratio to the mean predictor's), accuracy "
        "of the classifiers (averaged over the test sets"
        + (f"; mean +- sd over {table['n_subjects']} subjects)" if sd else ")")
    ]

    def cell(v: float, s: float | None, ratio: float | None = None) -> str:
        text = f"{100 * v:6.1f}%" + (f" +- {100 * s:4.1f}" if s is not None else "")
        return text + (f" {ratio:5.2f}x" if ratio is not None else "")

    ratio = ratios(table)
    width = 23 if sd else 16
    name_width = max([15] + [len(r) for rows in table["classification"].values() for r in rows])
    name_width = max([name_width] + [len(r) for rows in table["regression"].values() for r in rows])
    for tname, rows in table["regression"].items():
        cols = list(next(iter(rows.values())))
        lines.append(f"  {tname:<{name_width + 2}}" + "".join(f"{c:>{width + 1}}" for c in cols))
        for r, v in rows.items():
            s = sd.get("regression", {}).get(tname, {}).get(r, {})
            x = ratio.get(tname, {}).get(r, {})
            lines.append(
                f"    {r:<{name_width}}"
                + "".join(f" {cell(v[c], s.get(c), x.get(c)):<{width}}" for c in cols)
            )
        spread = table.get("ratio_spread", {}).get(tname)
        if spread:
            lines.append(f"    ratio to the mean predictor over {table['n_subjects']} subjects: "
                         "median [min - max, worst subject]")  # fmt: skip
            for r, by_col in spread.items():
                lines.append(
                    f"      {r:<{name_width - 2}}"
                    + "".join(
                        f"  {c} {q['median']:.2f}x [{q['min']:.2f} - {q['max']:.2f}, {q['worst']}]"
                        for c, q in by_col.items()
                    )
                )
    for cname, rows in table["classification"].items():
        lines.append(f"  {cname} classifiers")
        for r, v in rows.items():
            s = sd.get("classification", {}).get(cname, {}).get(r)
            lines.append(f"    {r:<{name_width}} {cell(v, s)}")
        conf = table.get("confusion", {}).get(cname)
        if conf:
            lines += render_confusion(conf, "RF")
    if table.get("fit_time_s"):
        lines.append(
            "  fit time: " + ", ".join(f"{k} {v:.2f} s" for k, v in table["fit_time_s"].items())
        )
    lines += [f"  note: {n}" for n in dict.fromkeys(table.get("notices", []))]
    return "\n".join(line.rstrip() for line in lines)


def render_confusion(conf: dict, name: str) -> list[str]:
    """A classifier's confusion matrix as text rows (true class per row, share predicted)."""
    classes, m = conf["classes"], np.asarray(conf["matrices"][name], float)
    share = m / np.maximum(m.sum(axis=1, keepdims=True), 1)
    out = [f"      {name} confusion (row: true, column: predicted)"]
    out.append("        " + " " * 12 + "".join(f"{c[:11]:>12}" for c in classes))
    for c, row in zip(classes, share, strict=True):
        out.append(f"        {c[:11]:<12}" + "".join(f"{100 * v:11.1f}%" for v in row))
    return out
