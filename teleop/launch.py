"""`teleop launch SPEC [--host NAME]`: start the services a launch spec gives this host.

Each service runs as a supervised child process: its output is printed with a
``[host/service]`` prefix (and kept in ``--log-dir`` if given), it is restarted when it fails
(up to the spec's ``max_restarts``), and Ctrl-C stops all of them cleanly. Without --host, the
services of every host in the spec run here (everything on one machine). Specs: deploy/launch/.
"""

from __future__ import annotations

import argparse
import shlex
import signal
import sys
import threading
from pathlib import Path

from teleop.launch_spec import LaunchSpecError, load_spec, plan
from teleop.processes import teleop_argv
from teleop.supervisor import Program, Supervisor


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop launch",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "spec", type=Path, help="launch spec (TOML), e.g. deploy/launch/one_machine.toml"
    )
    ap.add_argument("--host", help="run only this host's services (default: every host's)")
    ap.add_argument(
        "--log-dir", type=Path, help="also write each service's output to DIR/host/service.log"
    )
    ap.add_argument("--dry-run", action="store_true", help="print the commands and exit")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        spec = load_spec(args.spec)
        items = plan(spec, args.host)
    except LaunchSpecError as exc:
        raise SystemExit(f"error: {exc}") from exc
    if not items:
        raise SystemExit(f"error: host {args.host!r} runs no services in {args.spec}")
    programs = [
        Program(
            f"{host}/{s.label}",
            teleop_argv(*teleop_args),
            s.restart,
            args.log_dir / host / f"{s.label}.log" if args.log_dir else None,
        )
        for host, s, teleop_args in items
    ]
    if args.dry_run:
        for p in programs:
            print(f"{p.label}: teleop {shlex.join(p.argv[3:])}")
        return 0
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    supervisor = Supervisor(programs, spec.max_restarts, spec.restart_delay_s)
    return supervisor.run(stop)


if __name__ == "__main__":
    sys.exit(main())
