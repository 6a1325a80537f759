"""`teleop demo` stops the processes it started when it is itself terminated, interrupted or
killed outright (its children get SIGTERM from the kernel when it dies: no orphaned router)."""

import signal
import subprocess
import threading

import pytest

from tests.conftest import free_port, teleop, wait_for
from tests.teleop.test_pipeline import service_processes


@pytest.mark.parametrize(
    "sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL], ids=lambda s: s.name
)
def test_a_stopped_demo_stops_every_service_it_started(tmp_path, sig):
    port = free_port()
    demo = subprocess.Popen(
        teleop("demo", "--method", "glove", "--out", str(tmp_path), "--port", str(port)),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(demo.stdout), daemon=True)
    reader.start()
    wait_for(lambda: any("[4/4]" in line for line in lines), 90, "the operator to start")
    started = set.union(*service_processes(port).values())
    assert len(started) == 5
    demo.send_signal(sig)
    assert demo.wait(30) != 0

    def left() -> dict:
        return {k: v for k, v in service_processes(port).items() if v}

    wait_for(lambda: not left(), 30, lambda: f"no service left (still running: {left()})")
