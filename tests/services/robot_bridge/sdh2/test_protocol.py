"""The SDH2 codec against golden bytes derived from the vendor driver's frame layout."""

import struct

import pytest

from services.robot_bridge.sdh2.protocol import (
    BinaryFrame,
    Code,
    Debug,
    FirmwareError,
    Garbage,
    Line,
    StreamParser,
    crc16,
    encode_line,
    encode_request,
    encode_response,
)


def test_golden_position_query_and_crc():
    assert encode_request(Code.POS).hex(" ") == "83 03 00 dc 1e"
    assert crc16(bytes([0x83, 0x03, 0x00])) == 0x1EDC
    assert encode_request(Code.POS, crc=False).hex(" ") == "83 01 00"  # over TCP


def test_command_codes_follow_the_vendor_enum():
    assert (Code.V, Code.POS, Code.STATE, Code.P, Code.M, Code.STOP, Code.CON) == (
        0x80, 0x83, 0x84, 0x85, 0x87, 0x88, 0x8A
    )  # fmt: skip
    assert (Code.TEMP, Code.ILIM, Code.POWER) == (0x91, 0xA3, 0xA4)


def test_set_request_layout():
    values = [1.0, -2.5, 3.0, 0.0, 90.0, -90.0, 12.25]
    frame = encode_request(Code.P, values)
    assert frame[:3] == bytes([0x85, 31, 7])  # 1 count byte + 28 float bytes + 2 CRC bytes
    assert struct.unpack("<7f", frame[3:31]) == tuple(values)
    assert struct.unpack("<H", frame[31:])[0] == crc16(frame[:31])
    assert len(encode_request(Code.P, values, crc=False)) == 31


def test_response_round_trip_with_and_without_crc():
    for crc, size in ((True, 34), (False, 32)):
        raw = encode_response(Code.POS, [float(i) for i in range(7)], crc=crc)
        assert len(raw) == size
        (event,) = StreamParser(crc=crc).feed(raw)
        assert event == BinaryFrame(0x83, tuple(float(i) for i in range(7)), 0)


def test_frames_split_anywhere_and_mixed_with_lines():
    raw = b"@debug line\r\n" + encode_response(Code.STATE, [0.0] * 7) + b"VLIM=81,140\r\nE13\r\n"
    parser = StreamParser(crc=True)
    events = []
    for i in range(len(raw)):  # one byte at a time: partial frames wait for the rest
        events += parser.feed(raw[i : i + 1])
    assert [type(e) for e in events] == [Debug, BinaryFrame, Line, FirmwareError]
    assert events[2].name == "VLIM" and events[2].floats() == [81.0, 140.0]
    assert events[3].code == 13 and parser.pending == 0


def test_bad_crc_and_garbage_are_events_not_exceptions():
    raw = bytearray(encode_response(Code.POS, [1.0] * 7))
    raw[10] ^= 0xFF
    parser = StreamParser(crc=True)
    (event,) = parser.feed(bytes(raw))
    assert isinstance(event, Garbage) and "CRC" in event.why
    events = parser.feed(b"\xff\xfe" + encode_response(Code.POS, [2.0] * 7))
    assert [type(e) for e in events] == [Garbage, Garbage, BinaryFrame]
    assert events[-1].values == (2.0,) * 7
    (event,) = parser.feed(b"x" * 600)
    assert isinstance(event, Garbage) and parser.pending == 0


def test_request_side_parses_queries():
    parser = StreamParser(crc=True, requests=True)
    (event,) = parser.feed(bytes.fromhex("8303 00dc 1e"))
    assert event == BinaryFrame(0x83, None, None)


def test_lines():
    assert encode_line("p=1.000,2.000") == b"p=1.000,2.000\r\n"
    with pytest.raises(ValueError):
        encode_line("ver\r\nstop")
    assert Line("POS(3)=12.5").name == "POS"
    with pytest.raises(ValueError):
        Line("STOP").floats()
