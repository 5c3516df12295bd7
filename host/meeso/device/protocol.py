"""The meeso wire protocol, version 1 (docs/protocol.md): the host's one protocol client.

Every line the host sends or reads goes through this module. Requests are
`@id body*CRC\n`; device lines end in `*CRC\r\n` and are replies (`ok ...` /
`err ...`, optionally prefixed `@id `), telemetry (`T ...`) or events (`! ...`).

- framing: `build_request`, `LineSplitter` (bytes -> lines);
- checking and parsing: `parse_line` (the CRC of every device line is checked;
  any failure raises MalformedLine, a CRC mismatch its subclass LineCrcError);
- errors: `device_error` turns an `err` reply into the exception class of its code;
- the request loop: `Client` (fresh id per attempt, E_BUSY and lost replies retried,
  a corrupt reply to our id retried and raised if it persists) over any `Exchange`:
  the serial `Transport` or `PipeLink` (a byte pipe in simulated time, the native
  firmware's).

Only `Client.on_busy` and the exchange do I/O; the rest is pure.
"""

from __future__ import annotations

import binascii
import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields

from .. import contract
from ..errors import (
    SERIAL_TIMEOUT_ADVICE,
    DeviceError,
    LineCrcError,
    MalformedLine,
    ReplyTimeout,
    UsageError,
    device_error,
)

PROTO_VERSION = contract.PROTO_VERSION
MAX_LINE_BYTES = 120  # device limit on a line, terminator excluded
MAX_ID_CHARS = 8
MAX_UNTERMINATED_BYTES = 4096  # bytes without a line end: garbage, dropped

