"""One command line: every command and service has the same help style (each option explained,
defaults said once, required options marked), `teleop --version`, `python -m teleop`, and
`teleop run --help` lists the services with a line each."""

import argparse
import importlib
import re
import socket
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from common.arguments import ArgumentParser, HelpFormatter
from teleop.cli import _MODULES, _PARSERS, SERVICES
from tests.conftest import teleop

PARSERS = {name: module for name, module in _MODULES.items()} | {
    f"run {s}": f"services.{s}.service" for s in SERVICES
}


@pytest.mark.parametrize("command", sorted(PARSERS))
def test_every_option_has_help_and_says_its_default_once(command):
    parser = importlib.import_module(PARSERS[command]).build_parser()
    assert parser.formatter_class is HelpFormatter
    text = parser.format_help()
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{command}: {action.option_strings or action.dest} has no help"
    for line in text.splitlines():
        assert len(re.findall(r"\(default", line)) <= 1, f"{command}: {line}"
    for action in parser._actions:
        if action.required and action.option_strings:
            assert "(required)" in HelpFormatter(command)._get_help_string(action)


def test_the_formatter_marks_required_options_and_appends_defaults_once():
    ap = ArgumentParser(prog="x")
    ap.add_argument("--model", required=True, help="model file")
    ap.add_argument("--rate", type=float, default=2.5, help="rate, Hz")
    ap.add_argument("--rig", default="rig0", help="rig id (default: rig0)")
    text = " ".join(ap.format_help().split())
    assert "--model MODEL model file (required)" in text
    assert "--rate RATE rate, Hz (default: 2.5)" in text
    assert text.count("(default: rig0)") == 1


def test_version_and_python_m_teleop():
    want = f"teleop {metadata.version('emg-subspace-teleop')}"
    script = str(Path(sys.executable).parent / "teleop")  # the installed console script
    for argv in ([script, "--version"], [sys.executable, "-m", "teleop", "--version"]):
        out = subprocess.run(argv, capture_output=True, text=True, timeout=60)
        assert out.returncode == 0 and out.stdout.strip() == want, (argv, out)


def test_run_help_lists_each_service_with_a_line():
    out = subprocess.run(
        [sys.executable, "-m", "teleop", "run", "--help"], capture_output=True, text=True
    )
    assert out.returncode == 0
    for name, text in SERVICES.items():
        assert re.search(rf"^\s+{name}\s+{re.escape(text)}$", out.stdout, re.M), out.stdout
    bare = subprocess.run([sys.executable, "-m", "teleop", "run"], capture_output=True, text=True)
    assert bare.returncode == 2 and "services:" in bare.stderr


def test_view_and_record_say_what_is_wrong():
    for argv, code, why in [
        (("view", "--port", "abc"), 2, "invalid int value: 'abc'"),
        (("record", "x.mcap", "--profile", "ros1"), 2, "invalid choice: 'ros1'"),
        (("view", "--snapshot", "view.jpg"), 2, "should end in .png"),
    ]:
        res = subprocess.run(teleop(*argv), capture_output=True, text=True, timeout=60)
        assert res.returncode == code and why in res.stderr, (argv, res.stderr)
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        res = subprocess.run(
            teleop("view", "--port", str(port)), capture_output=True, text=True, timeout=60
        )
    assert res.returncode == 1 and f"cannot serve on 127.0.0.1:{port}" in res.stderr
    assert "Traceback" not in res.stderr


PROBE = """
import sys
from teleop.cli import main
try:
    main(sys.argv[1:])
except SystemExit as stop:
    code = stop.code
heavy = sorted({m.split(".")[0] for m in sys.modules} & {"sklearn", "scipy", "numba"})
print("heavy:", ",".join(heavy))
sys.exit(code)
"""


@pytest.mark.parametrize("argument", ["--help", "--no-such-option"])
@pytest.mark.parametrize("command", sorted(_PARSERS))
def test_help_and_bad_arguments_answer_before_the_learning_code_loads(command, argument):
    """`teleop train|evaluate|demo|variance-check --help` (and a wrong option) is answered by
    their light parsers: scikit-learn, scipy and numba are never imported (bench/cli_help_time.py
    times every command)."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, command, argument], capture_output=True, text=True
    )
    assert done.returncode == (0 if argument == "--help" else 2), done.stderr
    assert done.stdout.strip().endswith("heavy:"), done.stdout[-300:]
    if argument == "--help":
        assert f"teleop {command}" in done.stdout
    else:
        assert f"teleop {command}: error:" in done.stderr
