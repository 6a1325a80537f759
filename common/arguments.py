"""The command-line parser every service and tool uses: argparse with one help style (defaults
printed once, required options marked, paragraphs kept) and errors on one line."""

from __future__ import annotations

import argparse
import re
import sys
import textwrap
from pathlib import Path
from typing import NoReturn


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Appends ``(default: X)`` to an option's help unless the help already says its default or
    there is none to say; appends ``(required)`` to a required option. Descriptions keep their
    paragraphs (blank lines) and indented lines; other lines are wrapped to the terminal."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.required and action.option_strings and "required" not in text:
            text += " (required)"
        if "default" in text or action.default in (None, False, argparse.SUPPRESS, [], ""):
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            return text + " (default: %(default)s)"
        return text

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        paragraphs = re.split(r"\n\s*\n", textwrap.dedent(text).strip())
        out = []
        for para in paragraphs:
            lines = para.splitlines()
            if any(line.startswith((" ", "\t", "*", "-")) for line in lines[1:]) or (
                lines and lines[0].startswith((" ", "*", "-"))
            ):
                out.append("\n".join(indent + line for line in lines))
            else:
                out.append(textwrap.fill(" ".join(lines), width, initial_indent=indent,
                                         subsequent_indent=indent))  # fmt: skip
        return "\n\n".join(out)


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` with :class:`HelpFormatter` and errors on one line,
    ``prog: error: what (see prog --help)``, exit code 2 (a usage error, which `teleop launch`
    does not restart)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)


def add_glove_args(ap: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--human`` (the glove's human hand model) and ``--calibration`` (an operator's
    calibration file), as every command that projects a glove into T reads them."""
    ap.add_argument("--human", default="human_cyberglove22", help="human hand model of the glove")
    ap.add_argument(
        "--calibration",
        type=Path,
        metavar="FILE",
        help="operator calibration (teleop calibrate) that projects the glove into T",
    )
