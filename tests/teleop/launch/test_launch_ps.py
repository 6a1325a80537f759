"""`teleop launch` of the one-machine spec, seen by `teleop ps`, `teleop spy --rate` and
zenoh-cli with our decoder plugin; then a decoder --takeover swaps the running decoder."""

import json
import re
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from tests.conftest import ROOT, free_port, teleop, wait_for

pytestmark = pytest.mark.realtime

SPEC = ROOT / "deploy" / "launch" / "one_machine.toml"
SERVICES = {"emg_source", "decoder", "mapper", "robot_bridge"}


def ps(endpoint: str) -> list[dict]:
    out = subprocess.run(
        teleop("ps", "--json", "--connect", endpoint), capture_output=True, text=True, timeout=30
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.mark.slow
def test_launch_ps_spy_zenoh_cli_and_takeover(tmp_path):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    spec = tmp_path / "one_machine.toml"
    spec.write_text(SPEC.read_text().replace("127.0.0.1:7447", f"127.0.0.1:{port}"))
    launch = subprocess.Popen(
        teleop("launch", str(spec)), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(launch.stdout), daemon=True)
    reader.start()
    newcomer = cli = None
    try:
        table = wait_for(
            lambda: (t := ps(endpoint)) and {r["service"] for r in t if r["pid"]} >= SERVICES and t,
            60,
            "all four services in teleop ps",
        )
        rows = {r["service"]: r for r in table}
        assert all(rows[s]["host"] == socket.gethostname() for s in SERVICES)
        assert rows["decoder"]["method"] == "glove" and rows["emg_source"]["out_hz"] > 50
        assert rows["router"]["method"] == endpoint and rows["router"]["info"]["sessions"] >= 5
        assert any(line.startswith("[local/decoder] ") for line in lines)

        spy = subprocess.run(
            teleop(
                "spy", "teleop/rig0/**", "--rate", "1", "--duration", "3.5", "--connect", endpoint
            ),
            capture_output=True,
            text=True,
            timeout=30,
        )
        emg = [line for line in spy.stdout.splitlines() if line.startswith("teleop/rig0/emg ")]
        assert len(emg) >= 2 and "EmgFrame" in emg[-1]
        rate = float(emg[-1].split()[2])
        assert 30 < rate < 130, emg  # 200 Hz, 2 samples per frame: 100/s, less when busy
        # the spy reports gaps in seq; a DROP hop may lose a few on a busy machine
        assert re.search(r"lost +\d+ +bad 0", emg[-1]), emg[-1]

        cli = subprocess.Popen(
            [
                str(Path(sys.executable).parent / "zenoh"),
                "--mode",
                "client",
                "--connect",
                endpoint,
                "--cfg",
                "scouting/multicast/enabled:false",
                "subscribe",
                "-k",
                "teleop/rig0/emg",
                "--decoder",
                "teleop",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        cli_lines: list[str] = []
        cli_reader = threading.Thread(target=lambda: cli_lines.extend(cli.stdout), daemon=True)
        cli_reader.start()
        wait_for(
            lambda: sum(line.startswith("{") for line in cli_lines) > 50,
            30,
            "50 EMG frames decoded by zenoh-cli",
        )
        cli.send_signal(signal.SIGINT)
        try:
            cli.wait(30)
        except subprocess.TimeoutExpired:  # zenoh-cli is not ours: do not let it hang the test
            cli.kill()
        cli_reader.join(5)
        frames = [json.loads(line) for line in cli_lines if line.startswith("{")]
        assert len(frames) > 50
        assert all(f["schema"] == "EmgFrame" and len(f["samples"]) == 2 for f in frames)

        old_pid = rows["decoder"]["pid"]
        newcomer = subprocess.Popen(
            teleop("run", "decoder", "--method", "glove", "--takeover", "--connect", endpoint),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        wait_for(
            lambda: any("local/decoder exited with 0" in line for line in lines),
            15,
            "the old decoder to exit",
        )

        def swapped():
            t = ps(endpoint)
            decoders = [r for r in t if r["service"] == "decoder"]
            return len(decoders) == 1 and decoders[0]["pid"] == newcomer.pid and decoders[0]

        row = wait_for(swapped, 15, "teleop ps to show only the new decoder")
        assert row["pid"] != old_pid and row["info"]["took_over_from"] != "-"
        assert wait_for(lambda: ps(endpoint), 10, "ps")  # the rest keeps running
        mapper = next(r for r in ps(endpoint) if r["service"] == "mapper")
        assert mapper["pid"] == rows["mapper"]["pid"] and mapper["in_hz"] > 20
    finally:
        if cli is not None and cli.poll() is None:
            cli.kill()
        if newcomer is not None:
            newcomer.send_signal(signal.SIGINT)
            newcomer.wait(15)
        launch.send_signal(signal.SIGINT)
        code = launch.wait(30)
        reader.join(5)
    assert code == 0, "".join(lines[-30:])
    assert any("stopping local/router" in line for line in lines)
