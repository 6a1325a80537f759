"""The whole pipeline as a user runs it: `teleop demo`, one process per service, over zenoh."""

import json
import os
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest

from tests.conftest import free_port, teleop
from tests.netcheck import zenoh_multicast_in_use

# the demos with everything attached (this spy, test_view's view, recorder and client) take
# turns: side by side on 2 cores the bridge misses half of its control ticks
pytestmark = [pytest.mark.realtime, pytest.mark.xdist_group("full_demo")]

SERVICES = ("emg_source", "decoder", "mapper", "robot_bridge")


def service_processes(port: int) -> dict[str, set[int]]:
    """The demo's processes: those whose arguments name its router port."""
    found: dict[str, set[int]] = {name: set() for name in (*SERVICES, "router")}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        words = [a.decode(errors="replace") for a in argv]
        if "teleop.cli" not in words or not any(w.endswith(f":{port}") for w in words):
            continue
        if "router" in words:
            found["router"].add(int(pid))
        for name in SERVICES:
            if "run" in words and name in words:
                found[name].add(int(pid))
    return found


@pytest.mark.slow
def test_demo_grasps_and_spy_decodes_every_message_type(tmp_path):
    port = free_port()
    out = tmp_path / "demo"
    demo = subprocess.Popen(
        teleop("demo", "--out", str(out), "--port", str(port)),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 150
    while True:  # the router starts after training
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        assert demo.poll() is None and time.monotonic() < deadline, demo.stdout.read()
        time.sleep(0.2)
    spy = subprocess.Popen(
        teleop("spy", "teleop/**", "--connect", f"tcp/127.0.0.1:{port}", "--duration", "30"),
        stdout=subprocess.PIPE,
        text=True,
    )
    spy_lines: list[str] = []  # read as they come: a full pipe would stall the spy
    reader = threading.Thread(target=lambda: spy_lines.extend(spy.stdout))
    reader.start()
    seen: dict[str, set[int]] = {}
    multicast = False
    while demo.poll() is None and time.monotonic() < deadline + 60:
        for name, pids in service_processes(port).items():
            seen.setdefault(name, set()).update(pids)
        multicast |= zenoh_multicast_in_use()
        time.sleep(0.5)
    demo_out = demo.communicate(timeout=60)[0]
    spy.wait(60)
    reader.join(10)
    spy_out = "".join(spy_lines)
    assert demo.returncode == 0, demo_out
    assert "SUCCESS" in demo_out
    assert not multicast, "a process opened zenoh multicast scouting"

    # one process per service, each its own pid
    pids = [seen[name] for name in (*SERVICES, "router")]
    assert all(len(p) == 1 for p in pids), seen
    assert len(set.union(*pids)) == 5

    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["object_lift_m"] > 0.05
    frames = summary["frames"]
    # live hops publish with congestion control DROP (real time first) and the demo counts what
    # its own subscriber sees: on a machine that other jobs keep busy some go missing (5 % with
    # a CPU hog on each core); lossless delivery is tested with --congestion block elsewhere
    assert frames["published"] >= 1500
    assert abs(frames["decoded"] - frames["published"]) <= 0.1 * frames["published"]
    assert abs(frames["commands"] - frames["decoded"]) <= 0.1 * frames["decoded"]
    # the bridge supersedes commands it has no tick for when the machine is busy
    assert frames["applied"] > 0.5 * frames["commands"]
    least = {"input_to_decoder": 1000, "decoder_to_mapper": 1000, "mapper_to_bridge": 1000}
    least["source_to_applied"] = 0.5 * frames["commands"]  # as many as were applied, above
    for hop, n in least.items():
        assert summary["latency_ms"][hop]["count"] > n, (hop, summary["latency_ms"][hop], frames)
        assert 0 < summary["latency_ms"][hop]["p50_ms"] <= summary["latency_ms"][hop]["p99_ms"]
    assert summary["decoder_compute_ms"]["p50_ms"] > 0
    assert all(v == 0 for v in summary["rejected"].values())
    assert (out / "timeline.png").stat().st_size > 10_000
    assert summary["demo_wall_time_s"] < 180

    schemas = {json.loads(line).get("schema") for line in spy_out.splitlines()}
    assert {
        "EmgFrame",
        "GloveFrame",
        "TrackerPose",
        "SubspacePoint",
        "HandCommand",
        "RobotState",
        "Status",
    } <= schemas
