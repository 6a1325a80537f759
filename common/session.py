"""Zenoh session set-up shared by all services and tools.

Default: client mode, connect to the router on ``tcp/127.0.0.1:7447``, multicast scouting off
(docs/architecture.md, zenoh). A ``--config`` file is a zenoh JSON5 config; flags given on the
command line override it. Multicast scouting stays off unless the config file turns it on
explicitly. A lost router is retried every 0.25 s at first, then every second at most
(``connect/retry``, unless the config file sets it), so clients are back soon after a router
restarts. Endpoints are checked as they are parsed: one that can never be valid fails at once.
"""

from __future__ import annotations

import argparse
import ipaddress
import json
import logging
import re
import time
from pathlib import Path

import zenoh

from common.keys import KeySpace

DEFAULT_ROUTER = "tcp/127.0.0.1:7447"
MODES = ("client", "peer", "router")
TOOL_CONNECT_TIMEOUT_S = 5.0  # how long a tool (ps, spy, record) waits for a router
SERVICE_CONNECT_TIMEOUT_S = 30.0  # how long a service waits for one
RETRY = "{period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2}"
HOST_PORT_PROTOCOLS = ("tcp", "udp", "tls", "quic", "ws")
OTHER_PROTOCOLS = ("unixsock-stream", "unixpipe", "serial", "vsock")
log = logging.getLogger(__name__)


def endpoint(text: str) -> str:
    """An endpoint (``tcp/192.0.2.10:7447``, ``tls/[::1]:7447``, ``unixsock-stream/PATH``), or
    argparse.ArgumentTypeError saying what is wrong with it."""
    proto, sep, rest = text.partition("/")
    if not sep or not rest:
        raise argparse.ArgumentTypeError(
            f"endpoint {text!r} is not PROTOCOL/ADDRESS, e.g. tcp/127.0.0.1:7447"
        )
    if proto in OTHER_PROTOCOLS:
        return text
    if proto not in HOST_PORT_PROTOCOLS:
        known = ", ".join(HOST_PORT_PROTOCOLS + OTHER_PROTOCOLS)
        raise argparse.ArgumentTypeError(f"endpoint {text!r}: unknown protocol {proto!r} ({known})")
    address = rest.split("#", 1)[0].split("?", 1)[0]
    host, colon, port = address.rpartition(":")
    if not colon or not host:
        raise argparse.ArgumentTypeError(f"endpoint {text!r} has no HOST:PORT")
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise argparse.ArgumentTypeError(f"endpoint {text!r}: port {port!r} is not 0-65535")
    if host.startswith("["):
        try:
            ipaddress.IPv6Address(host.strip("[]"))
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"endpoint {text!r}: {exc}") from exc
    elif not re.fullmatch(r"[A-Za-z0-9._-]+", host):
        raise argparse.ArgumentTypeError(
            f"endpoint {text!r}: {host!r} is not a host name or address"
        )
    return text


def key_expression(text: str) -> str:
    """A valid zenoh key expression, or argparse.ArgumentTypeError saying why it is not."""
    try:
        zenoh.KeyExpr(text)
    except zenoh.ZError as exc:
        raise argparse.ArgumentTypeError(zenoh_error(exc)) from exc
    return text


def zenoh_error(exc: BaseException) -> str:
    """A zenoh error's message without the Rust source location zenoh appends to it."""
    text = str(exc)
    text = re.sub(r"\s+at\s+\S+\.rs:\d+\.?", "", text)
    match = re.fullmatch(r'Str\("(.*)"\)\.?', text.strip())
    return match.group(1) if match else text.strip()


