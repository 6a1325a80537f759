"""The per-object time chart of a pick-and-place study (like the paper's Fig. 5, right)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from teleop.study_table import METHOD_LABELS, per_object  # noqa: E402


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
        ax.bar(x + (k - (len(methods) - 1) / 2) * width, mean, width, yerr=se, capsize=2,
               label=METHOD_LABELS.get(m, m))  # fmt: skip
    ax.axhline(time_limit_s, color="grey", linestyle=":", linewidth=1, label="time limit")
    ax.set_xticks(x, [o.replace("_", " ") for o in objects], rotation=35, ha="right")
    ax.set_ylabel("time to pick and place (s)")
    ax.set_title("Pick and place per object: mean +- SE across operators")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
