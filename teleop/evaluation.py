"""The paper's offline evaluation (Table II) on the user's own data. Pure: arrays in, table out.

Regressors (nRMSE = RMSE / (max - min) of the target, on normal-motion samples): kernel ridge
(KRR, cross-validated as in Method 1), NMF + linear regression (muscle synergies) and a latent
space model (PCA on the EMG, then linear regression), for Method 1's targets (sigma, epsilon)
and Method 2's (the first two PCA bases of the glove). Classifiers (accuracy): SVM (RBF) and
random forest, for Method 1's classes (normal, spread, contraction) and Method 4's (power,
precision, pinch) when the data has them, trained like Method 1's classifier (with every
rotation of the armband). Scores are averaged over the test sets. The mean predictor and the
majority class are reported as baselines.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from sklearn.decomposition import NMF, PCA
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import LinearRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.svm import SVC

from common.recording import Recording
from common.subspace import SubspaceMap
from services.decoder.learning import (
    LearnerParams,
    channel_rotations,
    envelope_features,
    fit_regressor,
    regression_mask,
)
from services.decoder.methods.base import nrmse

METHOD1_CLASSES = ("normal", "spread", "contraction")
METHOD4_CLASSES = ("power", "precision", "pinch")
SVM_MAX_SAMPLES = 6000


@dataclass
class Prepared:
    x: np.ndarray  # envelope features of the usable samples
    labels: np.ndarray  # label names per sample
    psi: np.ndarray | None  # (n, 3) or None without glove
    glove: np.ndarray | None
    regression: np.ndarray  # mask of normal-motion samples


def prepare(rec: Recording, human: SubspaceMap | None, params: LearnerParams) -> Prepared:
    warm = int(params.filter_window_s * rec.rate_hz)
    x = envelope_features(rec.emg, rec.rate_hz, params)[warm:]
    names = np.array(list(rec.label_names) + ["?"])
    labels = names[np.where(rec.labels >= 0, rec.labels, len(rec.label_names))][warm:]
    glove = psi = None
    if rec.has_glove and human is not None:
        glove = rec.glove_at_emg()[warm:]
        psi = human.to_subspace(glove)
    normal = rec.label_names.index("normal") if "normal" in rec.label_names else -1
    mask = (
        regression_mask(rec.labels, normal, rec.rate_hz, params)[warm:]
        if normal >= 0
        else labels != "?"
    )
    return Prepared(x, labels, psi, glove, mask)


def nonnegative(x: np.ndarray) -> np.ndarray:
    """NMF needs non-negative inputs; a low-pass with negative taps can dip below 0."""
    return np.maximum(x, 0.0)


def concat(parts: list[Prepared]) -> Prepared:
    """One test set from several files, each filtered on its own."""

    def cat(name):
        values = [getattr(p, name) for p in parts]
        return None if any(v is None for v in values) else np.concatenate(values)

    return Prepared(cat("x"), cat("labels"), cat("psi"), cat("glove"), cat("regression"))


def _thin(n: int, most: int) -> np.ndarray:
    return np.linspace(0, n - 1, min(n, most)).astype(int)


def regressors(params: LearnerParams) -> dict[str, Callable]:
    def krr(x, y):
        idx = _thin(len(x), params.krr_max_samples)
        return fit_regressor(x[idx], y[idx], params).best_estimator_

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


def classifiers(params: LearnerParams) -> dict[str, Callable]:
    """Trained as Method 1 trains its classifier: with every rotation of the armband when
    ``params.rotation_augment`` (the default), so a new donning does not defeat them."""

    def augmented(x, y, most):
        if params.rotation_augment:
            return channel_rotations(x, y, most)
        idx = _thin(len(x), most)
        return x[idx], y[idx]

    def svm(x, y):
        xs, ys = augmented(x, y, SVM_MAX_SAMPLES)
        return make_pipeline(StandardScaler(), SVC(kernel="rbf", C=10.0, gamma="scale")).fit(xs, ys)

    def rf(x, y):
        xs, ys = augmented(x, y, params.classifier_max_samples)
        return RandomForestClassifier(
            params.n_trees,
            min_samples_leaf=params.min_samples_leaf,
            n_jobs=-1,
            random_state=params.seed,
        ).fit(xs, ys)

    return {"SVM": svm, "RF": rf}


def evaluate(
    train: list[Prepared],
    tests: list[Prepared],
    params: LearnerParams,
    progress: Callable[[str], None] = lambda _: None,
) -> dict:
    """Table II as a dict: regression and classification rows, baselines, fit times, notices."""
    table: dict = {"regression": {}, "classification": {}, "fit_time_s": {}, "notices": []}
    x_train = np.concatenate([p.x for p in train])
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
            for rname, fit in regressors(params).items():
                progress(f"fitting {rname} for {tname} targets on {mask.sum()} samples")
                t = time.perf_counter()
                model = fit(x_train[mask], y_train)
                table["fit_time_s"][f"{rname} {tname}"] = round(time.perf_counter() - t, 2)
                scores = [
                    nrmse(model.predict(p.x)[p.regression], y_of(p)[p.regression]) for p in tests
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
    for cname, classes in (("method1", METHOD1_CLASSES), ("method4", METHOD4_CLASSES)):
        present = [c for c in classes if (y_train == c).any()]
        if len(present) < 2:
            table["notices"].append(
                f"no {cname} classes ({', '.join(classes)}) in the data: skipped"
            )
            continue
        keep = np.isin(y_train, present)
        # each test set that has these classes, with its samples of them
        scored = [(p, np.isin(p.labels, present)) for p in tests]
        scored = [(p, s) for p, s in scored if s.any()]
        if not scored:
            table["notices"].append(f"no test set has {cname} classes: skipped")
            continue
        rows = {}
        for name, fit in classifiers(params).items():
            progress(f"fitting {name} for {cname} classes on {keep.sum()} samples")
            t = time.perf_counter()
            model = fit(x_train[keep], y_train[keep])
            table["fit_time_s"][f"{name} {cname}"] = round(time.perf_counter() - t, 2)
            accs = [float((model.predict(p.x[s]) == p.labels[s]).mean()) for p, s in scored]
            rows[name] = round(float(np.mean(accs)), 4)
        values, counts = np.unique(y_train[keep], return_counts=True)
        majority = values[np.argmax(counts)]
        rows["majority class"] = round(
            float(np.mean([(p.labels[s] == majority).mean() for p, s in scored])), 4
        )
        table["classification"][cname] = rows
    return table


def render(table: dict) -> str:
    lines = [
        "Table II: nRMSE of the regressors, accuracy of the classifiers (averaged over "
        "the test sets)"
    ]
    for tname, rows in table["regression"].items():
        cols = list(next(iter(rows.values())))
        lines.append(f"  {tname:<9}" + "".join(f"{c:>10}" for c in cols))
        for r, v in rows.items():
            lines.append(f"    {r:<15}" + "".join(f"{100 * v[c]:9.1f}%" for c in cols))
    for cname, rows in table["classification"].items():
        lines.append(f"  {cname} classifiers")
        for r, v in rows.items():
            lines.append(f"    {r:<15}{100 * v:9.1f}%")
    lines.append(
        "  fit time: " + ", ".join(f"{k} {v:.2f} s" for k, v in table["fit_time_s"].items())
    )
    lines += [f"  note: {n}" for n in table["notices"]]
    return "\n".join(lines)
