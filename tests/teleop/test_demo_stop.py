"""`teleop demo` stops the processes it started when it is itself terminated."""

import subprocess
import threading

from tests.conftest import free_port, teleop, wait_for
from tests.teleop.test_pipeline import service_processes


def test_a_terminated_demo_stops_every_service_it_started(tmp_path):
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
    demo.terminate()
    assert demo.wait(30) != 0
    wait_for(lambda: not set.union(*service_processes(port).values()), 30, "no service left")
