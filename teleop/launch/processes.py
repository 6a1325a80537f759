"""Start `teleop` commands as child processes with their logs in files, and stop them cleanly."""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path


def teleop_argv(*args: str) -> list[str]:
    """The argv that runs ``teleop <args>`` with this interpreter."""
    return [sys.executable, "-m", "teleop.cli", *args]


class Child:
    """One child process; stdout and stderr go to ``log``."""

    def __init__(self, name: str, argv: list[str], log: Path) -> None:
        self.name = name
        self.log = log
        log.parent.mkdir(parents=True, exist_ok=True)
        self._fh = log.open("wb")
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            argv,
            stdout=self._fh,
            stderr=subprocess.STDOUT,
            env=env,
            preexec_fn=terminate_with_parent,
        )

    def alive(self) -> bool:
        return self.proc.poll() is None

    def wait(self, timeout: float) -> int | None:
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, timeout: float = 5.0) -> int:
        """SIGINT, then SIGKILL after ``timeout`` seconds. Returns the exit code."""
        if self.alive():
            self.proc.send_signal(signal.SIGINT)
            if self.wait(timeout) is None:
                self.proc.kill()
                self.proc.wait()
        self._fh.close()
        return self.proc.returncode

    def tail(self, lines: int = 15) -> str:
        text = self.log.read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])


def exit_on_sigterm() -> None:
    """Turn the first SIGTERM or SIGINT into SystemExit in the main thread, so ``finally``
    blocks stop the children of a command that is terminated; later signals are ignored, so
    a second Ctrl-C cannot cut that clean-up short (it is bounded: children that do not stop
    are killed after a grace period)."""

    def terminate(signum: int, _frame: object) -> None:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, terminate)
    signal.signal(signal.SIGINT, terminate)


def run_step(what: str, argv: list[str], log: Path, timeout_s: float) -> None:
    """Run a one-shot command (a training session, a fit) to its end, its output in ``log``;
    SystemExit saying what failed, with the log's tail, when it fails or overruns."""
    child = Child(what, argv, log)
    try:
        code = child.wait(timeout_s)
    finally:
        child.stop()
    if code != 0:
        raise SystemExit(f"error: {what} failed (exit {code}); log {log}:\n{child.tail()}")


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port on ``host`` that nothing listens on now."""
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def port_free(host: str, port: int) -> bool:
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True


def wait_for_port(host: str, port: int, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with socket.socket() as s:
            s.settimeout(0.2)
            if s.connect_ex((host, port)) == 0:
                return True
        time.sleep(0.05)
    return False


_PR_SET_PDEATHSIG = 1


def terminate_with_parent() -> None:
    """In a child before exec (Linux): get SIGTERM when the parent dies. Elsewhere nothing."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
