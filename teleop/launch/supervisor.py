"""Supervise child processes: prefixed output, restart on failure with backoff, clean shutdown.

Each child runs in its own process group, so a Ctrl-C in the terminal reaches only the
supervisor, which then stops the children one by one in reverse start order (SIGINT, then
SIGKILL after a grace period). A child also gets SIGTERM from the kernel when the supervisor
dies without stopping it (``kill -9``): no service or router outlives the command that started
it.

Restarts: a child that exits with :data:`USAGE_ERROR` (2: its options are wrong) is not
restarted, since it would fail the same way. Any other failure is restarted after
``restart_delay_s``, doubling with each failure in a row up to ``max_restart_delay_s``; a run
that lasted ``stable_after_s`` resets the count. After ``max_restarts`` failures in a row the
supervisor gives up and says why (the exit code and the child's last line of output).
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from teleop.launch.processes import terminate_with_parent

PUMP_DRAIN_S = 5.0  # how long shutdown waits for an exited child's last output lines
USAGE_ERROR = 2  # argparse's exit code for bad options: restarting would fail the same way


@dataclass
class Program:
    label: str  # prefix of its output lines, e.g. "compute/decoder"
    argv: list[str]
    restart: str = "on-failure"  # "always", "never"
    log_file: Path | None = None


@dataclass
class _Running:
    program: Program
    proc: subprocess.Popen | None = None
    restarts: int = 0  # failures in a row (reset by a run of stable_after_s)
    due: float | None = None  # monotonic time of the next start
    started_s: float = 0.0  # monotonic time of the last start
    last_line: str = ""
    done: bool = False
    pump: threading.Thread | None = None
    log: IO[str] | None = field(default=None, repr=False)


class Supervisor:
    """Start ``programs``; ``poll()`` restarts the ones that exit, per their policy."""

    def __init__(
        self,
        programs: list[Program],
        max_restarts: int = 5,
        restart_delay_s: float = 0.5,
        out: Callable[[str], None] | None = None,
        grace_s: float = 8.0,
        max_restart_delay_s: float = 8.0,
        stable_after_s: float = 30.0,
    ) -> None:
        """``grace_s``: how long a child may take to stop after SIGINT before it is killed;
        delays in seconds (see the module's docstring for the backoff)."""
        self.children = [_Running(p) for p in programs]
        self.grace_s = grace_s
        self.max_restarts = max_restarts
        self.restart_delay_s = restart_delay_s
        self.max_restart_delay_s = max(max_restart_delay_s, restart_delay_s)
        self.stable_after_s = stable_after_s
        self._lock = threading.Lock()
        self._out = out or self._print

    @staticmethod
    def _print(line: str) -> None:
        sys.stdout.write(line + "\n")
        sys.stdout.flush()

    def say(self, label: str, text: str) -> None:
        with self._lock:
            self._out(f"[{label}] {text}")

    def start(self) -> None:
        for child in self.children:
            self._spawn(child)

    def _spawn(self, child: _Running) -> None:
        p = child.program
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        child.proc = subprocess.Popen(
            p.argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
            errors="replace",
            env=env,
            start_new_session=True,
            preexec_fn=terminate_with_parent,
        )
        child.due = None
        child.started_s = time.monotonic()
        if p.log_file is not None and child.log is None:
            p.log_file.parent.mkdir(parents=True, exist_ok=True)
            child.log = p.log_file.open("a")
        child.pump = threading.Thread(target=self._pump, args=(child, child.proc), daemon=True)
        child.pump.start()
        self.say("launch", f"started {p.label} (pid {child.proc.pid})")

    def _pump(self, child: _Running, proc: subprocess.Popen) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            line = line.rstrip("\n")
            if line.strip():
                child.last_line = line
            self.say(child.program.label, line)
            if child.log is not None:
                child.log.write(line + "\n")
                child.log.flush()

    def poll(self) -> None:
        """Restart children that exited, per policy and budget."""
        now = time.monotonic()
        for child in self.children:
            if child.done:
                continue
            if child.due is not None:
                if now >= child.due:
                    self._spawn(child)
                continue
            code = child.proc.poll() if child.proc else None
            if code is None:
                continue
            if child.pump is not None:
                child.pump.join(1.0)
            p = child.program
            if now - child.started_s >= self.stable_after_s:
                child.restarts = 0
            why = exit_reason(code)
            wanted = p.restart == "always" or (p.restart == "on-failure" and code != 0)
            if code == USAGE_ERROR and p.restart != "never":
                self.say("launch", f"{p.label} {why}: not restarting (its options are wrong; "
                                   f"it said: {child.last_line or '-'})")  # fmt: skip
                child.done = True
            elif not wanted:
                self.say("launch", f"{p.label} {why}")
                child.done = True
            elif child.restarts >= self.max_restarts:
                self.say("launch", f"{p.label} {why}; gave up after {child.restarts} restarts "
                                   f"in a row (it said: {child.last_line or '-'})")  # fmt: skip
                child.done = True
            else:
                delay = min(self.restart_delay_s * 2**child.restarts, self.max_restart_delay_s)
                child.restarts += 1
                child.due = now + delay
                self.say(
                    "launch",
                    f"{p.label} {why}; restart {child.restarts}/{self.max_restarts} in {delay:g} s",
                )

    def returncode(self, label: str) -> int | None:
        """Exit code of program ``label``'s last run; None while it runs or waits to restart."""
        child = self._child(label)
        if child.proc is None or child.due is not None:
            return None
        return child.proc.poll()

    def done(self, label: str) -> bool:
        """Whether program ``label`` exited for good (no restart due)."""
        return self._child(label).done

    def _child(self, label: str) -> _Running:
        for child in self.children:
            if child.program.label == label:
                return child
        raise KeyError(f"no program {label!r}")

    @property
    def finished(self) -> bool:
        return all(c.done for c in self.children)

    @property
    def failed(self) -> list[str]:
        return [
            c.program.label
            for c in self.children
            if c.done and c.proc is not None and c.proc.returncode not in (0, None)
        ]

    def run(self, stop: threading.Event, tick_s: float = 0.1) -> int:
        """Supervise until ``stop`` is set or every child is done; 1 if any failed for good."""
        self.start()
        while not stop.is_set() and not self.finished:
            self.poll()
            stop.wait(tick_s)
        self.shutdown()
        return 1 if self.failed else 0

    def shutdown(self) -> None:
        """Stop the live children one at a time, last started first: SIGINT, then SIGKILL if
        it has not exited after grace_s. So a router (started first) stops last, after every
        service has said goodbye through it."""
        live = [c for c in reversed(self.children) if c.proc is not None and c.proc.poll() is None]
        for child in live:
            self.say("launch", f"stopping {child.program.label}")
            _signal_group(child.proc, signal.SIGINT)
            try:
                child.proc.wait(self.grace_s)
            except subprocess.TimeoutExpired:
                self.say("launch", f"{child.program.label} did not stop: killed")
                _signal_group(child.proc, signal.SIGKILL)
                child.proc.wait()
        for child in self.children:  # the children have exited: their last lines follow
            if child.pump is not None:
                child.pump.join(PUMP_DRAIN_S)
            if child.log is not None:
                child.log.close()
                child.log = None


def _signal_group(proc: subprocess.Popen, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, sig)


def exit_reason(code: int) -> str:
    """``exited with 3`` or ``was killed by SIGKILL`` for a Popen return code."""
    if code < 0:
        with contextlib.suppress(ValueError):
            return f"was killed by {signal.Signals(-code).name}"
    return f"exited with {code}"
