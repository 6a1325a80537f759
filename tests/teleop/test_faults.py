"""Faults under `teleop launch` of the one-machine spec (real router, processes, pybullet):
each service killed with SIGKILL in turn while the robot is moving, then the router itself.
The others keep running, the supervisor restarts what died, the robot bridge holds while no
commands come, and traffic resumes (a restarted decoder within 2 s of coming up, everything
within 5 s of the router's restart)."""

import os
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest
import zenoh

from common.codec import decode_any
from common.keys import KeySpace
from common.session import client_config
from tests.conftest import free_port, teleop, wait_for
from tests.teleop.test_pipeline import service_processes

pytestmark = [pytest.mark.realtime, pytest.mark.slow]

SPEC = Path(__file__).resolve().parents[2] / "deploy" / "launch" / "one_machine.toml"
SERVICES = ("decoder", "mapper", "emg_source", "robot_bridge")


class Watch:
    """What the test sees of the rig: robot states, psi, the bridge's status, tokens (times
    monotonic, s)."""

    def __init__(self, session: zenoh.Session, keys: KeySpace) -> None:
        self.lock = threading.Lock()
        self.states: list[tuple[float, int]] = []  # (t, commands_applied)
        self.psi: list[float] = []
        self.bridge: list[tuple[float, str, int]] = []  # (t, info.robot, deadman_stops)
        self.tokens: list[tuple[float, str, str]] = []  # (t, kind, key)
        self._declared = [
            session.declare_subscriber(keys.state, self._on_state),
            session.declare_subscriber(keys.subspace, lambda _s: self._add(self.psi, self._t())),
            session.declare_subscriber(keys.status("robot_bridge"), self._on_bridge),
            session.liveliness().declare_subscriber(keys.alive_of(), self._on_token),
        ]

    @staticmethod
    def _t() -> float:
        return time.monotonic()

    def _add(self, where: list, item) -> None:
        with self.lock:
            where.append(item)

    def _on_state(self, sample: zenoh.Sample) -> None:
        msg = decode_any(bytes(sample.payload), str(sample.encoding))
        self._add(self.states, (self._t(), msg.commands_applied))

    def _on_bridge(self, sample: zenoh.Sample) -> None:
        st = decode_any(bytes(sample.payload), str(sample.encoding))
        robot = str(st.info.get("robot", ""))
        self._add(self.bridge, (self._t(), robot, st.counters.get("deadman_stops", 0)))

    def _on_token(self, sample: zenoh.Sample) -> None:
        self._add(self.tokens, (self._t(), str(sample.kind), str(sample.key_expr)))

    def commands_applied_since(self, t0: float) -> bool:
        """Whether the robot applied new commands in states that arrived after ``t0``."""
        with self.lock:
            after = [n for t, n in self.states if t > t0]
        return len(after) >= 2 and after[-1] > after[0]

    def moving(self) -> bool:
        return self.commands_applied_since(time.monotonic() - 0.5)

    def bridge_said(self, what: str, t0: float) -> bool:
        with self.lock:
            return any(t > t0 and robot == what for t, robot, _ in self.bridge)

    def deadman_stops(self, t0: float = float("inf")) -> int:
        """The bridge's deadman count in its last status before ``t0`` (default: the last)."""
        with self.lock:
            return max([n for t, _, n in self.bridge if t < t0], default=0)

    def token_up(self, service: str, t0: float) -> float | None:
        with self.lock:
            for t, kind, key in self.tokens:
                if t > t0 and "PUT" in kind and key.split("/")[-2] == service:
                    return t
        return None

    def first_psi_after(self, t0: float) -> float | None:
        with self.lock:
            return next((t for t in self.psi if t > t0), None)

    def close(self) -> None:
        for d in self._declared:
            d.undeclare()


@pytest.fixture
def launched(tmp_path):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    spec = tmp_path / "one_machine.toml"
    spec.write_text(SPEC.read_text().replace("127.0.0.1:7447", endpoint.split("/")[1]))
    launch = subprocess.Popen(
        teleop("launch", str(spec)), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(launch.stdout), daemon=True)
    reader.start()
    session = None
    try:
        wait_for(lambda: _port_open(port), 30, "the router")
        session = zenoh.open(client_config([endpoint]))
        watch = Watch(session, KeySpace())
        wait_for(watch.moving, 90, "the robot to apply commands")
        yield port, watch, lines
        watch.close()
    finally:
        if session is not None:
            session.close()
        launch.send_signal(signal.SIGINT)
        try:
            launch.wait(60)
        finally:
            reader.join(5)
    assert not any(set.union(*service_processes(port).values())), "a process outlived launch"


def _port_open(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def _pids(port: int) -> dict[str, int]:
    found = service_processes(port)
    assert all(len(found[s]) == 1 for s in (*SERVICES, "router")), found
    return {name: next(iter(pids)) for name, pids in found.items()}


def test_each_service_killed_mid_motion_is_restarted_while_the_robot_holds(launched):
    port, watch, lines = launched
    for service in SERVICES:
        back_s = kill_and_recover(port, watch, service)
        print(f"{service}: killed -> back up {back_s:.2f} s")
    assert sum("was killed by SIGKILL; restart 1/5" in line for line in lines) == len(SERVICES)


def kill_and_recover(port: int, watch: Watch, service: str) -> float:
    """SIGKILL ``service`` while the robot moves; check the rest and its return. Returns the
    time from the kill to its new liveliness token, s."""
    before = _pids(port)
    wait_for(watch.moving, 60, f"the robot to move before {service} is killed")
    t_kill = time.monotonic()
    stops = watch.deadman_stops(t_kill)
    os.kill(before[service], signal.SIGKILL)
    if service != "robot_bridge":  # no commands reach the bridge: it holds
        wait_for(lambda: watch.deadman_stops() > stops, 30, f"the bridge to hold ({service})")
    t_up = wait_for(lambda: watch.token_up(service, t_kill), 60, f"{service} restarted")
    after = _pids(port)
    assert after[service] != before[service]
    others = [s for s in after if s != service]
    assert [after[s] for s in others] == [before[s] for s in others], f"{service} took others"
    wait_for(lambda: watch.commands_applied_since(t_up), 60, f"motion after {service}")
    if service == "decoder":
        first = wait_for(lambda: watch.first_psi_after(t_up), 30, "the new decoder's psi")
        assert first - t_up <= 2.0, f"the restarted decoder took {first - t_up:.2f} s"
    if service != "robot_bridge":
        wait_for(lambda: watch.bridge_said("moving", t_up), 30, "the bridge to move again")
    return t_up - t_kill


def test_a_restarted_router_is_rejoined_by_every_service_within_5_s(launched):
    port, watch, lines = launched
    before = _pids(port)
    t_kill = time.monotonic()
    os.kill(before["router"], signal.SIGKILL)
    wait_for(lambda: not _port_open(port), 10, "the router to go")
    wait_for(lambda: _port_open(port), 30, "the supervisor to restart the router")
    t_router = time.monotonic()
    wait_for(lambda: watch.commands_applied_since(t_router), 30, "commands to flow again")
    resumed = next(t for t, _ in watch.states if t > t_router)
    assert resumed - t_router <= 5.0, f"traffic resumed {resumed - t_router:.2f} s after"
    after = _pids(port)
    assert after["router"] != before["router"]
    assert {s: after[s] for s in SERVICES} == {s: before[s] for s in SERVICES}, (
        "a service restarted"
    )
    print(f"router killed -> traffic again {resumed - t_kill:.2f} s ({resumed - t_router:.2f} s "
          "after the new router listened)")  # fmt: skip
