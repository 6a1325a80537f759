"""`teleop evaluate`: the paper's Table II (offline nRMSE and accuracy) on your own data."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from common.calibration import CalibrationError, human_map
from common.hand_model import HandModelError, load_hand
from common.recording import Recording, RecordingError
from common.recording_files import ReadOptions, read_recording
from common.subspace import SubspaceMap
from services.decoder.learner_params import PAPER_SETTINGS, LearnerParams
from services.decoder.learning import resolved_spec
from services.decoder.progress import Steps
from services.decoder.train import assignments
from teleop.evaluation.evaluate_args import build_parser
from teleop.evaluation.movement_order import order_matters, shuffled_movements
from teleop.evaluation.table_ii import (
    Prepared,
    evaluate,
    paper_filter,
    planned_fits,
    pool,
    prepare,
    render,
    training_floor,
)

RECORDING_SUFFIXES = (".mcap", ".csv", ".mat")


def learner_params(args: argparse.Namespace) -> LearnerParams:
    """LearnerParams from the flags (``--paper``: :data:`PAPER` under them) and the
    --set NAME=VALUE items."""
    base: dict = dict(PAPER_SETTINGS) if args.paper else {"features": "auto"}
    base["feature_window_s"] = args.feature_window
    if args.features is not None:
        base["features"] = args.features
    if args.rotations is not None:
        base["rotation_augment"] = args.rotations == "on"
    base.update(assignments(args.set, {f.name for f in fields(LearnerParams)}))
    params = LearnerParams.of(base)
    for spec in (params.features, params.regression_features):
        resolved_spec(spec)  # a ValueError naming what is known
    return params


def reps(spec: str) -> list[int]:
    try:
        return [int(r) for r in filter(None, spec.split(","))]
    except ValueError as exc:
        raise ValueError(f"repetitions {spec!r}: use numbers separated by commas") from exc


def split_by_repetition(rec: Recording, path: Path, wanted: list[int]) -> dict[int, np.ndarray]:
    """Sample masks of each wanted repetition; ValueError saying what the recording has."""
    if "repetitions" not in rec.meta:
        raise ValueError(
            f"{path} has no repetitions to split (CSV folders of R_<rep>_C_<class> files and "
            "NinaPro files have them): give --test FILE instead"
        )
    per_sample = np.asarray(rec.meta["repetitions"])
    have = sorted(set(per_sample.tolist()))
    missing = sorted(set(wanted) - set(have))
    if missing:
        raise ValueError(
            f"{path} has no samples of repetitions {missing} (its repetitions: "
            f"{', '.join(map(str, have))})"
        )
    return {r: per_sample == r for r in wanted}


Part = tuple[Recording, np.ndarray | None]  # a recording and the samples of it to use


class Subject:
    """One subject's training and test data: recordings and the samples of each to use."""

    def __init__(self, name: str, train: list[Part], tests: list[Part], labels: list[str]):
        self.name, self.train, self.tests, self.test_labels = name, train, tests, labels

    @property
    def rate_hz(self) -> float:
        return self.train[0][0].rate_hz

    def prepared(
        self, human: SubspaceMap, params: LearnerParams
    ) -> tuple[list[Prepared], list[Prepared]]:
        """Features and targets of the training and test sets with ``params`` (the log
        floor fitted on the training samples)."""
        floor = training_floor(self.train, params)
        return (
            [prepare(rec, human, params, keep, floor) for rec, keep in self.train],
            [prepare(rec, human, params, keep, floor) for rec, keep in self.tests],
        )


def load_subject(
    name: str,
    train_paths: list[Path],
    test_paths: list[Path],
    args: argparse.Namespace,
    options: ReadOptions,
) -> Subject:
    def read(path: Path) -> Recording:
        rec = read_recording(path, options)
        for notice in rec.meta.get("notices", []):
            print(f"  {path.name}: {notice}", flush=True)
        return rec

    split = bool(args.train_reps or args.test_reps)
    if split and not (args.train_reps and args.test_reps):
        raise ValueError("give both --train-reps and --test-reps")
    train: list[Part] = []
    tests: list[Part] = []
    labels: list[str] = []
    for path in train_paths:
        rec = read(path)
        if split:
            masks = split_by_repetition(rec, path, reps(args.train_reps))
            keep = np.any(list(masks.values()), axis=0)
            if args.train_order == "shuffled" and order_matters(rec, keep):
                train.append((shuffled_movements(rec, keep, seed=0), None))
            else:
                train.append((rec, keep))
            for r, mask in split_by_repetition(rec, path, reps(args.test_reps)).items():
                if args.test_order == "shuffled":
                    tests.append((shuffled_movements(rec, mask, seed=r), None))
                else:
                    tests.append((rec, mask))
                labels.append(f"{path.name} repetition {r}")
        else:
            train.append((rec, None))
    for path in test_paths:
        tests.append((read(path), None))
        labels.append(str(path))
    if not tests:
        raise ValueError(
            f"subject {name}: no test sets: give --test FILE... or --train-reps and --test-reps"
        )
    return Subject(name, train, tests, labels)


