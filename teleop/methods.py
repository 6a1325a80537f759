"""`teleop methods`: the installed decoding methods, read from their cards."""

from __future__ import annotations

import argparse
import json
import sys

from common.arguments import ArgumentParser
from common.method_card import TARGETS
from common.method_registry import ENTRY_POINT_GROUP, method_card, method_names


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop methods",
        description="List the decoding methods installed (built-in and plugins registered in "
        f"the entry point group {ENTRY_POINT_GROUP}): what each decodes, what its training "
        "needs, and how an operator works the robot hand with it.",
    )
    ap.add_argument("--json", action="store_true", help="print the cards as JSON")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    cards = []
    for name in method_names():
        try:
            cards.append(method_card(name))
        except ValueError as exc:
            print(f"{name}: cannot load ({exc})", file=sys.stderr)
    if args.json:
        print(json.dumps([_as_dict(c) for c in cards], indent=2))
        return 0
    for c in cards:
        print(f"{c.name:<11} {c.title}: {c.summary}")
        print(f"{'':<11} decodes {c.input}; training needs {TARGETS[c.targets]}")
        if c.training_scenario:
            print(f"{'':<11} synthetic training: emg_source --scenario {c.training_scenario}")
        if c.instructions is not None:
            for action in ("open", "close", "release"):
                print(f"{'':<11} to {action} the robot hand: {c.instructions.text(action)}")
    return 0


def _as_dict(card) -> dict:
    out = dict(card.__dict__)
    if card.instructions is not None:
        out["instructions"] = {
            k: [list(step) for step in v] for k, v in card.instructions.__dict__.items()
        }
    return out


if __name__ == "__main__":
    sys.exit(main())
