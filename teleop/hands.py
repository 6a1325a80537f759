"""`teleop hands`: the available hand models with DOF, per-axis ranges and mapping slopes."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from common.arguments import ArgumentParser
from common.hand_model import AXES, HandModelError, available_hands, load_hand
from common.subspace import SubspaceMap


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop hands",
        description=(
            "List the bundled hand models (or the given files): kind, DOF, the range of each "
            "axis of T in radians, and for robot hands the slope R_robot / R_human that maps "
            "the human model's range onto the robot's."
        ),
    )
    ap.add_argument("models", nargs="*", help="hand names or model files (default: all bundled)")
    ap.add_argument("--human", default="human_cyberglove22", help="human model for the slopes")
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    return ap


def describe(name_or_path: str, human: SubspaceMap) -> dict:
    model = load_hand(name_or_path)
    sm = SubspaceMap.for_hand(model)
    row = {
        "name": model.name,
        "kind": model.kind,
        "dof": model.dof,
        "ranges_rad": dict(zip(AXES, sm.ranges_rad.round(4).tolist(), strict=True)),
        "unused_axes": [a for a, r in zip(AXES, sm.ranges_rad, strict=True) if r == 0],
    }
    if model.kind == "robot":
        slope = sm.ranges_rad / human.ranges_rad
        row["slopes"] = dict(zip(AXES, slope.round(4).tolist(), strict=True))
    return row


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        human = SubspaceMap.for_hand(load_hand(args.human))
        names = args.models or sorted({p.stem for p in available_hands().values()})
        rows = [describe(n, human) for n in names]
    except (HandModelError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    if args.json:
        print(
            json.dumps(
                {"units": "rad", "slopes_against": human.model.name, "hands": rows}, indent=2
            )
        )
        return 0
    print(
        f"{'model':<20} {'kind':<6} {'DOF':>3}  {'range (rad): spread':>20} {'size':>7} {'curl':>7}"
        f"   {'slope: spread':>13} {'size':>6} {'curl':>6}"
    )
    for r in rows:
        rng = " ".join(f"{v:7.3f}" for v in r["ranges_rad"].values())
        slope = " ".join(f"{v:6.2f}" for v in r["slopes"].values()) if "slopes" in r else "-"
        print(f"{r['name']:<20} {r['kind']:<6} {r['dof']:>3}  {rng:>36}   {slope:>27}")
    print(
        f"Ranges in radians; a range of 0 marks an axis the hand does not use. Slope = robot "
        f"range / {human.model.name} range ({np.degrees(1):.2f} deg per rad)."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
