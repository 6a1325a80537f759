"""Zenoh session set-up shared by all services and tools.

Default: client mode, connect to the router on ``tcp/127.0.0.1:7447``, multicast scouting off
(docs/architecture.md, zenoh). A ``--config`` file is a zenoh JSON5 config; flags given on the
command line override it. Multicast scouting stays off unless the config file turns it on
explicitly.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import zenoh

from common.keys import KeySpace

DEFAULT_ROUTER = "tcp/127.0.0.1:7447"
MODES = ("client", "peer", "router")
log = logging.getLogger(__name__)


def add_session_args(parser: argparse.ArgumentParser, default_mode: str = "client") -> None:
    """Add --mode --connect --listen --config --rig --prefix --connect-timeout."""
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
        metavar="ENDPOINT",
        help=f"endpoint to connect to, repeatable (default in client mode: {DEFAULT_ROUTER})",
    )
    g.add_argument(
        "--listen", action="append", metavar="ENDPOINT", help="endpoint to listen on, repeatable"
    )
    g.add_argument("--config", type=Path, metavar="FILE", help="zenoh JSON5 config file")
    g.add_argument("--rig", default="rig0", help="rig id in every key (default: rig0)")
    g.add_argument("--prefix", default="teleop", help="key prefix (default: teleop)")
    g.add_argument(
        "--connect-timeout",
        type=float,
        default=30.0,
        metavar="S",
        help="seconds to keep retrying when the router is not up yet (default: 30)",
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
            raise SystemExit(f"error: zenoh config file {args.config} is invalid: {exc}") from exc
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
    return config


def client_config(connect: list[str]) -> zenoh.Config:
    """A client-mode config that connects to ``connect``, multicast scouting off."""
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps(connect))
    config.insert_json5("scouting/multicast/enabled", "false")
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
                    f"error: cannot open a zenoh session: {exc}\n"
                    "Is the router running? Start one with `teleop router`, or pass --connect."
                ) from exc
            if not warned:
                log.warning("waiting for zenoh router (%s); retrying for %.0f s", exc, timeout_s)
                warned = True
            time.sleep(0.2)


def session_from_args(args: argparse.Namespace) -> zenoh.Session:
    return open_session(build_config(args), args.connect_timeout)
