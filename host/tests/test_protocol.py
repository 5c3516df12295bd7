"""Unit and property tests of the pure protocol codec (no device needed)."""

from __future__ import annotations

import binascii
import contextlib
import re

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
def _carries_its_crc(data: bytes) -> bool:
    """Written from docs/protocol.md, not from the codec: ASCII, then `*` and 4 hex digits
    (either case) that are the CRC-16/CCITT-FALSE of everything before that `*`, then only
    line terminators."""
    m = re.fullmatch(rb"([\x00-\x7f]*)\*([0-9A-Fa-f]{4})[\r\n]*", data)
    return m is not None and int(m[2], 16) == binascii.crc_hqx(m[1], 0xFFFF)


_GOOD = [
    "T 1523 40211 -812.4 1033.9 4.7124 1.000 2 3.0000 4095 0 41",
    "@12 ok status mode=sine lock=locked theta_rad=1.0 freq_hz=1.0 v_cmd_v=0.5 dac_code=2000",
    "! boot proto=1 fw=0.1.0 build=x boot=00000001 board=native",
    "@3 err 2 E_ARG dc needs a number",
]
_HEX4 = st.text(alphabet="0123456789ABCDEFabcdef", min_size=4, max_size=4)
_ENDS = st.sampled_from([b"", b"\n", b"\r\n", b"\r"])
# Plain random bytes mostly die at the ASCII check; random ASCII glued to a `*`, four hex
# digits and a terminator reaches the CRC comparison; a well-formed device line with a random
# CRC would parse if the CRC were not checked.
_RANDOM_LINES = st.one_of(
    st.binary(max_size=200),
    st.builds(
        lambda body, crc, end: body + b"*" + crc.encode() + end,
        st.binary(max_size=120).map(lambda b: bytes(c & 0x7F for c in b)),
        _HEX4,
        _ENDS,
    ),
    st.builds(
        lambda body, crc, end: body.encode() + b"*" + crc.encode() + end,
        st.sampled_from(_GOOD),
        _HEX4,
        _ENDS,
    ),
)


@settings(max_examples=400, deadline=None)
@given(_RANDOM_LINES)
def test_random_bytes_raise_only_malformed(data: bytes) -> None:
    """Random bytes: either MalformedLine with a reason for a person, or (only for a line
    that carries its own valid CRC, which random bytes almost never do) a parsed line. Any
    other exception fails the test by itself."""
    try:
        parsed = parse_line(data)
    except MalformedLine as exc:
        assert exc.reason, f"MalformedLine without a reason for {data!r}"
        assert "malformed line" in str(exc)
        return
    assert _carries_its_crc(data), f"{data!r} has no valid *crc but parsed as {parsed!r}"


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=100))
def test_random_text_with_valid_crc_raises_only_malformed(text: str) -> None:
    # A valid CRC gets garbage past the integrity check into the field parsers.
    with contextlib.suppress(MalformedLine):
        parse_line(with_crc(text) + "\r\n")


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


# ------------------------------------------------- number fields and their errors ---
# (docs/protocol.md: integers in decimal with an optional minus, fault words in hex; every
# refusal says which field and keeps the offending text for the message.)
@pytest.mark.parametrize(("text", "value"), [("0", 0), ("42", 42), ("-7", -7), ("-0", 0)])
def test_reply_integers_take_an_optional_minus(text: str, value: int) -> None:
    assert Reply(None, "x", {"v": text}).get_int("v") == value


@pytest.mark.parametrize("text", ["", "-", "--1", "+1", "1.5", "1-", "\u0663"])
def test_reply_integers_refuse_anything_else_naming_the_field(text: str) -> None:
    with pytest.raises(MalformedLine) as info:
        Reply(None, "x", {"v": text}).get_int("v")
    assert info.value.reason == "v is not an integer"
    assert info.value.line == text


@pytest.mark.parametrize(("text", "value"), [("1F", 31), ("0x1F", 31), ("0X1f", 31), ("0", 0)])
def test_reply_hex_takes_an_optional_0x(text: str, value: int) -> None:
    assert Reply(None, "x", {"v": text}).get_hex("v") == value


@pytest.mark.parametrize("text", ["", "0x", "1G", "0x-1", "x1F", "0x0x1", "\uff11"])
def test_reply_hex_refuses_anything_else_naming_the_field(text: str) -> None:
    with pytest.raises(MalformedLine) as info:
        Reply(None, "x", {"v": text}).get_hex("v")
    assert info.value.reason == "v is not hexadecimal"
    assert info.value.line == text


@pytest.mark.parametrize(
    ("line", "reason"),
    [
        ("ok", "no *crc"),
        ("ok*12", "crc is not 4 hex digits"),
        ("ok*12345", "crc is not 4 hex digits"),
        ("ok*12G4", "crc is not hexadecimal"),
        (with_crc("ok") + " ", "crc is not 4 hex digits"),  # nothing but the terminator after it
        (with_crc("ok") + "\t\r\n", "crc is not 4 hex digits"),
    ],
)
def test_strip_crc_says_what_is_wrong(line: str, reason: str) -> None:
    with pytest.raises(MalformedLine) as info:
        strip_crc(line)
    assert info.value.reason == reason
    assert info.value.line and info.value.line in line  # the offending text is shown


@pytest.mark.parametrize("end", ["", "\n", "\r\n", "\r", "\r\n\r\n"])
def test_strip_crc_removes_the_terminator_and_the_crc(end: str) -> None:
    assert strip_crc(with_crc("@3 ok ping") + end) == "@3 ok ping"
    assert strip_crc(with_crc("@3 ok ping").lower() + end) == "@3 ok ping"
    assert strip_crc("ok ping" + end, require_crc=False) == "ok ping"