# Names and codes shared with the firmware: from the contract (generated).
FAULT_NAMES = contract.FAULT_NAMES
LOCK_NAMES = contract.LOCK_NAMES
MODES = contract.MODES
ERROR_NAMES = contract.ERROR_NAMES
E_BUSY = contract.E_BUSY
# A reply key whose value runs to the end of the line (it may hold spaces):
# always the last item of a reply (`param <i>`'s meaning).
TAIL_KEYS = ("meaning",)


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no xor-out)."""
    return binascii.crc_hqx(data, 0xFFFF)


def with_crc(content: str) -> str:
    return f"{content}*{crc16(content.encode('ascii')):04X}"


def _is_id(req_id: str) -> bool:
    return 1 <= len(req_id) <= MAX_ID_CHARS and req_id.isascii() and req_id.isalnum()


def build_request(body: str, req_id: str | None = None) -> bytes:
    """One request line, `@id body*CRC\\n`, ready for the wire."""
    if not body or not body.isascii() or not body.isprintable() or "*" in body or "@" in body:
        raise UsageError(f"cannot send {body!r}: requests are printable ASCII without '*' or '@'")
    content = body if req_id is None else f"@{req_id} {body}"
    if req_id is not None and not _is_id(req_id):
        raise UsageError(f"request id {req_id!r} must be 1..8 letters or digits")
    line = with_crc(content)
    if len(line) > MAX_LINE_BYTES:
        raise UsageError(
            f"request {body!r} is {len(line)} bytes with id and CRC; the device takes at most "
            f"{MAX_LINE_BYTES}"
        )
    return (line + "\n").encode("ascii")


def fault_names(bits: int) -> list[str]:
    names = [name for bit, name in FAULT_NAMES.items() if bits & bit]
    unknown = bits & ~sum(FAULT_NAMES)
    if unknown:
        names.append(f"unknown_0x{unknown:x}")
    return names


@dataclass(frozen=True)
class Reply:
    """`[@id ]ok <command> [words] [key=value ...]` with values as sent (strings)."""

    req_id: str | None
    command: str
    values: dict[str, str] = field(default_factory=dict)
    words: tuple[str, ...] = ()

    def text(self, key: str) -> str:
        try:
            return self.values[key]
        except KeyError:
            raise MalformedLine(f"reply to {self.command!r} lacks {key}=", self.command) from None

    def get_float(self, key: str) -> float:
        return _to_float(self.text(key), key)

    def get_int(self, key: str) -> int:
        return _to_int(self.text(key), key)

    def get_hex(self, key: str) -> int:
        return _to_hex(self.text(key), key)


@dataclass(frozen=True)
class ErrorReply:
    """`[@id ]err <code> <NAME> <detail>`."""

    req_id: str | None
    code: int
    name: str
    detail: str


@dataclass(frozen=True)
class TelemetryFrame:
    seq: int
    tick: int
    bx_ut: float
    by_ut: float
    theta_rad: float
    freq_hz: float
    lock: int
    v_cmd_v: float
    dac_code: int
    faults: int
    tick_us: int


@dataclass(frozen=True)
class Event:
    """`! <kind> key=value ...` (boot banner, fault raised/cleared)."""

    kind: str
    values: dict[str, str] = field(default_factory=dict)


Line = Reply | ErrorReply | TelemetryFrame | Event

TELEMETRY_FIELDS = contract.TELEMETRY_FIELDS
assert set(TELEMETRY_FIELDS) == {f.name for f in fields(TelemetryFrame)}, (
    "TelemetryFrame must have exactly the contract's telemetry fields"
)


def _to_float(text: str, what: str) -> float:
    # float() also takes "1_0", "nan" and "infinity"; the device never sends them.
    if "_" in text:
        raise MalformedLine(f"{what} is not a number", text)
    try:
        value = float(text)
    except ValueError:
        raise MalformedLine(f"{what} is not a number", text) from None
    if not math.isfinite(value):
        raise MalformedLine(f"{what} is not finite", text)
    return value


def _to_int(text: str, what: str) -> int:
    if not text or not (text.isdigit() or (text[0] == "-" and text[1:].isdigit())):
        raise MalformedLine(f"{what} is not an integer", text)
    if not text.isascii():
        raise MalformedLine(f"{what} is not an integer", text)
    return int(text)


def _to_hex(text: str, what: str) -> int:
    digits = text[2:] if text[:2] in ("0x", "0X") else text
    if not digits or not digits.isascii() or any(c not in "0123456789abcdefABCDEF" for c in digits):
        raise MalformedLine(f"{what} is not hexadecimal", text)
    return int(digits, 16)


def strip_crc(line: str, *, require_crc: bool = True) -> str:
    """The content of a line (terminator and `*CRC` removed), after checking the CRC."""
    line = line.rstrip("\r\n")
    star = line.rfind("*")
    if star < 0:
        if require_crc:
            raise MalformedLine("no *crc", line)
        return line
    content, crc_text = line[:star], line[star + 1 :]
    if len(crc_text) != 4:
        raise MalformedLine("crc is not 4 hex digits", line)
    expected = _to_hex(crc_text, "crc")
    actual = crc16(content.encode("ascii"))
    if expected != actual:
        raise LineCrcError(crc_text, actual, line)
    return content


def parse_kv(words: list[str]) -> tuple[tuple[str, ...], dict[str, str]]:
    """Split `a b k=v k2=v2` into positional words and a key->value dict."""
    positional: list[str] = []
    values: dict[str, str] = {}
    for word in words:
        key, sep, value = word.partition("=")
        if sep and key:
            values[key] = value
        else:
            positional.append(word)
    return tuple(positional), values


def parse_telemetry(content: str) -> TelemetryFrame:
    parts = content.split()
    n = len(TELEMETRY_FIELDS)
    if len(parts) != n + 1 or parts[0] != "T":
        raise MalformedLine(f"telemetry needs {n} fields, got {len(parts) - 1}", content)
    convert = {"u32": _to_int, "fixed": _to_float, "hex": _to_hex}
    values: dict[str, int | float] = {
        name: convert[contract.TELEMETRY_KINDS[name]](text, name)
        for name, text in zip(TELEMETRY_FIELDS, parts[1:], strict=True)
    }
    if values["lock"] not in range(len(LOCK_NAMES)):
        raise MalformedLine(f"lock is not one of 0..{len(LOCK_NAMES) - 1}", content)
    return TelemetryFrame(**values)  # type: ignore[arg-type]  # the keys are its fields (asserted above)


def _split_tail(content: str) -> tuple[str, dict[str, str]]:
    """Cut a trailing ` <tail key>=...` item (its value may hold spaces) off a reply."""
    for key in TAIL_KEYS:
        at = content.find(f" {key}=")
        if at >= 0:
            return content[:at], {key: content[at + len(key) + 2 :]}
    return content, {}


def _parse_reply(req_id: str | None, words: list[str], content: str) -> Reply | ErrorReply:
    tag = words[0]
    if tag == "ok":
        if len(words) < 2:
            raise MalformedLine("ok without a command", content)
        head, tail = _split_tail(content)
        start = 3 if req_id is not None else 2  # words of the head after [@id] ok <command>
        positional, values = parse_kv(head.split()[start:])
        values.update(tail)
        return Reply(req_id=req_id, command=words[1], values=values, words=positional)
    if tag == "err":
        if len(words) < 3:
            raise MalformedLine("err without code and name", content)
        code = _to_int(words[1], "error code")
        return ErrorReply(req_id=req_id, code=code, name=words[2], detail=" ".join(words[3:]))
    raise MalformedLine(f"unknown reply tag {tag!r}", content)


def parse_line(raw: bytes | str, *, require_crc: bool = True) -> Line:
    """Parse one device line; raises MalformedLine (only) when it is not valid."""
    if isinstance(raw, bytes):
        try:
            line = raw.decode("ascii")
        except UnicodeDecodeError:
            raise MalformedLine("not ASCII", raw.decode("ascii", "replace")) from None
    else:
        line = raw
    if not line.isascii():
        raise MalformedLine("not ASCII", line)
    content = strip_crc(line, require_crc=require_crc)
    words = content.split()
    if not words:
        raise MalformedLine("empty line", line)
    head = words[0]
    if head == "T":
        return parse_telemetry(content)
    if head == "!":
        if len(words) < 2:
            raise MalformedLine("event without a kind", content)
        _, values = parse_kv(words[2:])
        return Event(kind=words[1], values=values)
    req_id: str | None = None
    if head.startswith("@"):
        req_id = head[1:]
        if not _is_id(req_id):
            raise MalformedLine("bad request id", content)
        words = words[1:]
        if not words:
            raise MalformedLine("id without a reply", content)
    return _parse_reply(req_id, words, content)


# ------------------------------------------------------------------ values --
Value = int | float | str


def parse_value(text: str) -> Value:
    """Device value text -> int, float or (enum) name."""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def format_value(value: Value | bool) -> str:
    """A value as a request writes it."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        # 8 significant digits covers a float's ~7.2 without binary noise.
        text = f"{value:.8g}"
        return "0" if text == "-0" else text
    return str(value)


