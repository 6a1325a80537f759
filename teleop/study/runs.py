"""Runs the sessions of a pick-and-place study in processes of this machine, --jobs at a time:
each session in one process on an in-memory bus (teleop/study/in_process_study.py), the trials
reported as they finish. The zenoh way (four services per session under a supervisor) is in
teleop/study/experiment.py."""

from __future__ import annotations

import multiprocessing
import queue
from collections.abc import Callable

from threadpoolctl import threadpool_limits

from teleop.study.in_process_study import SessionJob, run_session

_progress: multiprocessing.Queue | None = None


def _init(progress: multiprocessing.Queue) -> None:
    global _progress
    _progress = progress
    threadpool_limits(1)  # each session is one core's work: no BLAS threads fighting


def _run(item: tuple[str, SessionJob]) -> tuple[str, list[dict]]:
    name, job = item

    def report(result) -> None:
        if _progress is not None:
            _progress.put((name, result.to_json()))

    return name, [r.to_json() for r in run_session(job, report)]


def run_jobs(
    jobs: dict[str, SessionJob], processes: int, on_trial: Callable[[str, dict], None]
) -> dict[str, list[dict]]:
    """Every job's trial results by session name; ``on_trial(name, result)`` as each trial
    ends. The worker processes end with this call, also on an exception or a signal."""
    ctx = multiprocessing.get_context("spawn")
    progress = ctx.Queue()
    done: dict[str, list[dict]] = {}
    pool = ctx.Pool(processes, _init, (progress,))
    try:
        pending = pool.imap_unordered(_run, list(jobs.items()))
        while len(done) < len(jobs):
            try:
                name, results = pending.next(timeout=0.2)
                done[name] = results
            except multiprocessing.TimeoutError:
                pass
            _drain(progress, on_trial)
        _drain(progress, on_trial)
        pool.close()
    finally:
        pool.terminate()
        pool.join()
    return done


def _drain(progress: multiprocessing.Queue, on_trial: Callable[[str, dict], None]) -> None:
    while True:
        try:
            name, result = progress.get_nowait()
        except queue.Empty:
            return
        on_trial(name, result)
