"""Serial transport: one background reader that splits lines and routes them.

Lines are split and parsed by meeso.device.protocol (CRC checked). Replies go to
whoever waits for their `@id` (a reply to a waiting id that fails its check
too, as the error, so the client retries at once); telemetry goes to a bounded
queue (overflow is counted, never blocks the reader); events go to callbacks.
`Transport.exchange` is the protocol Client's Exchange. The port is opened
through pyserial's `serial_for_url`, so a device path, a pty,
`socket://host:port` and `loop://` all work.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import queue
import threading
import time
from collections.abc import Callable
from typing import TextIO

import serial

from ..errors import ConnectionLost, MalformedLine, PortBusyError, PortOpenError, UsageError
from .protocol import (
    ErrorReply,
    Event,
    Line,
    LineSplitter,
    Reply,
    ReplyLine,
    TelemetryFrame,
    parse_line,
    reply_id_of,
)

log = logging.getLogger(__name__)

DEFAULT_BAUD = 115200  # ignored by the Due's native port; the programming port runs at it
FORBIDDEN_BAUD = 1200  # opening a Due at 1200 baud erases its flash

EventCallback = Callable[[Event], None]
ReplyCallback = Callable[[Reply | ErrorReply], None]
ReplyBox = queue.SimpleQueue[ReplyLine | MalformedLine | None]


def open_serial(
    port: str, *, baudrate: int = DEFAULT_BAUD, exclusive: bool = True
) -> serial.Serial:
    if baudrate == FORBIDDEN_BAUD:
        raise UsageError("1200 baud erases an Arduino Due; only `meeso flash` uses it, on purpose")
    try:
        ser = serial.serial_for_url(
            port, baudrate=baudrate, timeout=0.05, write_timeout=2.0, do_not_open=True
        )
        if exclusive and hasattr(ser, "exclusive"):
            with contextlib.suppress(ValueError, AttributeError):
                ser.exclusive = True
        ser.open()
    except serial.SerialException as exc:
        text = str(exc)
        if "lock" in text.lower() or getattr(exc, "errno", None) in (errno.EBUSY, errno.EAGAIN):
            raise PortBusyError(port, text) from exc
        raise PortOpenError(port, text) from exc
    except (OSError, ValueError) as exc:
        raise PortOpenError(port, str(exc)) from exc
    return ser


class Transport:
    """Owns the serial port and the reader thread."""

    def __init__(
        self,
        port: str,
        *,
        baudrate: int = DEFAULT_BAUD,
        exclusive: bool = True,
        telemetry_capacity: int = 50_000,
        ser: serial.SerialBase | None = None,
        trace: TextIO | None = None,
    ) -> None:
        self.port = port
        self._trace = trace
        self._trace_lock = threading.Lock()
        self._t0 = time.monotonic()
        self._ser = (
            ser if ser is not None else open_serial(port, baudrate=baudrate, exclusive=exclusive)
        )
        with contextlib.suppress(Exception):
            self._ser.reset_input_buffer()  # stale bytes from before we opened
        self._write_lock = threading.Lock()
        self._pending: dict[str, ReplyBox] = {}
        self._pending_lock = threading.Lock()
        self.telemetry: queue.Queue[TelemetryFrame] = queue.Queue(maxsize=telemetry_capacity)
        self.telemetry_enabled = threading.Event()
        self.host_drops = 0  # frames lost because the telemetry queue was full
        self.malformed = 0
        self.last_malformed: MalformedLine | None = None
        self.event_callbacks: list[EventCallback] = []
        self.stray_reply_callbacks: list[ReplyCallback] = []
        self.lost: ConnectionLost | None = None
        self._closing = threading.Event()
        self._wake = threading.Event()
        self.batch_s = 0.004
        self._thread = threading.Thread(
            target=self._reader, name=f"meeso-reader {port}", daemon=True
        )
        self._thread.start()

    # ----------------------------------------------------------- writing ---
    def write(self, data: bytes) -> None:
        if self.lost is not None:
            raise self.lost
        if self._trace is not None:
            self._log(">", data)
        try:
            with self._write_lock:
                self._ser.write(data)
                self._ser.flush()
        except (serial.SerialException, OSError) as exc:
            self._mark_lost(str(exc))
            assert self.lost is not None
            raise self.lost from exc

    def exchange(self, line: bytes, req_id: str, timeout_s: float) -> ReplyLine | None:
        """Send one request line and wait for the reply with its id (protocol.Exchange)."""
        box = self.expect(req_id)
        try:
            self.write(line)
            return self.wait(box, timeout_s)
        finally:
            self.forget(req_id)

    def expect(self, req_id: str) -> ReplyBox:
        """Register interest in the reply with this id (before sending the request)."""
        box: ReplyBox = queue.SimpleQueue()
        with self._pending_lock:
            self._pending[req_id] = box
        self._wake.set()
        return box

    def forget(self, req_id: str) -> None:
        with self._pending_lock:
            self._pending.pop(req_id, None)

    def wait(self, box: ReplyBox, timeout_s: float) -> ReplyLine | None:
        """The reply, or None on timeout; raises ConnectionLost if the port vanished and
        the MalformedLine (e.g. LineCrcError) if the reply came back corrupt."""
        try:
            reply = box.get(timeout=timeout_s)
        except queue.Empty:
            reply = None
        if reply is None and self.lost is not None:
            raise self.lost
        if isinstance(reply, MalformedLine):
            raise reply
        return reply

    # ----------------------------------------------------------- reading ---
    def _reader(self) -> None:
        lines = LineSplitter()
        while not self._closing.is_set():
            try:
                chunk = self._ser.read(self._ser.in_waiting or 1)
            except (serial.SerialException, OSError, TypeError, AttributeError) as exc:
                # TypeError/AttributeError: pyserial's own failure mode when the
                # fd is closed under it during shutdown.
                if not self._closing.is_set():
                    self._mark_lost(str(exc))
                return
            if not chunk:
                continue
            complete = lines.feed(chunk)
            if not complete:
                continue
            for raw in complete:
                self._dispatch(raw)
            if self.telemetry_enabled.is_set() and not self._pending:
                # While only telemetry flows, read in batches: one wake-up per few
                # frames instead of per frame keeps the host's CPU share small. A
                # request wakes us at once (expect() sets the event).
                self._wake.wait(self.batch_s)
                self._wake.clear()

    def _log(self, direction: str, data: bytes) -> None:
        # A replayable record of the wire: time, direction, the line as sent.
        assert self._trace is not None
        text = data.rstrip(b"\r\n").decode("ascii", "backslashreplace")
        with self._trace_lock:
            self._trace.write(f"{time.monotonic() - self._t0:.6f} {direction} {text}\n")

    def _dispatch(self, raw: bytes) -> None:
        if self._trace is not None:
            self._log("<", raw)
        try:
            line: Line = parse_line(raw)
        except MalformedLine as exc:
            self.malformed += 1
            self.last_malformed = exc
            log.debug("%s", exc)
            req_id = reply_id_of(raw)
            if req_id is not None:
                with self._pending_lock:
                    corrupt_box = self._pending.pop(req_id, None)
                if corrupt_box is not None:
                    corrupt_box.put(exc)
            return
        if isinstance(line, TelemetryFrame):
            if self.telemetry_enabled.is_set():
                try:
                    self.telemetry.put_nowait(line)
                except queue.Full:
                    self.host_drops += 1
            return
        if isinstance(line, Event):
            for cb in list(self.event_callbacks):
                try:
                    cb(line)
                except Exception:  # a callback must never kill the reader
                    log.exception("event callback failed")
            return
        box = None
        if line.req_id is not None:
            with self._pending_lock:
                box = self._pending.pop(line.req_id, None)
        if box is not None:
            box.put(line)
            return
        for rcb in list(self.stray_reply_callbacks):
            try:
                rcb(line)
            except Exception:
                log.exception("reply callback failed")

    def _mark_lost(self, detail: str) -> None:
        if self.lost is None:
            self.lost = ConnectionLost(self.port, detail)
        with self._pending_lock:
            boxes = list(self._pending.values())
            self._pending.clear()
        for box in boxes:
            box.put(None)

    # ------------------------------------------------------------ closing ---
    def close(self) -> None:
        self._closing.set()
        self._wake.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=1.0)
        with contextlib.suppress(Exception):
            self._ser.close()
        if self._trace is not None:
            with contextlib.suppress(Exception):
                self._trace.flush()

    @property
    def alive(self) -> bool:
        return self.lost is None and not self._closing.is_set()
