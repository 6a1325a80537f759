"""Peer-to-peer with multicast scouting (deploy/zenoh/peer-multicast.json5), only ever inside
two network namespaces made here and joined by a veth link: the services find each other with
no router and no addresses."""

import json
import subprocess
from pathlib import Path

import pytest

from tests.conftest import teleop
from tests.netcheck import zenoh_multicast_in_use
from tests.netns import NetnsLab, netns_available

CONFIG = Path(__file__).resolve().parents[2] / "deploy" / "zenoh" / "peer-multicast.json5"


@pytest.mark.skipif(not netns_available(), reason="needs root, ip and unshare")
def test_peers_discover_each_other_by_multicast():
    with NetnsLab() as lab:
        lab.add("a")
        lab.add("b")
        lab.link("a", "10.77.3.1/24", "b", "10.77.3.2/24")
        for host in ("a", "b"):  # multicast goes out on the link
            lab.ip(host, "route", "add", "224.0.0.0/4", "dev", lab.link_end(host, 1))
        src = subprocess.Popen(
            lab.argv("a", teleop("run", "emg_source", "--config", str(CONFIG))),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            res = subprocess.run(
                lab.argv(
                    "b",
                    teleop(
                        "spy",
                        "teleop/rig0/emg",
                        "--config",
                        str(CONFIG),
                        "--count",
                        "5",
                        "--duration",
                        "30",
                    ),
                ),  # fmt: skip
                capture_output=True,
                text=True,
                timeout=60,
            )
            assert zenoh_multicast_in_use(lambda p: lab.read("a", p))
        finally:
            src.terminate()
            src.wait(15)
        frames = [json.loads(line) for line in res.stdout.splitlines()]
        assert len(frames) == 5 and frames[0]["schema"] == "EmgFrame", res.stderr
