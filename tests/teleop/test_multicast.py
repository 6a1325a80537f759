"""Our default session opens no multicast scouting; a plain zenoh.Config() would.

Both run inside a network namespace made here (only its own loopback), so nothing leaves.
"""

import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROBE = """
import sys, time, argparse, zenoh
sys.path.insert(0, {root!r})
from tests.netcheck import zenoh_multicast_in_use
from common.session import add_session_args, build_config
ap = argparse.ArgumentParser(); add_session_args(ap)
ours = build_config(ap.parse_args(["--mode", "peer"]))
config = zenoh.Config() if sys.argv[1] == "plain" else ours
s = zenoh.open(config); time.sleep(1.0)
print(zenoh_multicast_in_use()); s.close()
"""


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which("ip"), reason="needs root and ip")
@pytest.mark.parametrize("which, expected", [("plain", "True"), ("ours", "False")])
def test_multicast_scouting_only_when_asked(which, expected):
    ns = f"tmc{uuid.uuid4().hex[:6]}"
    subprocess.run(["ip", "netns", "add", ns], check=True)
    try:
        subprocess.run(["ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up"], check=True)
        res = subprocess.run(
            ["ip", "netns", "exec", ns, sys.executable, "-c", PROBE.format(root=str(ROOT)), which],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert res.stdout.strip().splitlines()[-1] == expected, res.stderr
    finally:
        subprocess.run(["ip", "netns", "del", ns], check=False)
