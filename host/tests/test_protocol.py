"""Unit and property tests of the pure protocol codec (no device needed)."""

from __future__ import annotations

import contextlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from meeso.device.protocol import (
    ErrorReply,
    Event,
    Reply,
    TelemetryFrame,
    build_request,
    crc16,
    fault_names,
    parse_kv,
    parse_line,
    strip_crc,
    with_crc,
)
from meeso.errors import MalformedLine, UsageError


def test_crc_check_value() -> None:
    # The standard check value of CRC-16/CCITT-FALSE.
    assert crc16(b"123456789") == 0x29B1


def test_crc_of_empty_is_init() -> None:
    assert crc16(b"") == 0xFFFF


def test_build_request_layout() -> None:
    line = build_request("set sine.amplitude_v 2.5", "7")
    assert line.startswith(b"@7 set sine.amplitude_v 2.5*")
    assert line.endswith(b"\n")
    content, crc = line[:-1].split(b"*")
    assert int(crc, 16) == crc16(content)
    assert len(crc) == 4


def test_build_request_without_id() -> None:
    assert build_request("ping") == f"ping*{crc16(b'ping'):04X}\n".encode()


@pytest.mark.parametrize("body", ["", "ping*1234", "a\nb", "caf\u00e9", "@3 ping", "x" * 120])
def test_build_request_rejects_bad_bodies(body: str) -> None:
    with pytest.raises(UsageError):
        build_request(body, "1")


@pytest.mark.parametrize("req_id", ["", "123456789", "a-b", "a b"])
def test_build_request_rejects_bad_ids(req_id: str) -> None:
    with pytest.raises(UsageError):
        build_request("ping", req_id)


def test_parse_ok_reply_with_id() -> None:
    line = with_crc("@7 ok set sine.amplitude_v=2.5") + "\r\n"
    r = parse_line(line.encode())
    assert r == Reply(req_id="7", command="set", values={"sine.amplitude_v": "2.5"}, words=())
    assert isinstance(r, Reply)
    assert r.get_float("sine.amplitude_v") == 2.5


def test_parse_reply_words_and_values() -> None:
    r = parse_line(with_crc("ok help id status off") + "\r\n")
    assert isinstance(r, Reply)
    assert r.req_id is None and r.command == "help"
    assert r.words == ("id", "status", "off")


def test_parse_error_reply() -> None:
    r = parse_line(with_crc("@a1 err 3 E_RANGE sine.amplitude_v=5 allowed [0,3]") + "\r\n")
    assert r == ErrorReply(
        req_id="a1", code=3, name="E_RANGE", detail="sine.amplitude_v=5 allowed [0,3]"
    )


def test_parse_telemetry_example_of_the_spec() -> None:
    content = "T 1523 40211 -812.4 1033.9 4.7124 1.000 2 3.0000 4095 0 41"
    f = parse_line(with_crc(content) + "\r\n")
    assert f == TelemetryFrame(
        seq=1523,
        tick=40211,
        bx_ut=-812.4,
        by_ut=1033.9,
        theta_rad=4.7124,
        freq_hz=1.0,
        lock=2,
        v_cmd_v=3.0,
        dac_code=4095,
        faults=0,
        tick_us=41,
    )


def test_parse_telemetry_hex_faults() -> None:
    f = parse_line(with_crc("T 1 2 0.0 0.0 0.0 0.000 0 0.0000 2048 1C 0"))
    assert isinstance(f, TelemetryFrame)
    assert f.faults == 0x1C


def test_parse_events() -> None:
    boot = parse_line(with_crc("! boot proto=1 fw=0.1.0 build=abc boot=0A1B2C3D board=native"))
    assert boot == Event(
        kind="boot",
        values={"proto": "1", "fw": "0.1.0", "build": "abc", "boot": "0A1B2C3D", "board": "native"},
    )
    fault = parse_line(with_crc("! fault raised=4 active=5"))
    assert fault == Event(kind="fault", values={"raised": "4", "active": "5"})