# ----------------------------------------------------------------- framing --
class LineSplitter:
    """Bytes from the device -> complete lines (terminator removed, empty lines skipped).

    A line ends at `\n`, `\r\n` or `\r`; bytes without a terminator in sight are
    kept until MAX_UNTERMINATED_BYTES and then dropped as garbage."""

    def __init__(self) -> None:
        self._buf = b""

    def feed(self, chunk: bytes) -> list[bytes]:
        self._buf += chunk
        if b"\n" not in chunk and b"\r" not in chunk:
            if len(self._buf) > MAX_UNTERMINATED_BYTES:
                self._buf = b""
            return []
        lines = self._buf.replace(b"\r\n", b"\n").replace(b"\r", b"\n").split(b"\n")
        self._buf = lines.pop()
        return [raw for raw in lines if raw]


def reply_id_of(raw: bytes) -> str | None:
    """The `@id` a (possibly corrupt) device line starts with, if any: whom a reply
    that failed its check was meant for."""
    if not raw.startswith(b"@"):
        return None
    word = raw[1:].split(b" ", 1)[0]
    text = word.decode("ascii", "replace")
    return text if _is_id(text) else None


# ---------------------------------------------------------------- the loop --
ReplyLine = Reply | ErrorReply
# exchange(request line, its id, timeout_s) -> the reply with that id, or None when none
# came within timeout_s; raises MalformedLine when the reply to that id was corrupt.
Exchange = Callable[[bytes, str, float], ReplyLine | None]
BUSY_PAUSE_S = 0.002