def add_session_args(
    parser: argparse.ArgumentParser,
    default_mode: str = "client",
    connect_timeout_s: float = SERVICE_CONNECT_TIMEOUT_S,
) -> None:
    """Add --mode --connect --listen --config --rig --prefix --connect-timeout (default
    ``connect_timeout_s``: a tool waits less for a router than a service does)."""
    g = parser.add_argument_group("zenoh connection")
    g.add_argument(
        "--mode",
        choices=MODES,
        default=None,
        help=f"zenoh session mode (default: {default_mode}, or the --config file's)",
    )
    g.add_argument(
        "--connect",
        action="append",
        type=endpoint,
        metavar="ENDPOINT",
        help=f"endpoint to connect to, repeatable (default in client mode: {DEFAULT_ROUTER})",
    )
    g.add_argument(
        "--listen",
        action="append",
        type=endpoint,
        metavar="ENDPOINT",
        help="endpoint to listen on, repeatable",
    )
    g.add_argument("--config", type=Path, metavar="FILE", help="zenoh JSON5 config file")
    g.add_argument(
        "--user",
        metavar="NAME",
        help="log in to a router that checks users (deploy/zenoh/router-acl.json5) as NAME",
    )
    g.add_argument(
        "--password-file",
        type=Path,
        metavar="FILE",
        help="with --user: a file whose first line is the password (keep it readable by you only)",
    )
    g.add_argument("--rig", default="rig0", help="rig id in every key (default: rig0)")
    g.add_argument("--prefix", default="teleop", help="key prefix (default: teleop)")
    g.add_argument(
        "--connect-timeout",
        type=float,
        default=connect_timeout_s,
        metavar="S",
        help=f"seconds to keep retrying when the router is not up yet (default: "
        f"{connect_timeout_s:g})",
    )
    parser.set_defaults(_default_mode=default_mode)


def keyspace_from_args(args: argparse.Namespace) -> KeySpace:
    return KeySpace(prefix=args.prefix, rig=args.rig)


def build_config(args: argparse.Namespace) -> zenoh.Config:
    """Turn the parsed session flags into a zenoh Config (multicast scouting off by default)."""
    if args.config is not None:
        if not args.config.is_file():
            raise SystemExit(f"error: zenoh config file {args.config} does not exist")
        try:
            config = zenoh.Config.from_file(str(args.config))
        except zenoh.ZError as exc:
            raise SystemExit(
                f"error: zenoh config file {args.config} is invalid: {zenoh_error(exc)}"
            ) from exc
    else:
        config = zenoh.Config()
    mode = args.mode or (None if args.config else args._default_mode)
    if mode is not None:
        config.insert_json5("mode", json.dumps(mode))
    mode = json.loads(config.get_json("mode") or '"peer"')
    connect = args.connect
    if not connect and mode == "client" and not _config_has(config, "connect/endpoints"):
        connect = [DEFAULT_ROUTER]
    if connect:
        config.insert_json5("connect/endpoints", json.dumps(connect))
    if args.listen:
        config.insert_json5("listen/endpoints", json.dumps(args.listen))
    if json.loads(config.get_json("scouting/multicast/enabled")) is None:
        config.insert_json5("scouting/multicast/enabled", "false")
    if json.loads(config.get_json("connect/retry")) is None:
        config.insert_json5("connect/retry", RETRY)
    user, password_file = getattr(args, "user", None), getattr(args, "password_file", None)
    if (user is None) != (password_file is None):
        raise SystemExit("error: --user and --password-file come together")
    if user is not None:
        config.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
        config.insert_json5("transport/auth/usrpwd/password", json.dumps(_password(password_file)))
    return config


def _password(path: Path) -> str:
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise SystemExit(f"error: cannot read --password-file {path}: {exc.strerror}") from exc
    if not lines or not lines[0]:
        raise SystemExit(f"error: --password-file {path} is empty")
    return lines[0]


def client_config(connect: list[str]) -> zenoh.Config:
    """A client-mode config that connects to ``connect``, multicast scouting off."""
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps(connect))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/retry", RETRY)
    return config


def _config_has(config: zenoh.Config, key: str) -> bool:
    value = json.loads(config.get_json(key))
    return bool(value)


def open_session(config: zenoh.Config, timeout_s: float = 30.0) -> zenoh.Session:
    """Open a session, retrying while the router is unreachable for up to ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    warned = False
    while True:
        try:
            return zenoh.open(config)
        except zenoh.ZError as exc:
            if time.monotonic() >= deadline:
                raise SystemExit(
                    f"error: cannot open a zenoh session within {timeout_s:g} s: "
                    f"{zenoh_error(exc)}\n"
                    "Is the router running? Start one with `teleop router`, or pass --connect "
                    "(--connect-timeout S waits longer)."
                ) from exc
            if not warned:
                log.warning("waiting for zenoh router (%s); retrying for %.0f s",
                            zenoh_error(exc), timeout_s)  # fmt: skip
                warned = True
            time.sleep(0.2)


def session_from_args(args: argparse.Namespace) -> zenoh.Session:
    return open_session(build_config(args), args.connect_timeout)
