"""The command line of `teleop variance-check`: its parser alone, importing nothing heavy, so that
`--help` and a wrong argument answer at once."""

from __future__ import annotations

import argparse
from pathlib import Path

from common.arguments import ArgumentParser
from common.recording_files import add_reading_args

DESCRIPTION = """`teleop variance-check`: does Method 3 (Matrone) suit this armband placement?

The paper's check: project a recording's EMG onto Matrone's axes C1 (wrist flexion/extension)
and C2 (abduction/adduction) and compare the variance along each axis at rest, during
flexion/extension and during abduction/adduction. An axis that does not vary more during its
own motion than during the other one does not follow that motion, and the method will not work.
"""


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop variance-check",
        description=DESCRIPTION
        + "\nThe recording needs rest (label normal or rest) and labelled wrist motions: e.g. "
        "`teleop collect --gestures flexion,extension,abduction,adduction` or the synthetic "
        "`--scenario wrist`.",
    )
    ap.add_argument("recording", type=Path, help=".mcap recording, CSV folder or .mat")
    ap.add_argument(
        "--model",
        type=Path,
        help="a matrone model (teleop train --method matrone); default: calibrate on the "
        "recording's own MVC holds",
    )
    add_reading_args(ap)
    ap.add_argument("--json", type=Path, metavar="OUT", help="also write the table as JSON")
    return ap
