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

Features are computed per continuous stretch of a recording (a file of a CSV folder, the
selected repetitions of a NinaPro file), and each stretch's warm-up (the envelope filter's or
the feature window's, whichever is longer) is left out of training and scoring alike.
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
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.svm import SVC

from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.learning import (
    LearnerParams,
    block_scale,
    emg_features,
    grow_forest,
    kernel_ridge,
    random_forest,
    regression_mask,
    search_kernel_ridge,
    training_rows,
    warm_up_samples,
)
from services.decoder.methods.base import nrmse
from services.decoder.progress import Progress, Steps

METHOD1_CLASSES = ("normal", "spread", "contraction")
METHOD4_CLASSES = ("power", "precision", "pinch")
SVM_MAX_SAMPLES = 9_000  # rows the SVM learns from (its fit grows with their square)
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
    x: np.ndarray  # features of the scored samples (n, F)
    xb: np.ndarray  # the baseline's MAV features of the same samples (n, C)
    labels: np.ndarray  # label names per sample ("?" unlabelled)
    psi: np.ndarray | None  # (n, 3) or None without glove
    glove: np.ndarray | None
    regression: np.ndarray  # mask of normal-motion samples


def prepare(
    rec: Recording,
    human: SubspaceMap | None,
    params: LearnerParams,
    keep: np.ndarray | None = None,
) -> Prepared:
    """Features, labels and targets of the ``keep`` samples (default all), each continuous
    stretch filtered on its own, its warm-up left out."""
    names = np.array(list(rec.label_names) + ["?"])
    all_labels = names[np.where(rec.labels >= 0, rec.labels, len(rec.label_names))]
    normal = rec.label_names.index("normal") if "normal" in rec.label_names else -1
    warm = max(warm_up_samples(rec.rate_hz, params), warm_up_samples(rec.rate_hz, BASELINE_PARAMS))
    glove_all = rec.glove_at_emg() if rec.has_glove and human is not None else None
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("x", "xb", "labels", "reg", "glove")}
    for start, stop in rec.segments(keep):
        if stop - start <= warm:
            continue
        emg = rec.emg[start:stop]
        parts["x"].append(emg_features(emg, rec.rate_hz, params)[warm:])
        parts["xb"].append(emg_features(emg, rec.rate_hz, BASELINE_PARAMS)[warm:])
        parts["labels"].append(all_labels[start:stop][warm:])
        if normal >= 0:
            reg = regression_mask(rec.labels[start:stop], normal, rec.rate_hz, params)[warm:]
        else:
            reg = all_labels[start:stop][warm:] != "?"
        parts["reg"].append(reg)
        if glove_all is not None:
            parts["glove"].append(glove_all[start:stop][warm:])
    if not parts["x"]:
        raise ValueError(
            f"no stretch of the recording is longer than the features' warm-up ({warm} samples)"
        )
    glove = np.concatenate(parts["glove"]) if glove_all is not None else None
    return Prepared(
        np.concatenate(parts["x"]),
        np.concatenate(parts["xb"]),
        np.concatenate(parts["labels"]),
        None if glove is None else human.to_subspace(glove),
        glove,
        np.concatenate(parts["reg"]),
    )


def nonnegative(x: np.ndarray) -> np.ndarray:
    """NMF needs non-negative inputs; a low-pass with negative taps can dip below 0."""
    return np.maximum(x, 0.0)


def _thin(n: int, most: int) -> np.ndarray:
    return np.linspace(0, n - 1, min(n, most)).astype(int)


