"""The command line of `teleop demo`: its parser alone, importing nothing heavy, so that
`--help` and a wrong argument answer at once."""

from __future__ import annotations

import argparse
from pathlib import Path

from common.arguments import ArgumentParser
from common.method_registry import method_names

DESCRIPTION = """`teleop demo`: the whole pipeline on this machine, each service its own process.

1. records a synthetic training session for the method and trains it (each method's card names
   its session: the paper's 2-minute protocol for hybrid (Method 1, the default) and pca, the
   wrist MVC holds for matrone, the grasp poses relaxed and contracted for pose_force; glove
   needs no model);
2. starts a launch spec made for this machine (a router on 127.0.0.1, robot_bridge, mapper,
   decoder and the synthetic operator) under `teleop launch`'s supervisor;
3. the operator waits until the other services are alive, then grasps live over zenoh the way
   its method's card says to use it: hybrid reaches, spreads, contracts to close, lifts and
   holds; pca and glove close the hand on the object; matrone extends the wrist to open and
   flexes it to close; pose_force holds the power pose, contracting to keep the hand open and
   relaxing to close it;
4. writes summary.json and timeline.png into --out and exits 0 only if the object was lifted.

With --in-process, step 2 and 3 run in this one process instead: the same services' nodes on an
in-memory bus in simulated time (no router, no network), deterministic and faster than real time.
"""


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop demo",
        description=DESCRIPTION,
    )
    ap.add_argument("--out", type=Path, default=Path("demo_out"), help="output folder")
    ap.add_argument("--port", type=int, default=7447, help="router port on 127.0.0.1")
    ap.add_argument("--seed", type=int, default=1, help="training session seed (the grasp: +1)")
    ap.add_argument("--operator", type=int, default=0, help="synthetic operator id")
    ap.add_argument("--model", type=Path, help="use this model instead of training one")
    ap.add_argument(
        "--paper",
        action="store_true",
        help="train the model as the paper does (`teleop train --paper`)",
    )
    ap.add_argument(
        "--method",
        choices=method_names(),
        default="hybrid",
        help="decoder method; the operator grasps the way its card says to use it",
    )
    ap.add_argument("--rig", default="rig0", help="rig id in every key")
    ap.add_argument(
        "--in-process",
        action="store_true",
        help="run the services' nodes in this process on an in-memory bus, in simulated time",
    )
    return ap
