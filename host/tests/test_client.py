"""The one protocol client (meeso.device.protocol.Client, PipeLink, LineSplitter) against fake
devices: framing of requests, the CRC check of replies, error replies -> exception class
by code, E_BUSY and lost-reply retries; and the serial Transport's routing of a corrupt
reply to the request that waits for it."""

from __future__ import annotations

import binascii
import os
import pty
import threading
import tty
from collections.abc import Callable, Iterator

import pytest
from meeso.device.protocol import Client, LineSplitter, PipeLink, reply_id_of
from meeso.device.rig import Rig
from meeso.device.transport import Transport
from meeso.errors import (
    ArgumentError,
    BusyError,
    DeviceError,
    FaultActiveError,
    LineCrcError,
    LineTooLongError,
    MalformedLine,
    OutOfRangeError,
    ReadOnlyError,
    ReplyTimeout,
    RequestCrcError,
    UnknownNameError,
)


def framed(content: str) -> bytes:
    """A device line, CRC computed here independently of the code under test."""
    return f"{content}*{binascii.crc_hqx(content.encode(), 0xFFFF):04X}\r\n".encode()


def corrupted(content: str) -> bytes:
    """A device line whose CRC does not match its content (one bit flipped in the CRC)."""
    good = binascii.crc_hqx(content.encode(), 0xFFFF)
    return f"{content}*{good ^ 0x0001:04X}\r\n".encode()


# Answer = request id -> the raw bytes the fake device sends back (b"" for silence).
Answer = Callable[[str], bytes]


class FakePipe:
    """A device on a byte pipe: checks each request's framing (CRC, id) like the firmware
    does, answers with whatever the test scripts, one answer per request."""

    def __init__(self, answers: list[Answer]) -> None:
        self.answers = list(answers)
        self.requests: list[tuple[str, str]] = []  # (id, body) as received
        self.polls = 0
        self.waits = 0
        self._rx = b""
        self._tx = b""

    def write(self, data: bytes) -> int:
        self._rx += data
        return len(data)

    def read(self) -> bytes:
        out, self._tx = self._tx, b""
        return out

    def poll(self) -> None:
        self.polls += 1
        while b"\n" in self._rx:
            raw, self._rx = self._rx.split(b"\n", 1)
            content, star, crc = raw.decode().rpartition("*")
            assert star, f"request without CRC: {raw!r}"
            assert int(crc, 16) == binascii.crc_hqx(content.encode(), 0xFFFF), raw
            assert content.startswith("@"), f"request without id: {raw!r}"
            req_id, body = content[1:].split(" ", 1)
            self.requests.append((req_id, body))
            self._tx += self.answers.pop(0)(req_id) if self.answers else b""

    def wait(self) -> None:
        self.waits += 1

    def link(self) -> PipeLink:
        return PipeLink(self.write, self.read, self.poll, self.wait)


def ok(text: str) -> Answer:
    return lambda rid: framed(f"@{rid} ok {text}")


def err(code: int, name: str, detail: str = "detail") -> Answer:
    return lambda rid: framed(f"@{rid} err {code} {name} {detail}")


class Pauses:
    """Counts the client's pauses before re-sending a request the device was busy for."""

    def __init__(self) -> None:
        self.count = 0

    def __call__(self) -> None:
        self.count += 1


def client(pipe: FakePipe, *, retries: int = 2, busy_retries: int = 200) -> Client:
    return Client(
        pipe.link(), retries=retries, timeout_s=0.01, busy_retries=busy_retries, on_busy=Pauses()
    )


def test_requests_are_framed_with_a_fresh_id_and_a_crc() -> None:
    pipe = FakePipe([ok("ping tick=5"), ok("ping tick=6")])
    c = client(pipe)
    assert c.request("ping").get_int("tick") == 5
    assert c.request("ping").get_int("tick") == 6
    ids = [rid for rid, _ in pipe.requests]
    assert [body for _, body in pipe.requests] == ["ping", "ping"]
    assert len(set(ids)) == 2


# The table of docs/protocol.md ("Replies"), restated as the test's oracle.
CODES = [
    (1, "E_UNKNOWN", UnknownNameError),
    (2, "E_ARG", ArgumentError),
    (3, "E_RANGE", OutOfRangeError),
    (5, "E_FAULT", FaultActiveError),
    (6, "E_CRC", RequestCrcError),
    (7, "E_TOOLONG", LineTooLongError),
    (8, "E_READONLY", ReadOnlyError),
]


@pytest.mark.parametrize(("code", "name", "cls"), CODES)
def test_each_error_code_raises_its_class(code: int, name: str, cls: type[DeviceError]) -> None:
    pipe = FakePipe([err(code, name, "sine.amplitude_v=5 allowed [0,3]")])
    with pytest.raises(DeviceError) as exc:
        client(pipe).request("set sine.amplitude_v 5")
    assert type(exc.value) is cls
    assert exc.value.code == code and exc.value.name == name
    assert exc.value.detail == "sine.amplitude_v=5 allowed [0,3]"
    assert "set sine.amplitude_v 5" in str(exc.value)
    assert len(pipe.requests) == 1  # an error reply is final: never re-sent


def test_busy_is_retried_with_a_fresh_id_until_ok() -> None:
    pipe = FakePipe([err(4, "E_BUSY"), err(4, "E_BUSY"), ok("set dc.voltage_v=1")])
    pauses = Pauses()
    c = Client(pipe.link(), timeout_s=0.01, on_busy=pauses)
    assert c.request("set dc.voltage_v 1").text("dc.voltage_v") == "1"
    assert pauses.count == 2
    assert len({rid for rid, _ in pipe.requests}) == 3


