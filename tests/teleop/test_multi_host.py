"""Three hosts in network namespaces (wearable, compute, robot) joined by veth links, each
running its part of deploy/launch/three_hosts.toml with `teleop launch --host`: the simulated
grasp succeeds across them, `teleop ps` names every service's host, and no namespace opens
zenoh multicast scouting."""

import json
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from tests.conftest import teleop
from tests.netcheck import zenoh_multicast_in_use
from tests.netns import NetnsLab, netns_available

pytestmark = pytest.mark.realtime

SPEC = Path(__file__).resolve().parents[2] / "deploy" / "launch" / "three_hosts.toml"
ROUTER = "tcp/127.0.0.1:7447"  # inside the compute namespace


class Running:
    """A child process whose output lines are collected as they come."""

    def __init__(self, argv: list[str], cwd: Path | None = None) -> None:
        self.proc = subprocess.Popen(
            argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        self.lines: list[str] = []
        self._reader = threading.Thread(target=lambda: self.lines.extend(self.proc.stdout))
        self._reader.start()

    def stop(self) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            code = self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = None
        self._reader.join(5)
        return code


def launch(lab: NetnsLab, host: str, cwd: Path) -> Running:
    """`teleop launch SPEC --host HOST` inside that host's namespace."""
    return Running(lab.argv(host, teleop("launch", str(SPEC), "--host", host)), cwd)


def in_compute(lab: NetnsLab, *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        lab.argv("compute", teleop(*args, "--connect", ROUTER)),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.mark.slow
@pytest.mark.skipif(not netns_available(), reason="needs root, ip and unshare")
def test_grasp_across_three_hosts(tmp_path):
    training = tmp_path / "training.mcap"
    small = ["--trees", "30", "--krr-max-samples", "800", "--set", "cv_folds=3"]
    for step in (
        ["run", "emg_source", "--scenario", "training", "--minutes", "1", "--offline",
         "--save", str(training)],
        ["train", str(training), "--out", str(tmp_path / "model.npz"), *small],
    ):  # fmt: skip
        res = subprocess.run(teleop(*step), capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stdout + res.stderr

    launched: list[Running] = []
    with NetnsLab() as lab:
        try:
            for host in ("wearable", "compute", "robot"):
                lab.add(host)
            lab.link("wearable", "10.77.1.1/24", "compute", "10.77.1.2/24")
            lab.link("compute", "10.77.2.2/24", "robot", "10.77.2.1/24")
            spy = Running(
                lab.argv(
                    "compute",
                    teleop(
                        "spy",
                        "teleop/rig0/state",
                        "--duration",
                        "90",
                        "--connect",
                        ROUTER,
                        "--connect-timeout",
                        "60",
                    ),  # it starts before the router
                )
            )
            launched.append(spy)
            # the wearable first: its source waits for the other hosts' services (--after)
            for host in ("wearable", "compute", "robot"):
                launched.append(launch(lab, host, tmp_path))
            wearable = launched[1]

            def hosts() -> dict[str, str]:
                res = in_compute(lab, "ps", "--json")
                table = json.loads(res.stdout) if res.returncode == 0 else []
                return {r["service"]: r["host"] for r in table if r["pid"]}

            deadline = time.monotonic() + 90
            while len(seen := hosts()) < 5:
                assert time.monotonic() < deadline and wearable.proc.poll() is None, (
                    seen,
                    "\n".join(line for x in launched for line in x.lines[-15:]),
                )
            assert seen == {
                "router": "compute",
                "emg_source": "wearable",
                "decoder": "compute",
                "mapper": "compute",
                "robot_bridge": "robot",
            }
            # the grasp scenario lasts 17.5 s; the wearable's launch ends with it
            assert wearable.proc.wait(90) == 0, "\n".join(wearable.lines)
            spy.stop()
            states = [json.loads(line) for line in spy.lines if line.startswith("{")]
            heights = [s["task"]["object_height_m"] for s in states if s.get("task")]
            lifted = [s["task"]["lifted"] for s in states if s.get("task")]
            assert len(states) > 500
            assert max(heights) - heights[0] > 0.05 and lifted[-1], (heights[0], max(heights))
            for host in ("wearable", "compute", "robot"):
                assert not zenoh_multicast_in_use(lambda p, h=host: lab.read(h, p)), host
        finally:
            codes = [x.stop() for x in launched]
    assert codes[2:] == [0, 0], [x.lines[-10:] for x in launched]  # compute, robot: clean
    assert not Path("/run/netns", f"t{lab.tag}-compute").exists()
