"""Table III of the paper from the trials of a pick-and-place study. Pure: no I/O but files.

Every figure is a mean +- standard error across operators of each operator's figure: its mean
time to completion over the objects (a failed object counts with the time limit), its mean
tries per object, and its count of objects placed. Ratios compare mean times with Method 1's.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

METHOD_LABELS = {
    "hybrid": "Method 1 (hybrid)",
    "pca": "Method 2 (pca)",
    "matrone": "Method 3 (matrone)",
    "pose_force": "Method 4 (pose_force)",
    "glove": "dataglove (reference)",
    "joint_map": "dataglove joint-to-joint",
    "fingertip_map": "dataglove fingertip",
}
# Table III of the paper (mean +- SE over five novices) and its text
PAPER = {
    "hybrid": {"time_s": (37.6, 3.8), "tries": (1.2, 0.1), "successes": (13.0, 0.0)},
    "pca": {"time_s": (63.9, 9.1), "tries": (1.8, 0.2), "successes": (11.6, 0.5)},
    "pose_force": {"time_s": (77.1, 8.3), "tries": (1.6, 0.2), "successes": (12.2, 0.6)},
    "glove": {"time_s": (27.5, None), "tries": (None, None), "successes": (None, None)},
}
PAPER_RATIOS = {"pca": 1.70, "pose_force": 2.05}
PAPER_SMALL_RATIOS = {"pca": 3.43, "pose_force": 2.33}  # valve, marbles, orange peg, screwdriver
PAPER_LARGE_RATIOS = {"pca": 1.07, "pose_force": 1.95}  # the other nine objects
# the earlier study's dataglove mappings (Meeker et al. 2018), as the paper quotes them: the
# teleoperation subspace 27.5 s, the other mappings between 56.7 and 62.3 s
PAPER_GLOVE_MAPPINGS_S = (56.7, 62.3)
GLOVE_BASELINES = ("joint_map", "fingertip_map")  # the other dataglove mappings implemented here
SMALL_OBJECTS = ("valve", "marble", "orange_peg", "screwdriver")
FIELDS = ("operator", "method", "order", "trial", "object", "task", "success", "time_s", "tries")


@dataclass(frozen=True)
class Row:
    method: str
    operators: int
    objects: int
    time_s: tuple[float, float]
    tries: tuple[float, float]
    successes: tuple[float, float]
    ratio_to_hybrid: float | None
    small_ratio_to_hybrid: float | None


def mean_se(values: list[float]) -> tuple[float, float]:
    """Mean and standard error of the mean (0 for one value)."""
    v = np.asarray(values, float)
    se = float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else 0.0
    return float(v.mean()), se


def _per_operator(trials: list[dict], method: str) -> dict[int, list[dict]]:
    out: dict[int, list[dict]] = {}
    for t in trials:
        if t["method"] == method:
            out.setdefault(int(t["operator"]), []).append(t)
    return out


def _mean_time(trials: list[dict], method: str, objects=None) -> float | None:
    times = [
        float(t["time_s"])
        for t in trials
        if t["method"] == method and (objects is None or t["object"] in objects)
    ]
    return float(np.mean(times)) if times else None


def table(trials: list[dict]) -> list[Row]:
    """One row per method: the paper's methods in its order, then any other in the order they
    first appear."""
    seen = list(dict.fromkeys(t["method"] for t in trials))
    methods = sorted(seen, key=lambda m: (list(METHOD_LABELS).index(m) if m in METHOD_LABELS
                                         else len(METHOD_LABELS), seen.index(m)))  # fmt: skip
    base = _mean_time(trials, "hybrid")
    base_small = _mean_time(trials, "hybrid", SMALL_OBJECTS)
    rows = []
    for m in methods:
        ops = _per_operator(trials, m)
        mine, small = _mean_time(trials, m), _mean_time(trials, m, SMALL_OBJECTS)
        rows.append(
            Row(
                method=m,
                operators=len(ops),
                objects=max(len(v) for v in ops.values()),
                time_s=mean_se([np.mean([float(t["time_s"]) for t in v]) for v in ops.values()]),
                tries=mean_se([np.mean([int(t["tries"]) for t in v]) for v in ops.values()]),
                successes=mean_se([sum(bool(t["success"]) for t in v) for v in ops.values()]),
                ratio_to_hybrid=None if base is None or mine is None else mine / base,
                small_ratio_to_hybrid=(
                    None if base_small is None or small is None else small / base_small
                ),
            )
        )
    return rows


def _pm(v: tuple, digits: int = 1) -> str:
    if v[0] is None:
        return "-"
    if isinstance(v[0], str):
        return v[0]
    return f"{v[0]:.{digits}f}" + ("" if v[1] is None else f" +- {v[1]:.{digits}f}")


def render(rows: list[Row]) -> str:
    """Markdown: this run's figures, the paper's beside them."""
    lines = [
        "| method | time to completion (s) | paper | tries per object | paper "
        "| successful picks | paper | time / Method 1 | paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = PAPER.get(r.method, {})
        if r.method in GLOVE_BASELINES:
            lo, hi = PAPER_GLOVE_MAPPINGS_S
            p = {"time_s": (f"{lo}-{hi}", None)}
        ratio = "-" if r.ratio_to_hybrid is None else f"{r.ratio_to_hybrid:.2f}x"
        paper_ratio = PAPER_RATIOS.get(r.method, 1.0 if r.method == "hybrid" else None)
        lines.append(
            f"| {METHOD_LABELS.get(r.method, r.method)} | {_pm(r.time_s)} "
            f"| {_pm(p.get('time_s', (None, None)))} | {_pm(r.tries)} "
            f"| {_pm(p.get('tries', (None, None)))} | {_pm(r.successes)} of {r.objects} "
            f"| {_pm(p.get('successes', (None, None)))} of 13 | {ratio} "
            f"| {'-' if paper_ratio is None else f'{paper_ratio:.2f}x'} |"
        )
    return "\n".join(lines)


def small_objects(rows: list[Row]) -> str:
    """Mean time on the small objects (valve, marble, orange peg, screwdriver) over Method
    1's, here and in the paper."""
    parts = [
        f"{r.method} {r.small_ratio_to_hybrid:.2f}x"
        + (
            f" (paper {PAPER_SMALL_RATIOS[r.method]:.2f}x)"
            if r.method in PAPER_SMALL_RATIOS
            else ""
        )
        for r in rows
        if r.method != "hybrid" and r.small_ratio_to_hybrid is not None
    ]
    return "small objects, time / Method 1: " + (", ".join(parts) or "-")


