"""Runs the sessions of a pick-and-place study as tasks of a Dask distributed cluster
(`teleop experiment --cluster ADDRESS`), as runs.py runs them in local processes.

* One session a task, each run in process on the worker (teleop/study/in_process_study.py)
  with one BLAS thread: a session is one core's work.
* Each model file (or glove calibration) is sent once into the cluster's memory as the result
  of a task of its own and shared by every session that loads it (workers fetch it from each
  other); a worker writes it to a temporary file of its own, so the workers need no shared
  disk. Being a task's result, not scattered data, it is made again should the worker holding
  it be lost (Dask's memory manager keeps one copy of scattered data and cannot remake it).
* Trials are reported as they end through a Dask event topic, once each: a rerun session's
  repeats are dropped.
* A task's result is gathered as soon as it ends, so a worker lost later loses nothing
  finished; the scheduler reruns the sessions a lost worker was running on another worker (up
  to its ``distributed.scheduler.allowed-failures``), and a session that raised is retried
  ``retries`` times.

The workers need this project installed (the same version) and nothing else: start them with
``dask scheduler`` and ``dask worker ADDRESS --nthreads 1`` (README, docs/study.md).
"""

from __future__ import annotations

import hashlib
import tempfile
import threading
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from teleop.cluster import cluster_client, gather_as_completed
from teleop.study.in_process_study import SessionJob

TOPIC = "teleop-study-trials"


def run_jobs_on_cluster(
    jobs: dict[str, SessionJob],
    address: str,
    on_trial: Callable[[str, dict], None],
    retries: int = 1,
) -> dict[str, list[dict]]:
    """Every job's trial results by session name, run on the cluster whose scheduler is at
    ``address`` (e.g. tcp://10.0.0.5:8786); ``on_trial(name, result)`` once per trial as it
    ends. Unfinished tasks are cancelled when this returns or raises."""
    seen: set[tuple[str, int, bool]] = set()
    lock = threading.Lock()  # events arrive on the client's thread, results on this one
    done: dict[str, list[dict]] = {}

    def report(name: str, result: dict) -> None:
        key = (name, int(result["trial"]), bool(result.get("practice", False)))
        with lock:
            if key in seen:
                return
            seen.add(key)
        on_trial(name, result)

    def finished(value: tuple[str, list[dict]]) -> None:
        name, results = value
        done[name] = results
        for result in results:
            report(name, result)  # any whose event has not arrived yet

    with cluster_client(address) as client:
        client.subscribe_topic(TOPIC, lambda event: report(*event[1]))
        try:
            blobs = _shared_files(client, jobs)
            futures = [
                client.submit(
                    session_task,
                    name,
                    replace(job, model=None),
                    None if job.model is None else blobs[job.model],
                    "" if job.model is None else job.model.suffix,
                    key=f"teleop-session-{name}-{id(jobs):x}",
                    retries=retries,
                    pure=False,
                )
                for name, job in jobs.items()
            ]
            gather_as_completed(futures, finished)
        finally:
            client.unsubscribe_topic(TOPIC)
    return done


def _shared_files(client: Any, jobs: dict[str, SessionJob]) -> dict[Path, Any]:
    """Each model file the jobs load, in the cluster's memory once (futures by path)."""
    paths = sorted({job.model for job in jobs.values() if job.model is not None})
    futures = {}
    for path in paths:
        data = path.read_bytes()
        key = f"teleop-model-{hashlib.sha256(data).hexdigest()[:24]}"
        futures[path] = client.submit(_file_bytes, data, key=key)
    return futures


def _file_bytes(data: bytes) -> bytes:
    """A model file's bytes, as a task's result (so the cluster can make it again)."""
    return data


def session_task(
    name: str, job: SessionJob, model: bytes | None, suffix: str
) -> tuple[str, list[dict]]:
    """Runs on a worker: the session with its model written to a temporary file there,
    reporting each trial on :data:`TOPIC`; returns (name, trial results as JSON)."""
    from distributed import get_worker
    from threadpoolctl import threadpool_limits

    from teleop.study.in_process_study import run_session

    worker = get_worker()
    with tempfile.TemporaryDirectory(prefix="teleop-session-") as folder:
        if model is not None:
            path = Path(folder) / f"model{suffix}"
            path.write_bytes(model)
            job = replace(job, model=path)
        with threadpool_limits(1):
            results = run_session(job, lambda r: worker.log_event(TOPIC, (name, r.to_json())))
    return name, [r.to_json() for r in results]
