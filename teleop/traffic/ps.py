"""`teleop ps`: the live services, from their liveliness tokens and 1 Hz heartbeats.

A service is listed when its liveliness token is up (it disappears the moment the process
ends, even when it crashes); its heartbeat (``<prefix>/<rig>/status/<service>``) adds host,
pid, method, uptime, message rates and rejected messages, and in NOTE what needs a look: a
problem the service reports (a decoder refusing the stream, a source whose stream the decoder
cannot take), a decoder advising a recalibration (the band no longer fits its model), what
the robot does (``holding: no commands``), why a service failed. Routers
are listed from their admin space (``@/<zid>/router``): host, pid, listening endpoints (in the
METHOD column).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time

import zenoh

from common.arguments import ArgumentParser
from common.codec import DecodeError, decode_as
from common.keys import KeySpace
from common.messages import Status
from common.session import TOOL_CONNECT_TIMEOUT_S, add_session_args, session_from_args

COLUMNS = (
    "service", "rig", "host", "pid", "method", "uptime_s", "in_hz", "out_hz", "rejected", "note",
)  # fmt: skip
NOTE_KEYS = ("failed", "problem", "recalibrate", "robot")  # the first a service's info holds


def parse_token(key: str) -> tuple[str, str, str] | None:
    """``<prefix>/<rig>/alive/<service>/<instance>`` -> (rig, service, instance)."""
    parts = key.split("/")
    if len(parts) < 5 or parts[-3] != "alive":
        return None
    return parts[-4], parts[-2], parts[-1]


def rows(tokens: list[tuple[str, str, str]], status: dict[tuple[str, str], Status]) -> list[dict]:
    """One row per live token, filled in from that instance's latest heartbeat if any."""
    out = []
    for rig, service, instance in sorted(set(tokens)):
        st = status.get((rig, instance))
        row = {"service": service, "rig": rig, "instance": instance}
        if st is None:
            row.update({c: None for c in COLUMNS if c not in row})
        else:
            info = st.info
            row.update(
                host=st.host,
                pid=st.pid,
                method=str(info.get("method") or info.get("source") or info.get("hand") or "-"),
                uptime_s=round(st.uptime_s, 1),
                in_hz=round(st.rates_hz.get("received", 0.0), 1),
                out_hz=round(st.rates_hz.get("published", 0.0), 1),
                rejected=st.counters.get("rejected", 0),
                note=next((str(info[k]) for k in NOTE_KEYS if info.get(k)), None),
                info=info,
                counters=st.counters,
            )
        out.append(row)
    return out


def router_row(payload: str) -> dict | None:
    """A row for a router from its admin space entry ``@/<zid>/router`` (JSON)."""
    try:
        data = json.loads(payload)
    except json.JSONDecodeError:
        return None
    meta = data.get("metadata") or {}
    sessions = data.get("sessions") or []
    return {
        "service": "router",
        "rig": "-",
        "instance": data.get("zid", "?"),
        "host": meta.get("host"),
        "pid": meta.get("pid"),
        "method": ",".join(data.get("locators") or []) or "-",
        "uptime_s": None,
        "in_hz": None,
        "out_hz": None,
        "rejected": None,
        "note": None,
        "info": {"sessions": len(sessions), "version": str(data.get("version", "")).split()[0]},
    }


def render(table: list[dict]) -> str:
    if not table:
        return "no live services (is the router reachable? right --prefix?)"
    cells = [[("-" if r.get(c) is None else str(r[c])) for c in COLUMNS] for r in table]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(COLUMNS)]
    lines = ["  ".join(c.upper().ljust(w) for c, w in zip(COLUMNS, widths, strict=True))]
    lines += ["  ".join(v.ljust(w) for v, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(lines)


class Census:
    """Keeps the latest heartbeat of every instance under ``prefix``."""

    def __init__(self, session: zenoh.Session, prefix: str) -> None:
        self.session, self.prefix = session, prefix
        self.keys = KeySpace(prefix)
        self.status: dict[tuple[str, str], Status] = {}
        self._lock = threading.Lock()
        self._sub = session.declare_subscriber(self.keys.of_every_rig("status/*"), self._on_status)

    def _on_status(self, sample: zenoh.Sample) -> None:
        try:
            st = decode_as(sample.payload.to_bytes(), Status)
        except DecodeError:
            return
        rig = str(sample.key_expr).split("/")[-3]
        with self._lock:
            self.status[(rig, st.instance)] = st

    def snapshot(self) -> list[dict]:
        replies = self.session.liveliness().get(self.keys.of_every_rig("alive/**"), timeout=2.0)
        tokens = [t for r in replies if r.ok is not None if (t := parse_token(str(r.ok.key_expr)))]
        routers = [
            row
            for r in self.session.get("@/*/router", timeout=1.0)
            if r.ok is not None and (row := router_row(r.ok.payload.to_string()))
        ]
        with self._lock:
            return sorted(routers, key=lambda r: r["instance"]) + rows(tokens, dict(self.status))

    def close(self) -> None:
        self._sub.undeclare()


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(prog="teleop ps", description=__doc__)
    ap.add_argument(
        "--wait", type=float, default=1.5, metavar="S", help="listen for heartbeats this long"
    )
    ap.add_argument(
        "--watch", type=float, nargs="?", const=2.0, metavar="S", help="refresh every S s"
    )
    ap.add_argument("--json", action="store_true", help="print the table as JSON")
    add_session_args(ap, connect_timeout_s=TOOL_CONNECT_TIMEOUT_S)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    session = session_from_args(args)
    census = Census(session, args.prefix)
    try:
        time.sleep(args.wait)
        while True:
            table = census.snapshot()
            if args.json:
                print(json.dumps(table), flush=True)
            else:
                if args.watch:
                    print("\033[2J\033[H", end="")
                print(render(table), flush=True)
            if not args.watch:
                break
            time.sleep(args.watch)
    except KeyboardInterrupt:
        pass
    finally:
        census.close()
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
