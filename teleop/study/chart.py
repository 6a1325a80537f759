"""The per-object time chart of a pick-and-place study (like the paper's Fig. 5, right), with
every trial drawn: a placed object as a dot, a failure (the time limit reached) as a red cross
at the time limit, and the number of failures over each bar."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from teleop.study.table import METHOD_LABELS, per_object  # noqa: E402


def write_chart(trials: list[dict], path: Path, time_limit_s: float) -> None:
    """Grouped bars: mean time to completion per object and method, SE whiskers (s)."""
    stats = per_object(trials)
    objects = list(dict.fromkeys(t["object"] for t in trials))
    methods = list(stats)
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(objects))
    fig, ax = plt.subplots(figsize=(max(8, 0.9 * len(objects)), 4.5))
    for k, m in enumerate(methods):
        mean = [stats[m].get(o, (np.nan, 0))[0] for o in objects]
        se = [stats[m].get(o, (np.nan, 0))[1] for o in objects]
        at = x + (k - (len(methods) - 1) / 2) * width
        ax.bar(at, mean, width, yerr=se, capsize=2, alpha=0.75, label=METHOD_LABELS.get(m, m))
        for i, o in enumerate(objects):
            mine = [t for t in trials if t["method"] == m and t["object"] == o]
            placed = [float(t["time_s"]) for t in mine if _success(t)]
            failed = len(mine) - len(placed)
            ax.plot([at[i]] * len(placed), placed, "k.", markersize=3)
            if failed:
                ax.plot([at[i]], [time_limit_s], "rx", markersize=6)
                ax.text(at[i], time_limit_s * 1.02, f"{failed}", ha="center", fontsize=7,
                        color="red")  # fmt: skip
    ax.axhline(time_limit_s, color="grey", linestyle=":", linewidth=1, label="time limit")
    ax.set_xticks(x, [o.replace("_", " ") for o in objects], rotation=35, ha="right")
    ax.set_ylabel("time to pick and place (s)")
    ax.plot([], [], "rx", label="failed (count): time limit")
    ax.set_title("Pick and place per object: mean +- SE across operators, dots: trials")
    ax.legend(fontsize=8)
    ax.set_ylim(0, time_limit_s * 1.1)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _success(trial: dict) -> bool:
    return trial["success"] in (True, "True", "true", 1)
