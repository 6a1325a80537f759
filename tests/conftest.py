"""Shared fixtures: a real `teleop router` on a free loopback port, client sessions, data."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from common.hand_model import load_hand
from common.session import client_config

ROOT = Path(__file__).resolve().parent.parent  # the checkout
DATA = ROOT / "tests" / "data"
LIBEMG = DATA / "libemg_myo"


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Files that hold slow tests run first, each file's tests together and in their order:
    two workers then start on the longest tests and end on short ones, instead of one idling
    while the other runs a late long test (a file's module fixtures are still set up once)."""
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout: float = 30.0, what=""):
    """Poll ``predicate`` until it returns something true, and return that; fail saying
    ``what`` (a text, or a callable giving one then) after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not (value := predicate()):
        if time.monotonic() > deadline:
            said = what() if callable(what) else what
            pytest.fail(f"timed out after {timeout:g} s waiting for {said or predicate}")
        time.sleep(0.05)
    return value


def teleop(*args: str) -> list[str]:
    return [sys.executable, "-m", "teleop.cli", *args]


@pytest.fixture
def router() -> Iterator[str]:
    """Endpoint of a freshly started `teleop router` on 127.0.0.1."""
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    proc = subprocess.Popen(teleop("router", "--listen", endpoint), stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 15
    while True:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        if time.monotonic() > deadline or proc.poll() is not None:
            proc.kill()
            pytest.fail("teleop router did not start")
        time.sleep(0.05)
    yield endpoint
    proc.terminate()
    proc.wait(10)


@pytest.fixture
def session(router: str) -> Iterator[zenoh.Session]:
    s = zenoh.open(client_config([router]))
    yield s
    s.close()


@pytest.fixture(scope="session")
def human():
    return load_hand("human")


@pytest.fixture(scope="session")
def libemg_dir() -> Path:
    """The LibEMG project's real Myo recordings (tests/data/libemg_myo, MIT licence)."""
    return LIBEMG


@pytest.fixture
def spawn(tmp_path):
    """Start `teleop ...` child processes (logs in tmp_path); all stopped at the end."""
    children: list[tuple[subprocess.Popen, Path]] = []

    def start(*args: str) -> subprocess.Popen:
        tag = "-".join(a for a in args[:2] if "/" not in a)
        log = tmp_path / f"{len(children)}-{tag}.log"
        proc = subprocess.Popen(teleop(*args), stdout=log.open("w"), stderr=subprocess.STDOUT)
        children.append((proc, log))
        return proc

    yield start
    for proc, _ in reversed(children):
        if proc.poll() is None:
            proc.terminate()
    for proc, log in children:
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            print(log.read_text())


@pytest.fixture
def small_disk(tmp_path) -> Iterator[Path]:
    """A 256 KiB tmpfs mounted for the test, to fill up (needs the right to mount: root)."""
    where = tmp_path / "disk"
    where.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(where)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    yield where
    subprocess.run(["umount", "-l", str(where)], check=True)


def _start(argv: list[str], log) -> subprocess.Popen:
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


@pytest.fixture
def dask_cluster(tmp_path):
    """A real Dask cluster on 127.0.0.1: a scheduler and two one-thread workers, each a
    process of its own; (the scheduler's address, the worker processes), all stopped
    afterwards."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{free_port()}"
    python = [sys.executable, "-m"]
    log = (tmp_path / "cluster.log").open("w")
    scheduler = _start([*python, "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                       "--port", address.rsplit(":", 1)[1], "--no-dashboard"], log)  # fmt: skip
    worker = [*python, "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
              "--no-dashboard"]  # fmt: skip
    workers = [
        _start([*worker, "--name", f"w{k}", "--local-directory", str(tmp_path / f"w{k}")], log)
        for k in (1, 2)
    ]
    try:
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        yield address, workers
    finally:
        for group in (workers, [scheduler]):  # the workers first: they say goodbye to the scheduler
            for p in group:
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGTERM)
            for p in group:
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
        log.close()