def day_number(path: Path) -> int | None:
    """N of a folder or recording named day<N>, else None."""
    digits = path.stem[3:]
    return int(digits) if path.stem.lower().startswith("day") and digits.isdigit() else None


def subject_files(folder: Path, split: bool) -> tuple[list[Path], list[Path]]:
    """A subject folder's training and test recordings: the first of its day<N> sessions
    and the later ones, or as :func:`named_files` finds them."""
    if not folder.is_dir():
        raise ValueError(f"--subjects {folder}: not a folder")
    days = sorted((n, p) for p in folder.iterdir() if (n := day_number(p)) is not None)
    if len(days) >= 2 and not split:
        return [days[0][1]], [p for _, p in days[1:]]
    if split:
        mats = sorted(folder.glob("*.mat"))
        return (mats or [folder]), []
    found = sorted(
        p
        for p in folder.iterdir()
        if p.suffix.lower() in RECORDING_SUFFIXES or (p.is_dir() and p.name.startswith("t"))
    )
    train = [p for p in found if p.name.lower().startswith("train")]
    test = [p for p in found if p.name.lower().startswith("test")]
    if not train or not test:
        raise ValueError(
            f"{folder}: expected recordings named train* and test* (.mcap, .csv, .mat or CSV "
            "folders), sessions named day<N> (trained on the first), or a recording split by "
            "--train-reps / --test-reps"
        )
    return train, test


def run(args: argparse.Namespace) -> dict:
    params = learner_params(args)
    options = ReadOptions.from_args(args)
    human = human_map(load_hand(args.human), args.calibration)
    split = bool(args.train_reps or args.test_reps)
    if args.subjects:
        plan = [(d.name, *subject_files(d, split)) for d in args.subjects]
        if len({name for name, *_ in plan}) != len(plan):
            raise ValueError("--subjects: two folders have the same name")
    else:
        plan = [("subject", args.train, args.test)]
    if args.cluster and args.recalibrate is None:
        tables = tables_on_cluster(plan, args)
    else:
        subjects = []
        for name, train, test in plan:
            print(f"reading {name}", flush=True)
            subjects.append(load_subject(name, train, test, args, options))
        if args.recalibrate is not None:
            return run_sessions(args, subjects, params)
        tables = tables_here(subjects, human, params, args)
    result = dict(next(iter(tables.values()))) if len(tables) == 1 else pool(tables)
    result["subjects"] = tables
    result["n_subjects"] = len(tables)
    result["features"] = params.features
    result["regression_features"] = params.regression_features
    result["rotations"] = "on" if params.rotation_augment else "off"
    result["paper"] = bool(args.paper)
    result["notices"] = sorted({n for t in tables.values() for n in t["notices"]})
    return result


def tables_here(
    subjects: list[Subject], human: SubspaceMap, params: LearnerParams, args: argparse.Namespace
) -> dict[str, dict]:
    """Each subject's Table II, computed in this process one after another."""
    print("  computing features", flush=True)
    prepared = {s.name: s.prepared(human, params) for s in subjects}
    total = sum(
        planned_fits(*prepared[s.name])
        + (planned_fits(*prepared[s.name], False) if args.paper_filter else 0)
        for s in subjects
    )

    def say(m: str) -> None:
        print(f"  {m}", flush=True)

    steps = Steps("evaluation, models fitted", total, say)
    tables: dict[str, dict] = {}
    for s in subjects:
        print(f"evaluating {s.name}", flush=True)
        tables[s.name] = subject_table(s, prepared[s.name], human, params, args, say, steps)
    return tables


def subject_table(
    s: Subject,
    prepared: tuple[list[Prepared], list[Prepared]],
    human: SubspaceMap,
    params: LearnerParams,
    args: argparse.Namespace,
    say: Callable[[str], None],
    steps: Steps | None = None,
) -> dict:
    """One subject's Table II from its ``prepared`` sets (with the paper filter's rows when
    ``args.paper_filter``)."""
    table = evaluate(*prepared, params, progress=say, steps=steps)
    if args.paper_filter:
        paper = paper_filter(params, s.rate_hz)
        part = evaluate(*s.prepared(human, paper), paper, progress=say, steps=steps, baseline=False)
        table = _merge(table, part, " (paper filter)")
    table["test"] = s.test_labels
    return table


