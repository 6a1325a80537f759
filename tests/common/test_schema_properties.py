"""Property tests of every wire schema: whatever bytes arrive, decoding either gives a valid
message that survives a round trip or raises DecodeError; nothing else escapes."""

import msgpack
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from common.codec import DecodeError, decode, encode, encoding_of
from common.messages import WIRE_TYPES
from tests.common.wire_examples import examples

EXAMPLES = {type(m): m for m in examples()}
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**63), 2**64 - 1),
    st.floats(),
    st.text(max_size=40),
    st.binary(max_size=40),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=12), inner,
                                                                max_size=6),
    max_leaves=30,
)  # fmt: skip
PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def test_every_schema_has_an_example():
    assert set(EXAMPLES) == set(WIRE_TYPES)


def decodes_or_refuses(payload: bytes, cls) -> None:
    try:
        msg = decode(payload, encoding_of(cls), cls)
    except DecodeError:
        return
    assert decode(encode(msg), encoding_of(cls), cls) == msg


@pytest.mark.parametrize("cls", WIRE_TYPES, ids=lambda c: c.SCHEMA)
@PROPERTY
@given(data=st.binary(max_size=512))
def test_random_bytes_are_refused_cleanly(cls, data):
    decodes_or_refuses(data, cls)


@pytest.mark.parametrize("cls", WIRE_TYPES, ids=lambda c: c.SCHEMA)
@PROPERTY
@given(choice=st.data())
def test_a_field_set_to_anything_is_accepted_validly_or_refused(cls, choice):
    fields = EXAMPLES[cls].model_dump()
    names = sorted(fields) + ["unknown_field"]
    name = choice.draw(st.sampled_from(names))
    fields[name] = choice.draw(VALUES)
    decodes_or_refuses(msgpack.packb(fields, use_bin_type=True), cls)


@pytest.mark.parametrize("cls", WIRE_TYPES, ids=lambda c: c.SCHEMA)
@PROPERTY
@given(cut=st.integers(0, 10_000))
def test_a_truncated_payload_is_refused(cls, cut):
    payload = encode(EXAMPLES[cls])
    cut %= len(payload)
    with pytest.raises(DecodeError):
        decode(payload[:cut], encoding_of(cls), cls)