def regressors(params: LearnerParams, progress: Progress) -> dict[str, Callable]:
    def krr(x, y):
        idx = _thin(len(x), params.krr_max_samples)
        cv = idx[_thin(len(idx), params.krr_cv_samples)]
        choice = search_kernel_ridge(x[cv], y[cv], params, progress)
        if choice.edge_warning:
            progress(f"warning: KRR {choice.edge_warning}")
        model = kernel_ridge(choice.alpha, choice.gamma).fit(x[idx], y[idx])
        model.choice_ = choice
        return model

    def nmf(x, y):
        k = max(2, min(4, x.shape[1]))
        return make_pipeline(
            FunctionTransformer(nonnegative),
            NMF(k, init="nndsvda", max_iter=500, random_state=params.seed),
            LinearRegression(),
        ).fit(x, y)

    def latent(x, y):
        return make_pipeline(
            StandardScaler(), PCA(0.95, svd_solver="full"), LinearRegression()
        ).fit(x, y)

    return {"KRR": krr, "NMF+LR": nmf, "LS": latent}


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
        for tname, (y_train, y_of, cols) in targets.items():
            rows = {}
            for rname, fit in regressors(params, progress).items():
                progress(f"fitting {rname} for {tname} targets on {mask.sum()} samples")
                t = time.perf_counter()
                model = fit(x_train[mask], y_train)
                table["fit_time_s"][f"{rname} {tname}"] = round(time.perf_counter() - t, 2)
                steps.tick()
                if rname == "KRR":
                    table.setdefault("krr", {})[tname] = {
                        "alpha": model.choice_.alpha,
                        "gamma": model.choice_.gamma,
                    }
                    if model.choice_.edge_warning:
                        table["notices"].append(f"KRR {tname}: {model.choice_.edge_warning}")
                scores = [
                    nrmse(model.predict(p.x[p.regression]), y_of(p)[p.regression]) for p in tests
                ]
                rows[rname] = dict(
                    zip(cols, np.mean(scores, axis=0).round(4).tolist(), strict=True)
                )
            base = [
                nrmse(
                    np.full_like(y_of(p)[p.regression], y_train.mean(axis=0)), y_of(p)[p.regression]
                )
                for p in tests
            ]
            rows["mean predictor"] = dict(
                zip(cols, np.mean(base, axis=0).round(4).tolist(), strict=True)
            )
            table["regression"][tname] = rows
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


def pool(subjects: dict[str, dict]) -> dict:
    """Mean and standard deviation across subjects of every score the subjects share, and
    the confusion matrices summed; the shape of one subject's table plus ``sd``."""
    tables = list(subjects.values())
    shared = set.intersection(*(set(_values(t)) for t in tables))
    pooled: dict = {"regression": {}, "classification": {}, "sd": {}, "confusion": {}}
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
        "Table II: nRMSE of the regressors, accuracy of the classifiers (averaged over "
        "the test sets" + (f"; mean +- sd over {table['n_subjects']} subjects)" if sd else ")")
    ]

    def cell(v: float, s: float | None) -> str:
        return f"{100 * v:6.1f}%" + (f" +- {100 * s:4.1f}" if s is not None else "")

    width = 16 if sd else 9
    name_width = max([15] + [len(r) for rows in table["classification"].values() for r in rows])
    name_width = max([name_width] + [len(r) for rows in table["regression"].values() for r in rows])
    for tname, rows in table["regression"].items():
        cols = list(next(iter(rows.values())))
        lines.append(f"  {tname:<{name_width + 2}}" + "".join(f"{c:>{width + 1}}" for c in cols))
        for r, v in rows.items():
            s = sd.get("regression", {}).get(tname, {}).get(r, {})
            lines.append(
                f"    {r:<{name_width}}"
                + "".join(f" {cell(v[c], s.get(c)):>{width}}" for c in cols)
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
    return "\n".join(lines)


def render_confusion(conf: dict, name: str) -> list[str]:
    """A classifier's confusion matrix as text rows (true class per row, share predicted)."""
    classes, m = conf["classes"], np.asarray(conf["matrices"][name], float)
    share = m / np.maximum(m.sum(axis=1, keepdims=True), 1)
    out = [f"      {name} confusion (row: true, column: predicted)"]
    out.append("        " + " " * 12 + "".join(f"{c[:11]:>12}" for c in classes))
    for c, row in zip(classes, share, strict=True):
        out.append(f"        {c[:11]:<12}" + "".join(f"{100 * v:11.1f}%" for v in row))
    return out
