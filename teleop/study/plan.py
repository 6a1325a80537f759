"""Which sessions a pick-and-place study runs, in which order. Pure: no I/O.

Each operator uses every method once, on all the objects, one method after the other; the order
of the methods is shuffled per operator, as in the paper's study.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STUDY_HUMAN = "human_cyberglove22"  # the hand model of the simulated operators' glove
# the rig's arms (services/robot_bridge/sim/node.py ARMS), the study's default first
ARM_TITLES = {"sawyer": "Rethink Sawyer (the paper's)", "iiwa": "KUKA LBR iiwa"}
STUDY_ARMS = tuple(ARM_TITLES)


@dataclass(frozen=True)
class Session:
    operator: int
    method: str
    order: int  # 0: the operator's first method

    @property
    def name(self) -> str:
        return f"o{self.operator}_{self.method}"


def plan(operators: list[int], methods: list[str], seed: int = 0) -> list[Session]:
    """Sessions operator by operator, each operator's methods in a random order."""
    sessions = []
    for op in operators:
        order = np.random.default_rng([seed, op]).permutation(len(methods))
        sessions += [Session(op, methods[k], i) for i, k in enumerate(order)]
    return sessions
