"""Every launch spec in deploy/launch/ is one `teleop launch` accepts for each of its hosts, and
every robot bridge in them has arguments the bridge accepts (the real rig's arm among them)."""

from __future__ import annotations

import shlex
import subprocess
from pathlib import Path

import pytest

from services.robot_bridge.device_service import _checked
from services.robot_bridge.service import build_parser
from teleop.launch.spec import load_spec
from tests.conftest import teleop

SPECS = sorted((Path(__file__).resolve().parents[2] / "deploy" / "launch").glob("*.toml"))


@pytest.mark.parametrize("spec", SPECS, ids=[s.stem for s in SPECS])
def test_each_host_of_each_spec_launches(spec):
    for host, part in load_spec(spec).hosts.items():
        done = subprocess.run(teleop("launch", str(spec), "--host", host, "--dry-run"),
                              capture_output=True, text=True, timeout=60)  # fmt: skip
        assert done.returncode == 0, done.stdout + done.stderr
        lines = [line for line in done.stdout.splitlines() if line.startswith(f"{host}/")]
        assert len(lines) == len(part.services), done.stdout
        for line in lines:
            argv = shlex.split(line.split(": ", 1)[1])
            if argv[:3] == ["teleop", "run", "robot_bridge"]:
                args = build_parser().parse_args(argv[3:])
                if args.backend != "pybullet":
                    _checked(args)