def _pause() -> None:
    time.sleep(BUSY_PAUSE_S)


class Client:
    """The request/reply loop every host-side user of the protocol goes through.

    Each attempt carries a fresh `@id` and a CRC. An `err` reply raises the DeviceError
    subclass of its code, except E_BUSY, which is retried after `on_busy()` up to
    `busy_retries` times (all commands are idempotent). No reply, or a reply to our id
    that fails its CRC check, is retried `retries` times; then ReplyTimeout, or the
    LineCrcError/MalformedLine if the last attempt's reply came back corrupt.
    """

    def __init__(
        self,
        exchange: Exchange,
        *,
        retries: int = 2,
        timeout_s: float = 1.0,
        busy_retries: int = 200,
        on_busy: Callable[[], None] = _pause,
        timeout_advice: str = SERIAL_TIMEOUT_ADVICE,
    ) -> None:
        self.exchange = exchange
        self.retries = retries
        self.timeout_s = timeout_s
        self.busy_retries = busy_retries
        self.on_busy = on_busy
        self.timeout_advice = timeout_advice
        self._ids = itertools.count(1)

    def next_id(self) -> str:
        return format(next(self._ids) % 10**8, "d")

    def request(
        self, body: str, *, timeout_s: float | None = None, retries: int | None = None
    ) -> Reply:
        """Send one command; its `ok` reply, or a DeviceError / ReplyTimeout / MalformedLine."""
        timeout = self.timeout_s if timeout_s is None else timeout_s
        attempts_left = 1 + (self.retries if retries is None else retries)
        attempts = 0
        busy_left = self.busy_retries
        corrupt: MalformedLine | None = None
        while attempts_left > 0:
            req_id = self.next_id()
            try:
                reply = self.exchange(build_request(body, req_id), req_id, timeout)
            except MalformedLine as exc:
                corrupt = exc
                reply = None
            else:
                corrupt = None
            if reply is None:
                attempts += 1
                attempts_left -= 1
                continue
            if isinstance(reply, ErrorReply):
                if reply.code == E_BUSY and busy_left > 0:
                    busy_left -= 1
                    self.on_busy()
                    continue
                raise error_for(reply, body)
            return reply
        if corrupt is not None:
            raise corrupt
        raise ReplyTimeout(body, timeout, attempts, self.timeout_advice)


def error_for(reply: ErrorReply, request: str = "") -> DeviceError:
    """The exception of an error reply, by its code."""
    return device_error(reply.code, reply.name, reply.detail, request)


class PipeLink:
    """An Exchange over a byte pipe that moves only when the caller moves it: the native
    firmware in simulated time (meeso.native). Per step: write what the device takes,
    `poll()` (the device answers), read and check the lines; no reply yet: `wait()`.
    `timeout_s` counts simulated time, `tick_s` per step. Lines that are not the reply
    (telemetry, events, other ids) are skipped; unparsable ones are counted."""

    def __init__(
        self,
        write: Callable[[bytes], int],
        read: Callable[[], bytes],
        poll: Callable[[], None],
        wait: Callable[[], None] = lambda: None,
        *,
        tick_s: float = 0.001,
    ) -> None:
        self._write = write
        self._read = read
        self._poll = poll
        self._wait = wait
        self.tick_s = tick_s
        self.malformed = 0
        self._lines = LineSplitter()

    def __call__(self, request: bytes, req_id: str, timeout_s: float) -> ReplyLine | None:
        sent = 0
        for _ in range(max(1, round(timeout_s / self.tick_s))):
            if sent < len(request):
                sent += self._write(request[sent:])
            self._poll()
            for raw in self._lines.feed(self._read()):
                try:
                    line = parse_line(raw)
                except MalformedLine:
                    self.malformed += 1
                    if reply_id_of(raw) == req_id:
                        raise
                    continue
                if isinstance(line, (Reply, ErrorReply)) and line.req_id == req_id:
                    return line
            self._wait()
        return None
