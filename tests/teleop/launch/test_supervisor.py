"""The supervisor with real child processes: prefixed output, restarts, clean shutdown."""

import subprocess
import sys
import threading
import time
from pathlib import Path

from teleop.launch.supervisor import Program, Supervisor
from tests.conftest import wait_for


def python(code: str) -> list[str]:
    return [sys.executable, "-c", code]


def run_until(sup: Supervisor, cond, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    sup.start()
    while not cond() and time.monotonic() < deadline:
        sup.poll()
        time.sleep(0.05)


def test_fails_twice_then_runs_and_output_is_prefixed(tmp_path):
    counter = tmp_path / "n"
    code = (
        f"import pathlib, sys; p = pathlib.Path({str(counter)!r}); "
        "n = int(p.read_text()) if p.exists() else 0; p.write_text(str(n + 1)); "
        "print('attempt', n, flush=True); sys.exit(1 if n < 2 else 0)"
    )
    lines: list[str] = []
    sup = Supervisor([Program("h/flaky", python(code))], 5, 0.1, out=lines.append)
    run_until(sup, lambda: sup.finished)
    sup.shutdown()
    assert counter.read_text() == "3" and not sup.failed
    assert "[h/flaky] attempt 2" in lines
    assert any("restart 2/5" in line for line in lines)


def test_gives_up_after_max_restarts_and_never_policy(tmp_path):
    lines: list[str] = []
    sup = Supervisor(
        [
            Program("a", python("import sys; sys.exit(3)")),
            Program("b", python("import sys; sys.exit(4)"), restart="never"),
        ],
        max_restarts=2,
        restart_delay_s=0.05,
        out=lines.append,
    )
    run_until(sup, lambda: sup.finished)
    sup.shutdown()
    assert sup.failed == ["a", "b"]
    assert any("gave up after 2 restarts" in line for line in lines)
    assert sum("started a " in line for line in lines) == 3


def test_shutdown_stops_children_and_kills_stubborn_ones(tmp_path):
    # like every service, the polite child handles SIGINT itself: a child started from a
    # process that ignores SIGINT (a pytest-xdist worker, at times) would inherit the ignoring
    polite = python(
        "import signal, time\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "try:\n    print('ready', flush=True)\n    time.sleep(60)\n"
        "except KeyboardInterrupt:\n    print('bye', flush=True)"
    )
    stubborn = python(
        "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
        "print('ready', flush=True); time.sleep(60)"
    )
    lines: list[str] = []
    sup = Supervisor([Program("p", polite), Program("s", stubborn)], out=lines.append, grace_s=4)
    stop = threading.Event()
    t = threading.Thread(target=lambda: sup.run(stop))
    t.start()
    deadline = time.monotonic() + 10
    while not {"[p] ready", "[s] ready"} <= set(lines) and time.monotonic() < deadline:
        time.sleep(0.05)
    t0 = time.monotonic()
    stop.set()
    t.join(15)
    assert not t.is_alive() and time.monotonic() - t0 < 12
    killed = any("s did not stop: killed" in line for line in lines)
    assert "[p] bye" in lines and killed, "\n".join(lines)
    assert all(c.proc.poll() is not None for c in sup.children)


def test_a_usage_error_is_not_restarted_and_says_why():
    lines: list[str] = []
    code = "import sys; print('error: unknown option --bogus', flush=True); sys.exit(2)"
    sup = Supervisor([Program("h/bad", python(code))], 5, 0.05, out=lines.append)
    run_until(sup, lambda: sup.finished)
    sup.shutdown()
    assert sum("started h/bad " in line for line in lines) == 1
    assert any("exited with 2: not restarting" in line and "--bogus" in line for line in lines)
    assert sup.failed == ["h/bad"]


def test_restarts_back_off_and_giving_up_names_the_last_words():
    lines: list[str] = []
    code = "import os, signal; print('dying', flush=True); os.kill(os.getpid(), signal.SIGKILL)"
    sup = Supervisor(
        [Program("crashy", python(code))], 3, 0.05, out=lines.append, max_restart_delay_s=0.15
    )
    run_until(sup, lambda: sup.finished)
    sup.shutdown()
    delays = [line.rsplit(" in ", 1)[1] for line in lines if "restart " in line]
    assert delays == ["0.05 s", "0.1 s", "0.15 s"], lines
    assert any(
        "was killed by SIGKILL; gave up after 3 restarts in a row (it said: dying)" in line
        for line in lines
    ), lines


def test_children_stop_when_the_supervisor_is_killed(tmp_path):
    pid_file = tmp_path / "child.pid"
    child = (
        f"import os, time, pathlib; pathlib.Path({str(pid_file)!r})"
        ".write_text(str(os.getpid())); time.sleep(120)"
    )
    parent = (
        "import sys, threading\nfrom teleop.launch.supervisor import Program, Supervisor\n"
        f"Supervisor([Program('c', [sys.executable, '-c', {child!r}])]).run(threading.Event())"
    )
    proc = subprocess.Popen(python(parent), stdout=subprocess.DEVNULL)
    try:
        wait_for(lambda: pid_file.exists() and pid_file.read_text(), 30, "the child's pid")
        child_pid = int(pid_file.read_text())
    finally:
        proc.kill()  # SIGKILL: the supervisor cannot clean up
        proc.wait()
    wait_for(lambda: not _alive(child_pid), 10, "the child to stop with its supervisor")


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"