def tables_on_cluster(plan: list[tuple[str, list[Path], list[Path]]], args) -> dict[str, dict]:
    """Each subject's Table II as a task of the Dask cluster at ``args.cluster``; every worker
    reads the subjects' recordings at the paths given here."""
    from teleop.cluster import cluster_client, gather_as_completed

    tables: dict[str, dict] = {}

    def finished(value: tuple[str, dict]) -> None:
        name, table = value
        tables[name] = table
        print(f"evaluated {name} ({len(tables)} of {len(plan)})", flush=True)

    with cluster_client(args.cluster) as client:
        print(f"evaluating {len(plan)} subjects on the Dask cluster at {args.cluster}", flush=True)
        futures = [
            client.submit(
                subject_task, name, train, test, args, key=f"teleop-evaluate-{name}", pure=False
            )  # fmt: skip
            for name, train, test in plan
        ]
        gather_as_completed(futures, finished)
    return {name: tables[name] for name, *_ in plan}


def subject_task(
    name: str, train: list[Path], test: list[Path], args: argparse.Namespace
) -> tuple[str, dict]:
    """Runs on a worker: one subject read and evaluated there, one BLAS thread."""
    with threadpool_limits(limits=1):
        params = learner_params(args)
        human = human_map(load_hand(args.human), args.calibration)
        s = load_subject(name, train, test, args, ReadOptions.from_args(args))
        return name, subject_table(s, s.prepared(human, params), human, params, args, print)


def run_sessions(args: argparse.Namespace, subjects: list[Subject], params: LearnerParams) -> dict:
    """--recalibrate: the cross-session table of each subject and their pool."""
    from teleop.evaluation.cross_session import evaluate_sessions, pool_sessions

    if not args.recalibrate > 0:
        raise ValueError(f"--recalibrate {args.recalibrate}: give seconds > 0")
    tables = {}
    for s in subjects:
        print(f"evaluating {s.name}", flush=True)
        table = evaluate_sessions(
            s.train, s.tests, params, args.recalibrate, lambda m: print(f"  {m}", flush=True),
            args.turn,
        )  # fmt: skip
        table["tests"] = s.test_labels
        tables[s.name] = table
    out: dict = {"cross_session": tables, "features": params.features}
    if len(tables) > 1:
        out["pooled"] = pool_sessions(tables)
    return out


def _merge(table: dict, part: dict, suffix: str) -> dict:
    """Add the rows of the learnt models in ``part`` to ``table``, named with ``suffix``."""
    for tname, rows in part["regression"].items():
        table["regression"].setdefault(tname, {})[f"KRR{suffix}"] = rows["KRR"]
    for cname, rows in part["classification"].items():
        for name in ("SVM", "RF"):
            table["classification"].setdefault(cname, {})[f"{name}{suffix}"] = rows[name]
    for k, v in part["fit_time_s"].items():
        table["fit_time_s"][f"{k}{suffix}"] = v
    return table


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.threads < 1:
        raise SystemExit("error: --threads must be at least 1")
    try:
        with threadpool_limits(limits=args.threads):
            table = run(args)
            if args.plots:
                from teleop.evaluation.plots import write_plots

                for path in write_plots(table, args.plots):
                    print(f"wrote {path}")
    except (RecordingError, HandModelError, CalibrationError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    if "cross_session" in table:
        return print_sessions(table, args.json)
    table["train"] = [str(p) for p in args.train or args.subjects]
    if args.train and len(table["subjects"]) == 1:
        table["test"] = table["subjects"]["subject"]["test"]
    print(render(table))
    if len(table["subjects"]) > 1:
        for name, t in table["subjects"].items():
            print(f"\n{name}:\n" + render(t))
    if args.json:
        for t in table["subjects"].values():
            t.pop("traces", None)  # samples for the plots, not scores
        table.pop("traces", None)
        args.json.write_text(json.dumps(table, indent=2))
        print(f"wrote {args.json}")
    return 0


def print_sessions(table: dict, json_path: Path | None) -> int:
    from teleop.evaluation.cross_session import render_pooled, render_sessions

    for name, t in table["cross_session"].items():
        print(render_sessions(t, name if len(table["cross_session"]) > 1 else ""))
    if "pooled" in table:
        print(render_pooled(table["pooled"]))
    if json_path:
        json_path.write_text(json.dumps(table, indent=2))
        print(f"wrote {json_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
