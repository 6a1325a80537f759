import msgpack
import pytest

from common.codec import DecodeError, decode, decode_any, encode, encoding_of, parse_encoding
from common.messages import EmgFrame, SubspacePoint


def frame(**kw) -> EmgFrame:
    base = dict(
        seq=3,
        stamp_ns=10,
        rate_hz=200.0,
        channels=8,
        samples=[[1] * 8, [-128] * 8],
        published_ns=11,
    )
    return EmgFrame(**{**base, **kw})


def test_round_trip_keeps_every_field():
    msg = frame()
    assert decode(encode(msg), encoding_of(EmgFrame), EmgFrame) == msg
    assert encoding_of(EmgFrame) == "application/msgpack;EmgFrame/1"
    assert parse_encoding(encoding_of(SubspacePoint)) == ("SubspacePoint", 1)


def test_generic_decode_uses_the_encoding():
    assert isinstance(decode_any(encode(frame()), encoding_of(EmgFrame)), EmgFrame)


@pytest.mark.parametrize(
    "payload, encoding, expect",
    [
        (b"\xc1garbage", "application/msgpack;EmgFrame/1", "not msgpack"),
        (msgpack.packb([1, 2]), "application/msgpack;EmgFrame/1", "not a map"),
        (msgpack.packb({"seq": 1}), "application/msgpack;EmgFrame/1", "Field required"),
        (encode(frame()), "application/msgpack;EmgFrame/2", "version 2"),
        (encode(frame()), "application/msgpack;Nope/1", "unknown schema"),
        (encode(frame()), "application/json", "not application/msgpack"),
        (encode(frame()), "application/msgpack;SubspacePoint/1", "expected EmgFrame"),
    ],
)
def test_rejects_with_a_clear_error(payload, encoding, expect):
    with pytest.raises(DecodeError, match=expect):
        decode(payload, encoding, EmgFrame)


def test_rejects_values_outside_int8_and_wrong_shape():
    data = frame().model_dump()
    data["samples"] = [[300] * 8]
    with pytest.raises(DecodeError, match="int8"):
        decode(msgpack.packb(data), encoding_of(EmgFrame), EmgFrame)
    data["samples"] = [[1] * 7]
    with pytest.raises(DecodeError, match="expected 8"):
        decode(msgpack.packb(data), encoding_of(EmgFrame), EmgFrame)


def test_rejects_nan_psi():
    good = SubspacePoint(
        seq=0,
        psi=[0.1, 0.2, 0.3],
        mode="normal",
        gesture="normal",
        method="hybrid",
        source_seq=0,
        source_stamp_ns=0,
        published_ns=0,
    ).model_dump()
    good["psi"] = [float("nan"), 0, 0]
    with pytest.raises(DecodeError, match="NaN"):
        decode(msgpack.packb(good), encoding_of(SubspacePoint), SubspacePoint)