def ordering(rows: list[Row]) -> str:
    """The methods from fastest to slowest here, and in the paper."""
    here = " < ".join(r.method for r in sorted(rows, key=lambda r: r.time_s[0]))
    known = [r.method for r in rows if r.method in PAPER]
    paper = " < ".join(sorted(known, key=lambda m: PAPER[m]["time_s"][0]))
    return f"fastest to slowest here: {here}; in the paper: {paper}"


def write_csv(trials: list[dict], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(trials)


def write_json(rows: list[Row], path: Path, extra: dict | None = None) -> None:
    doc = {
        "methods": [asdict(r) for r in rows],
        "paper": PAPER,
        "paper_ratio_to_method1": PAPER_RATIOS,
        "paper_small_object_ratio_to_method1": PAPER_SMALL_RATIOS,
        "small_objects": SMALL_OBJECTS,
        "ordering": ordering(rows),
        **(extra or {}),
    }
    path.write_text(json.dumps(doc, indent=2))


def per_object(trials: list[dict]) -> dict[str, dict[str, tuple[float, float]]]:
    """method -> object -> mean +- SE of the time to completion (s) across operators."""
    out: dict[str, dict[str, tuple[float, float]]] = {}
    for t in trials:
        out.setdefault(t["method"], {}).setdefault(t["object"], []).append(float(t["time_s"]))  # type: ignore[arg-type]
    return {m: {o: mean_se(v) for o, v in objs.items()} for m, objs in out.items()}  # type: ignore[arg-type]
