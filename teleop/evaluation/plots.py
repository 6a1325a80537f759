"""The PNG report of `teleop evaluate --plots DIR`: confusion matrices, per-subject scores and,
per subject, KRR's predictions against the truth over the first test set."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def confusion_figure(confusion: dict, title: str) -> plt.Figure:
    """One panel per classifier: the share of each true class (row) predicted as each column."""
    classes = confusion["classes"]
    names = list(confusion["matrices"])
    fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 3.4), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        m = np.asarray(confusion["matrices"][name], float)
        share = m / np.maximum(m.sum(axis=1, keepdims=True), 1)
        ax.imshow(share, vmin=0, vmax=1, cmap="Blues")
        for i in range(len(classes)):
            for j in range(len(classes)):
                ax.text(
                    j,
                    i,
                    f"{100 * share[i, j]:.0f}%",
                    ha="center",
                    va="center",
                    color="white" if share[i, j] > 0.6 else "black",
                    fontsize=8,
                )
        ax.set_xticks(range(len(classes)), classes, rotation=30, fontsize=8)
        ax.set_yticks(range(len(classes)), classes, fontsize=8)
        ax.set_xlabel("predicted")
        ax.set_title(name, fontsize=9)
    axes[0][0].set_ylabel("true")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def subjects_figure(table: dict) -> plt.Figure:
    """Accuracy of every classifier and nRMSE of every regressor, per subject, with the
    pooled mean +- sd."""
    subjects = table["subjects"]
    panels = [("classification", c) for c in table["classification"]] + [
        ("regression", t) for t in table["regression"]
    ]
    fig, axes = plt.subplots(
        1, max(1, len(panels)), figsize=(5 * max(1, len(panels)), 3.6), squeeze=False
    )
    for ax, (kind, name) in zip(axes[0], panels, strict=False):
        rows = list(table[kind][name])
        width = 0.8 / (len(subjects) + 1)
        for k, (subject, t) in enumerate(subjects.items()):
            values = [_score(t[kind][name].get(r)) for r in rows]
            ax.bar(np.arange(len(rows)) + k * width, values, width, label=subject)
        pooled = [_score(table[kind][name][r]) for r in rows]
        sd = [_score(table.get("sd", {}).get(kind, {}).get(name, {}).get(r)) for r in rows]
        ax.errorbar(
            np.arange(len(rows)) + len(subjects) * width,
            pooled,
            yerr=sd if len(subjects) > 1 else None,
            fmt="ko",
            label="mean +- sd" if len(subjects) > 1 else "mean",
        )
        ax.set_xticks(np.arange(len(rows)) + 0.4, rows, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("accuracy" if kind == "classification" else "mean nRMSE")
        ax.set_title(f"{name} {'classifiers' if kind == 'classification' else 'regressors'}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def traces_figure(traces: dict, title: str) -> plt.Figure:
    """One panel per target: KRR's prediction over the truth, on the first test set."""
    panels = [(t, k, c) for t, tr in traces.items() for k, c in enumerate(tr["columns"])]
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 2.2 * len(panels)), squeeze=False)
    for ax, (tname, k, col) in zip(axes[:, 0], panels, strict=True):
        tr = traces[tname]
        true, predicted = np.asarray(tr["true"]), np.asarray(tr["predicted"])
        t = np.arange(len(true)) / tr["rate_hz"]
        ax.plot(t, true[:, k], "k", lw=1.0, label="true (glove)")
        ax.plot(t, predicted[:, k], "tab:red", lw=0.8, label="KRR")
        ax.set_ylabel(f"{tname}\n{col}", fontsize=8)
        ax.legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel("time in the test set (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _score(value) -> float:
    """A classification accuracy, or the mean nRMSE over a regression row's columns."""
    if value is None:
        return float("nan")
    if isinstance(value, dict):
        return float(np.mean(list(value.values())))
    return float(value)


def write_plots(table: dict, folder: Path) -> list[Path]:
    """Write confusion_<classes>.png, traces_<subject>.png and subjects.png into ``folder``;
    return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for cname, confusion in table.get("confusion", {}).items():
        fig = confusion_figure(confusion, f"{cname} classes, all test sets")
        path = folder / f"confusion_{cname}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    for subject, t in table.get("subjects", {}).items():
        if t.get("traces"):
            test = (t.get("test") or ["the first test set"])[0]
            fig = traces_figure(t["traces"], f"{subject}: KRR against the glove, {test}")
            path = folder / f"traces_{subject}.png"
            fig.savefig(path, dpi=90)
            plt.close(fig)
            written.append(path)
    if table["classification"] or table["regression"]:
        fig = subjects_figure(table)
        path = folder / "subjects.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
