"""`teleop launch SPEC [--host NAME]`: start the services a launch spec gives this host.

Each service runs as a supervised child process: its output is printed with a
``[host/service]`` prefix (and kept in ``--log-dir`` if given), it is restarted when it fails
(up to the spec's ``max_restarts``), and Ctrl-C stops all of them cleanly. Without --host, the
services of every host in the spec run here (everything on one machine). Specs: deploy/launch/.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import threading
from pathlib import Path

from common.arguments import ArgumentParser
from common.stop_signals import stop_on_signals
from teleop.launch.processes import teleop_argv
from teleop.launch.spec import LaunchSpec, LaunchSpecError, ServiceSpec, load_spec, plan
from teleop.launch.supervisor import Program, Supervisor


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop launch",
        description=__doc__,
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


def programs_of(
    items: list[tuple[str, ServiceSpec, list[str]]], log_dir: Path | None, prefix_host: bool = True
) -> list[Program]:
    """A supervised program per planned service (launch_spec.plan); logs in
    ``log_dir/host/label.log`` (or ``log_dir/label.log`` without ``prefix_host``)."""
    out = []
    for host, s, teleop_args in items:
        label = f"{host}/{s.label}" if prefix_host else s.label
        log = None if log_dir is None else log_dir / (f"{label}.log")
        out.append(Program(label, teleop_argv(*teleop_args), s.restart, log))
    return out


def local_supervisor(spec: LaunchSpec, log_dir: Path) -> Supervisor:
    """A quiet supervisor of every service of ``spec`` (logs in ``log_dir/<label>.log``, no
    restarts): how `teleop demo` and `teleop experiment` run their pipelines."""
    programs = programs_of(plan(spec), log_dir, prefix_host=False)
    return Supervisor(programs, spec.max_restarts, spec.restart_delay_s, out=lambda _: None,
                      max_restart_delay_s=spec.max_restart_delay_s)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        spec = load_spec(args.spec)
        items = plan(spec, args.host)
    except LaunchSpecError as exc:
        raise SystemExit(f"error: {exc}") from exc
    if not items:
        raise SystemExit(f"error: host {args.host!r} runs no services in {args.spec}")
    programs = programs_of(items, args.log_dir)
    if args.dry_run:
        for p in programs:
            print(f"{p.label}: teleop {shlex.join(p.argv[3:])}")
        return 0
    stop = threading.Event()
    stop_on_signals(stop.set)
    supervisor = Supervisor(
        programs,
        spec.max_restarts,
        spec.restart_delay_s,
        max_restart_delay_s=spec.max_restart_delay_s,
    )
    return supervisor.run(stop)


if __name__ == "__main__":
    sys.exit(main())
