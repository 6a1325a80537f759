"""Property test of the mapper's output: whatever points of T arrive (out of range, NaN, from
another hand, stamps jumping back and forth), every command it publishes is within the hand's
joint limits and moves no joint faster than the velocity limit allows."""

import contextlib

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from common.hand_model import load_hand
from common.messages import HandCommand, SubspacePoint
from services.mapper.core import HandMapper
from services.mapper.node import MapperNode
from services.mapper.velocity_limit import VelocityLimit
from tests.memory import KEYS, Rig

HAND = load_hand("schunk_sdh")
MAX_V = 1.0
STEP_S = 0.05
PSI = st.floats(allow_nan=True, allow_infinity=True) | st.floats(-2.5, 2.5)
POINTS = st.lists(
    st.tuples(
        st.lists(PSI, min_size=3, max_size=3),
        st.integers(0, 10**10),  # source stamp, ns: jumps back and forth
        st.none() | st.lists(st.floats(-10, 10), min_size=7, max_size=7),
    ),
    min_size=1,
    max_size=40,
)


def point(seq, psi, stamp_ns, joints):
    fields = dict(
        seq=seq, mode="normal", gesture="rest", method="t", source_seq=seq,
        source_stamp_ns=stamp_ns, published_ns=0,
    )  # fmt: skip
    if joints is not None:
        fields.update(robot_hand=HAND.name, joints_rad=joints)
    # built without validation, as junk off the wire would be if the codec let it through
    return SubspacePoint.model_construct(psi=psi, **fields)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(points=POINTS)
def test_every_command_is_within_the_joint_and_velocity_limits(points):
    rig = Rig()
    rt = rig.runtime("mapper")
    node = MapperNode(rt, HandMapper(HAND), HAND.name, VelocityLimit(MAX_V, STEP_S))
    commands = rig.tap(KEYS.command)
    for seq, (psi, stamp_ns, joints) in enumerate(points):
        with contextlib.suppress(ValueError):  # Rejected: the runtime counts it off the wire
            node.on_psi(point(seq, psi, stamp_ns, joints))
    sent = commands.of(HandCommand)
    previous = None
    for cmd in sent:
        q = np.array(cmd.positions_rad)
        assert np.all(q >= HAND.lower_rad - 1e-9) and np.all(q <= HAND.upper_rad + 1e-9)
        if previous is not None:
            assert np.abs(q - previous).max() <= MAX_V * STEP_S + 1e-9
        previous = q
