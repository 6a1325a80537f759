"""`teleop router`: a zenoh router as a Python session (no zenohd binary is needed)."""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
import threading

import zenoh

from common.arguments import ArgumentParser
from common.session import add_session_args, build_config, zenoh_error
from common.stop_signals import stop_on_signals

DEFAULT_LISTEN = "tcp/127.0.0.1:7447"
LOG_FILTER = "zenoh=warn"  # its warnings: a TLS client refused ("invalid peer certificate" ...)
ACL_LOG_FILTER = "zenoh=warn,zenoh::net::routing::interceptor::access_control=trace"


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop router",
        description=(
            "Run a zenoh router that services connect to. Default: listen on "
            f"{DEFAULT_LISTEN} (this machine only), multicast scouting off. To serve other "
            "hosts, listen on a reachable address, e.g. --listen tcp/0.0.0.0:7447. Its admin "
            "space (@/<zid>/router: locators, sessions) is on, so `teleop ps` lists it."
        ),
    )
    add_session_args(ap, default_mode="router")
    ap.add_argument("--no-admin-space", action="store_true", help="turn the admin space off")
    ap.add_argument(
        "--log",
        default=LOG_FILTER,
        metavar="FILTER",
        help="what zenoh logs, in RUST_LOG's syntax (the RUST_LOG variable overrides it): by "
        "default its warnings, refused TLS clients among them; "
        f"'{ACL_LOG_FILTER}' adds every decision of the access rules (each message: for "
        "debugging a rule), a refusal as '... CertCommonName(gpu-box)+... is unauthorized to "
        "Put (ingress) on teleop/rig0/command'",
    )
    return ap


CLOSE_TIMEOUT_S = 5.0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if not args.listen and args.config is None:
        args.listen = [DEFAULT_LISTEN]
    if not sys.stdout.isatty():
        os.environ.setdefault("NO_COLOR", "1")  # plain lines in a log file
    zenoh.init_log_from_env_or(args.log)
    config = build_config(args)
    config.insert_json5("adminspace/enabled", json.dumps(not args.no_admin_space))
    config.insert_json5(
        "metadata",
        json.dumps({"teleop": "router", "host": socket.gethostname(), "pid": os.getpid()}),
    )
    try:
        session = zenoh.open(config)
    except zenoh.ZError as exc:
        raise SystemExit(
            f"error: cannot start the router: {zenoh_error(exc)}\n"
            "Is another router already listening there? Pick another --listen endpoint."
        ) from exc
    stop = threading.Event()
    stop_on_signals(stop.set)
    print(f"zenoh router {session.zid()} listening on {', '.join(args.listen or [])}", flush=True)
    while not stop.wait(0.2):  # a timed wait: the main thread wakes for the signal handler
        pass
    # closing, and the interpreter's exit after it, can hang on a link whose peer vanished
    # mid-handshake (seen with TLS): give the close CLOSE_TIMEOUT_S, then leave at once, as a
    # stop signal asks; a router has nothing else to clean up
    closer = threading.Thread(target=session.close, daemon=True)
    closer.start()
    closer.join(CLOSE_TIMEOUT_S)
    if closer.is_alive():
        print(f"the zenoh session did not close within {CLOSE_TIMEOUT_S:g} s", flush=True)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
