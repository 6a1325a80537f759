"""The zenoh config files in deploy/zenoh/: they parse, only the opt-in one multicasts, and the
TLS and user/password ones really secure a router and its clients (on loopback)."""

import json
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest
import zenoh

from tests.conftest import free_port, teleop

CONFIGS = Path(__file__).resolve().parents[2] / "deploy" / "zenoh"


@pytest.mark.parametrize("path", sorted(CONFIGS.glob("*.json5")), ids=lambda p: p.name)
def test_configs_parse_and_multicast_only_when_opted_in(path):
    config = zenoh.Config.from_file(str(path))
    multicast = json.loads(config.get_json("scouting/multicast/enabled"))
    assert multicast == (path.name == "peer-multicast.json5")


def copy_config(name: str, tmp: Path, replace: dict[str, str]) -> Path:
    text = (CONFIGS / name).read_text()
    for old, new in replace.items():
        assert old in text, (name, old)
        text = text.replace(old, new)
    out = tmp / name
    out.write_text(text)
    return out


def start_router(config: Path, endpoint: str, *args: str) -> subprocess.Popen:
    """`teleop router` with ``config`` on ``endpoint`` (and ``args``); its output lines gather
    in ``proc.lines`` (read as they come, so its log never fills the pipe)."""
    proc = subprocess.Popen(
        teleop("router", "--config", str(config), "--listen", endpoint, *args),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    proc.lines = []
    threading.Thread(target=lambda: proc.lines.extend(proc.stdout), daemon=True).start()
    port = int(endpoint.rsplit(":", 1)[1])
    deadline = time.monotonic() + 15
    while True:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return proc
        assert proc.poll() is None and time.monotonic() < deadline, proc.lines
        time.sleep(0.1)


def spy(config: Path, endpoint: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        teleop(
            "spy",
            "teleop/rig0/emg",
            "--count",
            "5",
            "--duration",
            "20",
            "--config",
            str(config),
            "--connect",
            endpoint,
            "--connect-timeout",
            "3",
        ),
        capture_output=True,
        text=True,
        timeout=60,
    )


def source(config: Path, endpoint: str) -> subprocess.Popen:
    return subprocess.Popen(
        teleop("run", "emg_source", "--config", str(config), "--connect", endpoint),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def stop(*procs: subprocess.Popen) -> None:
    for p in procs:
        p.terminate()
    try:
        for p in procs:
            p.wait(15)
    finally:  # a process that outlived its SIGTERM does not outlive the test
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait(5)


@pytest.fixture(scope="module")
def certificates(tmp_path_factory) -> Path:
    """A CA and a router certificate for localhost, made with openssl."""
    d = tmp_path_factory.mktemp("tls")

    def run(*args: str) -> None:
        subprocess.run(["openssl", *args], cwd=d, check=True, capture_output=True)

    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.crt",
        "-days", "2", "-subj", "/CN=teleop test CA")  # fmt: skip
    run("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "router.key", "-out", "router.csr",
        "-subj", "/CN=localhost")  # fmt: skip
    (d / "ext.cnf").write_text("subjectAltName=DNS:localhost\n")
    run("x509", "-req", "-in", "router.csr", "-CA", "ca.crt", "-CAkey", "ca.key",
        "-CAcreateserial", "-out", "router.crt", "-days", "2", "-extfile", "ext.cnf")  # fmt: skip
    return d


def test_tls_router_and_clients(certificates, tmp_path):
    paths = {"/etc/teleop/tls": str(certificates)}
    router_cfg = copy_config("router-tls.json5", tmp_path, paths)
    client_cfg = copy_config("client-tls.json5", tmp_path, paths)
    endpoint = f"tls/localhost:{free_port()}"
    router = start_router(router_cfg, endpoint)
    src = source(client_cfg, endpoint)
    try:
        res = spy(client_cfg, endpoint)
        frames = [json.loads(line) for line in res.stdout.splitlines()]
        assert len(frames) == 5 and all(f["schema"] == "EmgFrame" for f in frames), res.stderr
        plain = spy(CONFIGS / "client-remote.json5", f"tcp/localhost:{endpoint.rsplit(':')[-1]}")
        assert plain.returncode != 0 and "cannot open a zenoh session" in plain.stderr
    finally:
        stop(src, router)


def test_user_password_router_admits_only_known_users(tmp_path):
    users = tmp_path / "users.txt"
    users.write_text("robot:change-me\n")
    router_cfg = copy_config("router-auth.json5", tmp_path, {"/etc/teleop/users.txt": str(users)})
    client_cfg = copy_config("client-auth.json5", tmp_path, {})
    (tmp_path / "wrong").mkdir()
    wrong_cfg = copy_config("client-auth.json5", tmp_path / "wrong", {'"change-me"': '"guess"'})
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    router = start_router(router_cfg, endpoint)
    src = source(client_cfg, endpoint)
    try:
        res = spy(client_cfg, endpoint)
        assert len(res.stdout.splitlines()) == 5, res.stderr
        denied = spy(wrong_cfg, endpoint)
        assert denied.returncode != 0 and "cannot open a zenoh session" in denied.stderr
    finally:
        stop(src, router)
