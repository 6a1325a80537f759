"""How fast the one-machine pipeline recovers from a killed process, under `teleop launch`.

Run:  .venv/bin/python bench/fault_recovery.py [--repeats 3]
Starts deploy/launch/one_machine.toml on a free port, waits until the robot applies commands,
then per repeat kills (SIGKILL) each service in turn and the router, and prints per victim and
repeat the seconds from the kill to its new liveliness token (the supervisor's restart delay
and the process's start-up), to the first new psi (decoder) and to commands reaching the robot
again; for the router, from the new router listening to commands reaching the robot. The
repeats come within 30 s of each other, so the supervisor's delay doubles: 0.5, 1, 2 s.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import zenoh

from common.codec import decode_any
from common.keys import KeySpace
from common.session import client_config
from teleop.launch.processes import exit_on_sigterm, free_port, terminate_with_parent

SPEC = Path(__file__).resolve().parents[1] / "deploy" / "launch" / "one_machine.toml"
SERVICES = ("decoder", "mapper", "emg_source", "robot_bridge")


def _popen(argv: list[str], **kw) -> subprocess.Popen:
    """A child that gets SIGTERM when this benchmark dies, however it dies."""
    return subprocess.Popen(argv, preexec_fn=terminate_with_parent, **kw)


def port_open(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


class Events:
    """Arrival times (monotonic s) of robot states with new commands, psi and tokens."""

    def __init__(self, session: zenoh.Session) -> None:
        self.lock = threading.Lock()
        self.applied: list[tuple[float, int]] = []
        self.psi: list[float] = []
        self.tokens: list[tuple[float, str, int]] = []  # (t, service, pid)
        keys = KeySpace()
        session.declare_subscriber(keys.state, self._on_state)
        session.declare_subscriber(keys.subspace, lambda _s: self._add(self.psi, time.monotonic()))
        session.liveliness().declare_subscriber(keys.alive_of(), self._on_token)

    def _add(self, where: list, item) -> None:
        with self.lock:
            where.append(item)

    def _on_state(self, sample: zenoh.Sample) -> None:
        msg = decode_any(bytes(sample.payload), str(sample.encoding))
        self._add(self.applied, (time.monotonic(), msg.commands_applied))

    def _on_token(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            parts = str(sample.key_expr).split("/")
            pid = int(parts[-1].rsplit("-", 1)[-1])
            self._add(self.tokens, (time.monotonic(), parts[-2], pid))

    def wait(self, predicate, timeout_s: float = 60.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                value = predicate()
            if value:
                return value
            time.sleep(0.01)
        raise SystemExit("error: the pipeline did not recover within 60 s")

    def moving_after(self, t0: float) -> float | None:
        """When the first state after ``t0`` came that shows more commands than the one before."""
        after = [(t, n) for t, n in self.applied if t > t0]
        for (_, n0), (t1, n1) in zip(after, after[1:], strict=False):
            if n1 > n0:
                return t1
        return None


def newest_pid(events: Events, service: str) -> int:
    with events.lock:
        return max((t, pid) for t, name, pid in events.tokens if name == service)[1]


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    exit_on_sigterm()  # Ctrl-C or SIGTERM: the finally blocks stop the children
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    times: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as d:
        spec = Path(d) / "one_machine.toml"
        spec.write_text(SPEC.read_text().replace("127.0.0.1:7447", f"127.0.0.1:{port}"))
        launch = _popen(
            [sys.executable, "-m", "teleop.cli", "launch", str(spec)], stdout=subprocess.DEVNULL
        )
        try:
            while not port_open(port):
                time.sleep(0.05)
            session = zenoh.open(client_config([endpoint]))
            events = Events(session)
            events.wait(lambda: events.moving_after(0.0))
            for _ in range(args.repeats):
                for victim in (*SERVICES, "router"):
                    events.wait(lambda: events.moving_after(time.monotonic() - 0.5))
                    recover(victim, port, events, times)
            session.close()
        finally:
            launch.send_signal(signal.SIGINT)
            launch.wait(60)
    print(f"{'killed':<14}{'what':<34}" + "".join(f"{'#' + str(i + 1):>7}" for i in
                                                 range(args.repeats)) + "  (s)")  # fmt: skip
    for what, values in times.items():
        victim, _, measure = what.partition(": ")
        print(f"{victim:<14}{measure:<34}" + "".join(f"{v:7.2f}" for v in values))
    return 0


def recover(victim: str, port: int, events: Events, times: dict[str, list[float]]) -> None:
    """Kill ``victim`` and note how long each step of its recovery took."""

    def note(what: str, seconds: float) -> None:
        times.setdefault(f"{victim}: {what}", []).append(seconds)

    if victim == "router":
        pid = router_pid(port)
        t_kill = time.monotonic()
        os.kill(pid, signal.SIGKILL)
        while port_open(port):
            time.sleep(0.01)
        while not port_open(port):
            time.sleep(0.01)
        t_up = time.monotonic()
        t_moving = events.wait(lambda: events.moving_after(t_up))
        note("kill -> new router listening", t_up - t_kill)
        note("new router -> commands applied", t_moving - t_up)
        return
    pid = newest_pid(events, victim)
    t_kill = time.monotonic()
    os.kill(pid, signal.SIGKILL)
    t_up = events.wait(
        lambda: next((t for t, s, p in events.tokens if s == victim and t > t_kill), None)
    )
    note("kill -> new liveliness token", t_up - t_kill)
    if victim == "decoder":
        t_psi = events.wait(lambda: next((t for t in events.psi if t > t_up), None))
        note("new token -> first psi", t_psi - t_up)
    note("kill -> commands applied again", events.wait(lambda: events.moving_after(t_up)) - t_kill)


def router_pid(port: int) -> int:
    """The `teleop router` process listening on ``port`` (from /proc)."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            argv = Path(f"/proc/{entry}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        words = [a.decode(errors="replace") for a in argv]
        if "router" in words and any(w.endswith(f":{port}") for w in words):
            return int(entry)
    raise SystemExit(f"error: no router on port {port}")


if __name__ == "__main__":
    sys.exit(main())
