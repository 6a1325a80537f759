"""deploy/zenoh/router-acl.json5 on loopback: only emg_source's session may publish EMG and
only the mapper's commands; what others put there never arrives, while their heartbeats,
subscriptions and queries work. Also a real mapper logs in with --user/--password-file."""

from __future__ import annotations

import json
import threading

import zenoh

from common.codec import decode_any
from common.session import client_config
from tests.conftest import free_port, wait_for
from tests.deploy.test_zenoh_configs import copy_config, start_router, stop

USERS = ("emg_source", "decoder", "mapper", "robot_bridge", "operator", "observer")
N = 50


def login(endpoint: str, user: str) -> zenoh.Session:
    config = client_config([endpoint])
    config.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
    config.insert_json5("transport/auth/usrpwd/password", json.dumps(f"pw-{user}"))
    return zenoh.open(config)


def flush(session: zenoh.Session) -> None:
    """Wait until the router has handled everything this session sent before: a query on the
    same link comes back only after it."""
    list(session.get("@/*/router", timeout=10.0))


def test_only_the_source_publishes_emg_and_only_the_mapper_commands(tmp_path, spawn):
    users = tmp_path / "users.txt"
    users.write_text("".join(f"{u}:pw-{u}\n" for u in USERS))
    config = copy_config("router-acl.json5", tmp_path, {"/etc/teleop/users.txt": str(users)})
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    router = start_router(config, endpoint)
    sessions: list[zenoh.Session] = []
    try:
        sessions = [login(endpoint, u) for u in USERS]
        by = dict(zip(USERS, sessions, strict=True))
        got: dict[str, list[bytes]] = {"emg": [], "command": []}
        lock = threading.Lock()

        def on(topic):
            def callback(sample):
                with lock:
                    got[topic].append(bytes(sample.payload))

            return callback

        watch = login(endpoint, "observer")  # its own session: a session sees its own puts
        sessions.append(watch)
        subs = [watch.declare_subscriber(f"teleop/rig0/{t}", on(t)) for t in got]
        for pub, topic in (("emg_source", "emg"), ("mapper", "command")):
            probe = by[pub].declare_publisher(f"teleop/rig0/{topic}")
            wait_for(lambda p=probe: p.matching_status.matching, 10, "the subscriber's route")
        for intruder in ("observer", "decoder", "robot_bridge", "operator"):
            for i in range(N):
                by[intruder].put("teleop/rig0/emg", f"{intruder}-emg-{i}".encode())
                by[intruder].put("teleop/rig0/command", f"{intruder}-cmd-{i}".encode())
            flush(by[intruder])
        for i in range(N):
            by["emg_source"].put("teleop/rig0/emg", f"legit-emg-{i}".encode())
            by["mapper"].put("teleop/rig0/command", f"legit-cmd-{i}".encode())

        def arrived():
            with lock:
                return len(got["emg"]) >= N and len(got["command"]) >= N

        wait_for(arrived, 30, "the allowed puts")
        flush(by["emg_source"])
        flush(by["mapper"])
        with lock:
            assert got["emg"] == [f"legit-emg-{i}".encode() for i in range(N)]
            assert got["command"] == [f"legit-cmd-{i}".encode() for i in range(N)]
        for s in subs:
            s.undeclare()

        # a real service logs in with its own user: its heartbeat arrives, liveliness works
        password = tmp_path / "mapper.pw"
        password.write_text("pw-mapper\n")
        beats: list[str] = []

        def on_beat(sample):
            beats.append(decode_any(bytes(sample.payload), str(sample.encoding)).service)

        watch.declare_subscriber("teleop/rig0/status/mapper", on_beat)
        spawn("run", "mapper", "--user", "mapper", "--password-file", str(password),
              "--connect", endpoint)  # fmt: skip
        wait_for(lambda: beats, 30, "the mapper's heartbeat through the ACL")
        tokens = [r.ok for r in watch.liveliness().get("teleop/rig0/alive/**") if r.ok]
        assert any("/mapper/" in str(t.key_expr) for t in tokens)
    finally:
        for s in sessions:
            s.close()
        stop(router)
