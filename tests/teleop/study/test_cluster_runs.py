"""`teleop experiment --cluster` against a real Dask cluster: a scheduler and two workers, each
a process of its own on 127.0.0.1 (tests/conftest.py). The study's trials are the ones a local
run with the same seeds gives, also when a worker is killed in the middle of the study."""

import csv
import os
import re
import signal
import subprocess

from tests.conftest import free_port, teleop

STUDY = ["--operators", "2", "--methods", "glove,joint_map", "--objects", "can",
         "--practice", "0", "--trial-timeout", "40"]  # fmt: skip
TRIAL = re.compile(r": (placed|FAILED) in [0-9.]+ s")  # a progress line of one trial


def trials(path):
    return sorted(
        (r["operator"], r["method"], r["trial"], r["success"], r["tries"], r["time_s"])
        for r in csv.DictReader(path.open())
    )


def test_a_study_on_a_cluster_survives_a_killed_worker_with_the_local_trials(
    tmp_path, dask_cluster
):
    address, workers = dask_cluster
    local = subprocess.run(
        teleop("experiment", "--in-process", *STUDY, "--out", str(tmp_path / "local")),
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert local.returncode == 0, local.stdout[-3000:] + local.stderr[-3000:]
    run = subprocess.Popen(
        teleop("experiment", "--cluster", address, *STUDY, "--out", str(tmp_path / "cluster")),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    said = []
    try:
        for line in run.stdout:
            said.append(line)
            if TRIAL.search(line):  # the first trial ended: kill a worker
                os.killpg(workers[0].pid, signal.SIGKILL)
                break
        said += run.stdout.readlines()
        assert run.wait(timeout=600) == 0, "".join(said)[-3000:]
    finally:
        if run.poll() is None:
            run.kill()
    assert workers[0].poll() is not None  # it was killed mid-study
    assert "on the Dask cluster at" in "".join(said)
    assert trials(tmp_path / "cluster" / "trials.csv") == trials(tmp_path / "local" / "trials.csv")
    assert len(trials(tmp_path / "local" / "trials.csv")) == 4
    reported = [line for line in said if TRIAL.search(line)]
    assert len(reported) == 4, "".join(said)  # each trial reported once, reruns' repeats not


def test_a_cluster_that_does_not_answer_is_named(tmp_path):
    run = subprocess.run(
        teleop("experiment", "--cluster", f"tcp://127.0.0.1:{free_port()}", *STUDY,
               "--out", str(tmp_path / "x")),
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode != 0
    assert "no Dask scheduler answered" in run.stderr + run.stdout, run.stderr[-2000:]
