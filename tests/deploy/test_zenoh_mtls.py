"""Certificates as identities (deploy/tls/make-lab-certs.sh, deploy/zenoh/router-mtls.json5 and
client-mtls.json5) on loopback: only machines with a certificate of the lab's CA get in; each
puts only what its certificate's name is granted; the router logs every refusal."""

from __future__ import annotations

import json
import subprocess
import threading
from pathlib import Path

import pytest
import zenoh

from teleop.launch.router import ACL_LOG_FILTER
from tests.conftest import free_port, wait_for
from tests.deploy.test_zenoh_configs import CONFIGS, copy_config, start_router, stop

SCRIPT = CONFIGS.parent / "tls" / "make-lab-certs.sh"
HOSTS = ("armband-laptop", "gpu-box", "robot-pc", "viewer", "visitor")  # the last two: no rights


@pytest.fixture(scope="module")
def lab(tmp_path_factory) -> dict[str, Path]:
    """The lab's certificates, and another CA's certificate for the GPU box's name."""
    ours, theirs = tmp_path_factory.mktemp("lab"), tmp_path_factory.mktemp("elsewhere")
    for out, hosts in ((ours, HOSTS), (theirs, ("gpu-box",))):
        subprocess.run(
            [str(SCRIPT), str(out), "localhost", *hosts], check=True, capture_output=True
        )
    return {"ours": ours, "theirs": theirs}


def machine(endpoint: str, ca: Path, certs: Path | None, host: str) -> zenoh.Config:
    """A client as client-mtls.json5 configures it: the lab's CA, and ``host``'s pair from
    ``certs`` (None: no certificate of its own)."""
    config = zenoh.Config.from_file(str(CONFIGS / "client-mtls.json5"))
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("connect/timeout_ms", "3000")
    tls = "transport/link/tls"
    config.insert_json5(f"{tls}/root_ca_certificate", json.dumps(str(ca / "ca.crt")))
    for key, suffix in (("connect_private_key", "key"), ("connect_certificate", "crt")):
        path = "null" if certs is None else json.dumps(str(certs / f"{host}.{suffix}"))
        config.insert_json5(f"{tls}/{key}", path)
    return config


def test_only_the_labs_machines_get_in_and_each_puts_only_what_its_name_may(lab, tmp_path):
    ours = lab["ours"]
    config = copy_config(
        "router-mtls.json5",
        tmp_path,
        {"router.lab.example": "localhost", "/etc/teleop/tls": str(ours)},
    )
    endpoint = f"tls/localhost:{free_port()}"
    router = start_router(config, endpoint, "--log", ACL_LOG_FILTER)
    sessions: list[zenoh.Session] = []
    try:
        by = {h: zenoh.open(machine(endpoint, ours, ours, h)) for h in HOSTS}
        sessions += by.values()
        got: list[str] = []
        lock = threading.Lock()

        def on(sample) -> None:
            with lock:
                got.append(f"{sample.key_expr}={sample.payload.to_bytes().decode()}")

        sub = by["viewer"].declare_subscriber("teleop/rig0/**", on)  # a session sees its own puts
        for host, key in (("gpu-box", "subspace"), ("robot-pc", "command")):
            probe = by[host].declare_publisher(f"teleop/rig0/{key}")
            wait_for(lambda p=probe: p.matching_status.matching, 10, "the subscriber's route")
        puts = [("gpu-box", "subspace"), ("gpu-box", "command"), ("visitor", "command"),
                ("armband-laptop", "subspace"), ("armband-laptop", "emg"),
                ("robot-pc", "command")]  # fmt: skip
        for host, key in puts:
            by[host].put(f"teleop/rig0/{key}", host)
        allowed = {"teleop/rig0/subspace=gpu-box", "teleop/rig0/emg=armband-laptop",
                   "teleop/rig0/command=robot-pc"}  # fmt: skip
        wait_for(lambda: allowed <= set(got), 10, lambda: got)
        for host in ("gpu-box", "robot-pc"):  # what they put after the refused ones arrived
            by[host].put("teleop/rig0/status/x", "flush")
        wait_for(lambda: sum(g.endswith("flush") for g in got) == 2, 10, lambda: got)
        assert set(got) - {"teleop/rig0/status/x=flush"} == allowed, got
        sub.undeclare()

        for certs in (None, lab["theirs"]):  # no certificate; another CA's
            with pytest.raises(zenoh.ZError):
                sessions.append(zenoh.open(machine(endpoint, ours, certs, "gpu-box")))
    finally:
        for s in sessions:
            s.close()
        stop(router)
    log = "".join(router.lines)
    tls_refusals = [line for line in router.lines if "WARN" in line and "zenoh_link_tls" in line]
    assert len(tls_refusals) >= 2, log  # no certificate ("peer sent no certificates" or "tls
    # handshake eof"), another CA's ("invalid peer certificate")
    assert "invalid peer certificate" in log, log
    for host, key in (
        ("gpu-box", "command"),
        ("visitor", "command"),
        ("armband-laptop", "subspace"),
    ):
        assert any(
            f"CertCommonName({host})+Transport(Tls)" in line
            and f"is unauthorized to Put (ingress) on teleop/rig0/{key}" in line
            for line in router.lines
        ), (host, key)
