import msgpack
import pytest

from common.codec import DecodeError, decode, decode_any, encode, encoding_of, parse_encoding
from common.messages import EmgFrame, SubspacePoint
from tests.common.wire_examples import examples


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
    assert encoding_of(EmgFrame) == "application/msgpack;EmgFrame/3"
    assert parse_encoding(encoding_of(SubspacePoint)) == ("SubspacePoint", 2)


def test_every_message_encodes_as_the_map_of_its_fields():
    """Nested messages (a robot state's task, a status's latency figures) as maps too."""
    for msg in examples():
        packed = msgpack.packb(msg.model_dump(mode="python"), use_bin_type=True)
        assert encode(msg) == packed, type(msg).__name__
        assert decode_any(encode(msg), encoding_of(type(msg))) == msg


def test_a_value_msgpack_cannot_hold_is_refused_saying_what_it_is():
    psi = next(m for m in examples() if isinstance(m, SubspacePoint))
    msg = psi.model_copy(update={"psi": [0.1, object(), 0.2]})  # not validated
    with pytest.raises(TypeError, match="cannot encode a object in a message"):
        encode(msg)


def test_version_1_emg_frames_still_decode_as_myo_counts():
    old = frame().model_dump()
    del old["sample_type"], old["units"]
    msg = decode(msgpack.packb(old), "application/msgpack;EmgFrame/1", EmgFrame)
    assert msg.sample_type == "int8" and msg.units == "counts" and msg.samples[1][0] == -128
    assert msg.signal == "raw"


def test_version_2_frames_are_raw_emg_and_version_3_names_an_amplitude():
    old = frame().model_dump()
    del old["signal"]
    assert decode(msgpack.packb(old), "application/msgpack;EmgFrame/2", EmgFrame).signal == "raw"
    amplitude = frame().model_copy(update={"signal": "amplitude"})
    assert decode(encode(amplitude), encoding_of(EmgFrame), EmgFrame).signal == "amplitude"
    with pytest.raises(DecodeError, match="signal"):
        decode(msgpack.packb({**old, "signal": "filtered"}), encoding_of(EmgFrame), EmgFrame)


def test_frames_of_other_amplifiers():
    volts = frame(channels=2, samples=[[1.5e-5, -2e-5]] * 20, sample_type="float32", units="V")
    back = decode(encode(volts), encoding_of(EmgFrame), EmgFrame)
    assert back == volts and isinstance(back.samples[0][0], float)
    counts = frame(channels=2, samples=[[30000, -32768]], sample_type="int16")
    assert decode(encode(counts), encoding_of(EmgFrame), EmgFrame).samples == [[30000, -32768]]
    for bad, message in [
        (dict(samples=[[40000, 0]], sample_type="int16"), "int16 range"),
        (dict(samples=[[0, 0], [0, -32769]], sample_type="int16"), "int16 range"),
        (dict(samples=[[0.5, 0.0]], sample_type="int16"), "must be integers"),
        (dict(samples=[[1, 2], [3, 4.5]], sample_type="int16"), "must be integers"),
        (dict(samples=[[float("nan"), 0.0]], sample_type="float32"), "NaN"),
        (dict(samples=[[0.0, 0.0], [0.0, float("-inf")]], sample_type="float64"), "NaN"),
        (dict(samples=[[0, 0]] * 1001), "at most 1000"),
    ]:
        data = frame(channels=2, samples=[[0, 0]]).model_dump() | bad
        with pytest.raises(DecodeError, match=message):
            decode(msgpack.packb(data), encoding_of(EmgFrame), EmgFrame)


def test_generic_decode_uses_the_encoding():
    assert isinstance(decode_any(encode(frame()), encoding_of(EmgFrame)), EmgFrame)


@pytest.mark.parametrize(
    "payload, encoding, expect",
    [
        (b"\xc1garbage", "application/msgpack;EmgFrame/1", "not msgpack"),
        (msgpack.packb([1, 2]), "application/msgpack;EmgFrame/1", "not a map"),
        (msgpack.packb({"seq": 1}), "application/msgpack;EmgFrame/1", "Field required"),
        (encode(frame()), "application/msgpack;EmgFrame/4", "version 4 is not supported"),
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


def test_version_1_psi_still_decodes_without_a_robot_posture():
    old = {"seq": 0, "psi": [0.1, 0.2, 0.3], "mode": "normal", "gesture": "none",
           "method": "hybrid", "source_seq": 0, "source_stamp_ns": 0,
           "published_ns": 0}  # fmt: skip
    msg = decode(msgpack.packb(old), "application/msgpack;SubspacePoint/1", SubspacePoint)
    assert msg.joints_rad is None and msg.robot_hand is None


def test_every_array_is_bounded_before_and_while_decoding():
    big = msgpack.packb({"seq": 0, "samples": [[0] * 8] * 50_000})
    with pytest.raises(DecodeError, match="more than .* allowed"):
        decode(big, encoding_of(EmgFrame), EmgFrame)
    for kw, message in [
        (dict(samples=[[0] * 8] * 625), "more than a frame may carry"),  # 3 s at 200 Hz
        (dict(channels=256, samples=[[0] * 256] * 200, rate_hz=2000.0), "values: more than"),
        (dict(stamp_ns=-1), "greater than or equal to 0"),
        (dict(seq=2**64 - 1), "less than or equal to"),
    ]:
        payload = msgpack.packb({**frame().model_dump(), **kw})
        with pytest.raises(DecodeError, match=message):
            decode(payload, encoding_of(EmgFrame), EmgFrame)


def test_a_long_junk_list_costs_one_error_not_one_per_item():
    """Each union branch stops at its first bad sample: a junk frame costs the decoder what one
    error costs, whatever its length (100,000 items were 200,000 errors, a second of CPU)."""
    for junk in (["x"] * 100_000, [[0.5] * 8] * 999 + [["x"]], [[0] * 20_000]):
        payload = msgpack.packb({**frame().model_dump(), "samples": junk})
        with pytest.raises(DecodeError, match=r"\(2 error\(s\)\)"):
            decode(payload, encoding_of(EmgFrame), EmgFrame)


def test_wrong_types_are_refused_not_coerced():
    for kw in (dict(seq="3"), dict(channels=8.0), dict(seq=True), dict(samples=[["1"] * 8])):
        payload = msgpack.packb({**frame().model_dump(), **kw})
        with pytest.raises(DecodeError):
            decode(payload, encoding_of(EmgFrame), EmgFrame)