def test_crc_accepts_lower_case_hex() -> None:
    content = "ok ping tick=5"
    line = f"{content}*{crc16(content.encode()):04x}"
    assert isinstance(parse_line(line), Reply)


@pytest.mark.parametrize(
    "line",
    [
        "ok ping tick=5",  # no CRC
        "ok ping tick=5*0000",  # wrong CRC
        "ok ping tick=5*12",  # short CRC
        "ok ping tick=5*GHIJ",  # not hex
    ],
)
def test_crc_problems_are_malformed(line: str) -> None:
    with pytest.raises(MalformedLine):
        parse_line(line)


def test_crc_optional_when_not_required() -> None:
    assert strip_crc("ok ping tick=5\r\n", require_crc=False) == "ok ping tick=5"


@pytest.mark.parametrize(
    "content",
    [
        "",
        "   ",
        "hello world",
        "ok",
        "err",
        "err x E_ARG",
        "@ ok ping",
        "@toolongid9 ok ping",
        "@7",
        "!",
        "T 1 2 3",
        "T 1 2 x 0 0 0 0 0 0 0 0",
        "T 1 2 0 0 0 0 7 0 0 0 0",  # lock 7
        "T 1 2 nan 0 0 0 0 0 0 0 0",
        "T 1 2 1_0 0 0 0 0 0 0 0 0",
        "T 1 2 0 0 0 0 0 0 0 zz 0",
        "T -x 2 0 0 0 0 0 0 0 0 0",
    ],
)
def test_malformed_lines(content: str) -> None:
    with pytest.raises(MalformedLine):
        parse_line(with_crc(content))


def test_non_ascii_is_malformed() -> None:
    with pytest.raises(MalformedLine):
        parse_line(b"ok ping \xff*0000\r\n")


def test_parse_kv() -> None:
    assert parse_kv(["a", "k=v", "=x", "k2="]) == (("a", "=x"), {"k": "v", "k2": ""})


def test_reply_missing_key_is_malformed() -> None:
    r = parse_line(with_crc("ok status mode=off"))
    assert isinstance(r, Reply)
    with pytest.raises(MalformedLine):
        r.get_int("tick")
    with pytest.raises(MalformedLine):
        Reply(None, "x", {"v": "abc"}).get_float("v")


def test_fault_names() -> None:
    assert fault_names(0) == []
    assert fault_names(0x05) == ["sensor_nak", "sensor_stale"]
    assert fault_names(0x100) == ["unknown_0x100"]


# --------------------------------------------------------------- properties ---
@settings(max_examples=400, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_raise_only_malformed(data: bytes) -> None:
    with contextlib.suppress(MalformedLine):
        parse_line(data)


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=100))
def test_random_text_with_valid_crc_raises_only_malformed(text: str) -> None:
    # A valid CRC gets garbage past the integrity check into the field parsers.
    with contextlib.suppress(MalformedLine):
        parse_line(with_crc(text) + "\r\n")


_GOOD = [
    "T 1523 40211 -812.4 1033.9 4.7124 1.000 2 3.0000 4095 0 41",
    "@12 ok status mode=sine lock=locked theta_rad=1.0 freq_hz=1.0 v_cmd_v=0.5 dac_code=2000",
    "! boot proto=1 fw=0.1.0 build=x boot=00000001 board=native",
    "@3 err 2 E_ARG dc needs a number",
]


@settings(max_examples=400, deadline=None)
@given(
    st.sampled_from(_GOOD),
    st.integers(min_value=0, max_value=80),
    st.integers(min_value=0, max_value=255),
)
def test_garbled_valid_lines_never_pass_the_crc_silently(base: str, pos: int, byte: int) -> None:
    line = bytearray((with_crc(base) + "\r\n").encode())
    pos = pos % (len(line) - 2)
    star = line.rindex(b"*")
    if line[pos] == byte or (pos > star and chr(line[pos]).lower() == chr(byte).lower()):
        return  # no change, or the same CRC digit in the other (allowed) case
    line[pos] = byte
    # Any single-byte change is detected by the CRC (or breaks the framing).
    with pytest.raises(MalformedLine):
        parse_line(bytes(line))