def test_a_device_that_stays_busy_raises_busy_error() -> None:
    pipe = FakePipe([err(4, "E_BUSY")] * 10)
    with pytest.raises(BusyError):
        client(pipe, busy_retries=3).request("off")
    assert len(pipe.requests) == 4


def test_the_class_follows_the_code_not_the_name() -> None:
    with pytest.raises(OutOfRangeError):
        client(FakePipe([err(3, "E_BUSY")])).request("off")
    # code 4 is busy whatever the name says: retried, then the ok is taken
    assert client(FakePipe([err(4, "E_RANGE"), ok("off")])).request("off").command == "off"


def test_an_unknown_code_is_a_plain_device_error() -> None:
    with pytest.raises(DeviceError) as exc:
        client(FakePipe([err(99, "E_NEW", "from a newer firmware")])).request("off")
    assert type(exc.value) is DeviceError
    assert exc.value.code == 99 and "E_NEW" in str(exc.value)


def test_a_reply_with_a_wrong_crc_is_a_typed_error() -> None:
    pipe = FakePipe([lambda rid: corrupted(f"@{rid} ok ping tick=5")] * 3)
    with pytest.raises(LineCrcError) as exc:
        client(pipe, retries=2).request("ping")
    assert len(pipe.requests) == 3  # retried (the command is idempotent), then raised
    assert "CRC mismatch" in str(exc.value) and "corrupted" in str(exc.value)
    assert isinstance(exc.value, MalformedLine)


def test_one_corrupt_reply_is_retried() -> None:
    pipe = FakePipe([lambda rid: corrupted(f"@{rid} ok ping tick=5"), ok("ping tick=6")])
    assert client(pipe).request("ping").get_int("tick") == 6


def test_a_corrupt_line_for_someone_else_is_skipped_and_counted() -> None:
    def noisy(rid: str) -> bytes:
        return (
            corrupted("@zz ok ping tick=1")  # another id, bad CRC
            + framed("T 1 2 3.0 4.0 0.5 1.0 2 1.5 3000 0 40")  # telemetry
            + framed("! boot proto=1 boot=0000abcd")  # an event
            + framed("@zz ok ping tick=2")  # a reply to another id
            + framed(f"@{rid} ok ping tick=3")
        )

    pipe = FakePipe([noisy])
    link = pipe.link()
    c = Client(link, timeout_s=0.01)
    assert c.request("ping").get_int("tick") == 3
    assert link.malformed == 1


def test_no_reply_is_a_timeout_after_the_retries() -> None:
    pipe = FakePipe([])
    with pytest.raises(ReplyTimeout) as exc:
        Client(pipe.link(), retries=1, timeout_s=0.005, timeout_advice="check X").request("id")
    assert exc.value.attempts == 2 and exc.value.request == "id"
    assert "check X" in str(exc.value)
    assert pipe.polls == 2 * 5  # 5 simulated ticks of 1 ms per attempt
    assert pipe.waits == 2 * 5


# ------------------------------------------------------------- line level ---
def test_line_splitter_takes_every_terminator_and_keeps_partial_lines() -> None:
    s = LineSplitter()
    assert s.feed(b"ok a\r\nok b\nok c\rok ") == [b"ok a", b"ok b", b"ok c"]
    assert s.feed(b"d") == []
    assert s.feed(b"\r\n\r\n") == [b"ok d"]


def test_line_splitter_drops_endless_garbage() -> None:
    s = LineSplitter()
    assert s.feed(b"x" * 5000) == []
    assert s.feed(b"ok\n") == [b"ok"]  # the garbage did not stay glued in front


@pytest.mark.parametrize(
    ("raw", "expected"),
    [(b"@17 ok ping*0000", "17"), (b"ok ping*0000", None), (b"@a-b ok*0000", None)],
)
def test_reply_id_of_a_corrupt_line(raw: bytes, expected: str | None) -> None:
    assert reply_id_of(raw) == expected


# ------------------------------------------------------ the serial transport ---
class CorruptingDevice:
    """A device on a pty that answers every request with a reply whose CRC is wrong."""

    def __init__(self) -> None:
        self.master, self.slave = pty.openpty()
        tty.setraw(self.slave)
        self.port = os.ttyname(self.slave)
        self.requests = 0
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        buf = b""
        while not self._stop.is_set():
            try:
                buf += os.read(self.master, 1024)
            except OSError:
                return
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                req_id = line.split(b" ", 1)[0].decode()
                self.requests += 1
                os.write(self.master, corrupted(f"{req_id} ok ping tick=1"))

    def close(self) -> None:
        self._stop.set()
        os.close(self.master)
        os.close(self.slave)


@pytest.fixture
def corrupting_device() -> Iterator[CorruptingDevice]:
    dev = CorruptingDevice()
    try:
        yield dev
    finally:
        dev.close()


def test_rig_raises_the_crc_error_of_its_reply_without_waiting(
    corrupting_device: CorruptingDevice,
) -> None:
    rig = Rig(Transport(corrupting_device.port), timeout_s=5.0, retries=2)
    try:
        with pytest.raises(LineCrcError):
            rig.request("ping")  # 3 attempts of 5 s each if the error were not routed
        assert corrupting_device.requests == 3
        assert rig.transport.malformed == 3
    finally:
        rig.close()


# ------------------------------------------------------ the native firmware ---
def test_native_firmware_requests_go_through_the_client(native_lib: str) -> None:
    from meeso.native import NativeFirmware

    fw = NativeFirmware(3)
    try:
        assert fw.request("ping").command == "ping"
        with pytest.raises(OutOfRangeError, match="allowed"):
            fw.request("set sine.amplitude_v 5")
        with pytest.raises(UnknownNameError):
            fw.request("frobnicate")
        assert fw.request("get sine.amplitude_v").text("sine.amplitude_v") == "3"
    finally:
        fw.destroy()
