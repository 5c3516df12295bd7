"""`Rig`: the typed API over one connected meeso board.

Requests go through the protocol Client (meeso.device.protocol): every one carries an
`@id` and a CRC; E_BUSY and timeouts are retried with a fresh id (all commands
are idempotent), other error replies raise the DeviceError subclass of their
code. The rig remembers the device's boot id: a `! boot` banner or an `id`
reply with another boot id means the board reset, which is counted, reported
to a callback, and with `reapply=True` answered by re-sending every parameter
and mode this host had set, in order (the output calibration as one `outcal`,
never as single `set`s).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from types import TracebackType

from .. import contract
from ..errors import (
    DeviceError,
    MalformedLine,
    ProtocolMismatchError,
    ReplyTimeout,
    TableMismatchError,
    UsageError,
)
from ..table_law import check_table_mv, table_crc, upload_commands
from .protocol import (
    PROTO_VERSION,
    Client,
    Event,
    Reply,
    TelemetryFrame,
    Value,
    format_value,
    parse_value,
)
from .transport import Transport

log = logging.getLogger(__name__)

ResetCallback = Callable[["Rig", str | None, str], None]

# The output calibration: read-only to `set` (one point alone moves the 0 V
# code), written all four at once by `outcal` and remembered as one entry.
# In table order, which is `outcal`'s argument order: code_a, volts_a, code_b, volts_b.
OUTPUT_CAL_NAMES = tuple(p.name for p in contract.PARAMS if p.name.startswith("out.cal_"))
_OUTCAL_KEY = "outcal"


@dataclass(frozen=True)
class Identity:
    proto: int
    fw: str
    build: str
    boot: str
    board: str
    port: str


@dataclass(frozen=True)
class Status:
    mode: str
    lock: str
    theta_rad: float
    freq_hz: float
    v_cmd_v: float
    dac_code: int
    faults: int
    latched: int
    overruns: int
    tele_drops: int
    rx_drops: int
    samples: int
    tick: int
    # Where the running calibration came from: "flash" (record cal_seq, loaded at
    # boot or written by the last save) or "defaults" (nothing valid in flash).
    # "" / 0 from a firmware without the calibration store.
    cal: str = ""
    cal_seq: int = 0


@dataclass(frozen=True)
class ParamInfo:
    index: int
    name: str
    type: str  # f, i, b, e
    unit: str
    min: str
    max: str
    value: str
    # Reported by firmware since the contract (`param <i>` ... default= ro= meaning=);
    # None / "" from an older firmware that does not send them.
    default: str | None = None
    readonly: bool | None = None
    meaning: str = ""


@dataclass(frozen=True)
class TableInfo:
    """A TABLE-law table as the device holds it."""

    points: int
    crc: int  # docs/protocol.md: CRC-16/CCITT-FALSE over the count and the int16 points
    table_mv: tuple[int, ...]

    @property
    def volts(self) -> tuple[float, ...]:
        return tuple(v / 1000.0 for v in self.table_mv)


def _outcal_body(code_a: Value, volts_a: Value, code_b: Value, volts_b: Value) -> str:
    return "outcal " + " ".join(format_value(v) for v in (code_a, volts_a, code_b, volts_b))


class TelemetryStream:
    """Iterator of TelemetryFrames; stops the device's stream when closed."""

    def __init__(self, rig: Rig, rate_hz: float, duration_s: float | None) -> None:
        self._rig = rig
        self._duration_s = duration_s
        self.frames = 0
        self.gaps = 0  # frames the device counted in seq but we never saw
        self.seq_restarts = 0  # seq went backwards: the device reset mid-stream
        self._last_seq: int | None = None
        self._closed = False
        self.stop_requested = False
        tr = rig.transport
        while True:  # frames from an earlier stream are not this stream's
            try:
                tr.telemetry.get_nowait()
            except queue.Empty:
                break
        self._drops_at_start = tr.host_drops
        tr.telemetry_enabled.set()
        try:
            reply = rig._command(f"stream {format_value(rate_hz)}", record=("stream", None))
        except BaseException:
            tr.telemetry_enabled.clear()
            raise
        self.rate_hz = reply.get_float("rate_hz")
        self.started_s = time.monotonic()

    @property
    def host_drops(self) -> int:
        return self._rig.transport.host_drops - self._drops_at_start

    def __iter__(self) -> Iterator[TelemetryFrame]:
        return self

    def __next__(self) -> TelemetryFrame:
        tr = self._rig.transport
        while not self._closed and not self.stop_requested:
            if self._duration_s is not None:
                left = self.started_s + self._duration_s - time.monotonic()
                if left <= 0:
                    break
                wait = min(0.2, left)
            else:
                wait = 0.2
            try:
                frame = tr.telemetry.get(timeout=wait)
            except queue.Empty:
                if tr.lost is not None:
                    raise tr.lost from None
                continue
            if self._last_seq is not None:
                step = frame.seq - self._last_seq
                if step > 1:
                    self.gaps += step - 1
                elif step <= 0:
                    self.seq_restarts += 1
            self._last_seq = frame.seq
            self.frames += 1
            return frame
        self.close()
        raise StopIteration

    def request_stop(self) -> None:
        """End the iteration at the next frame (safe from a signal handler)."""
        self.stop_requested = True

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        tr = self._rig.transport
        tr.telemetry_enabled.clear()
        if tr.lost is None:
            try:
                self._rig._command("stream 0", record=("stream", None))
            except Exception as exc:  # closing must not mask the reason we stopped
                log.warning("could not stop the telemetry stream: %s", exc)

    def __enter__(self) -> TelemetryStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Rig:
    def __init__(
        self,
        transport: Transport,
        *,
        timeout_s: float = 1.0,
        retries: int = 2,
        reapply: bool = False,
        on_reset: ResetCallback | None = None,
    ) -> None:
        self.transport = transport
        self.timeout_s = timeout_s
        self.retries = retries
        self.reapply = reapply
        self.on_reset = on_reset
        self.device_resets = 0
        self.boot_id: str | None = None
        self.identity: Identity | None = None
        self.reapply_errors: list[str] = []
        self.events: queue.SimpleQueue[Event] = queue.SimpleQueue()
        self._client = Client(transport.exchange)
        self._history: dict[str, str] = {}  # key -> request body, in the order last set
        self._history_lock = threading.Lock()
        self._boot_seen = threading.Condition()
        self._reapplying = threading.Lock()
        self._reapply_done = threading.Condition()
        self._keepalive_stop: threading.Event | None = None
        self._reapply_pending = 0
        # Safe exit (meeso.connect's default): OFF and telemetry off on close, and the
        # host timeout this session armed put back to what the device had.
        self.safe_exit = False
        self._host_timeout_before: int | None = None
        self._host_timeout_armed_ms: int | None = None
        transport.event_callbacks.append(self._on_event)

    # ------------------------------------------------------------ plumbing ---
    def request(
        self, body: str, *, timeout_s: float | None = None, retries: int | None = None
    ) -> Reply:
        """Send one command; its `ok` reply, or a DeviceError subclass (by the error's
        code) / ReplyTimeout / LineCrcError (the reply kept arriving corrupt)."""
        return self._client.request(
            body,
            timeout_s=self.timeout_s if timeout_s is None else timeout_s,
            retries=self.retries if retries is None else retries,
        )

    def _command(self, body: str, record: tuple[str, str | None] | None = None) -> Reply:
        reply = self.request(body)
        if record is not None:
            key, replay = record
            if key == "stream":
                rate = reply.values.get("rate_hz", "0")
                replay = None if rate in ("0", "0.0") else f"stream {rate}"
            self._remember(key, replay)
        return reply

    def _remember(self, key: str, body: str | None) -> None:
        with self._history_lock:
            self._history.pop(key, None)
            if body is not None:
                self._history[key] = body

    def _remember_mode_reply(self, mode: str, reply: Reply) -> None:
        for key, value in reply.values.items():
            name = f"{mode}.{key}"
            self._remember(name, f"set {name} {value}")
        if mode == "dc":
            self._remember("mode", f"dc {reply.values.get('voltage_v', '0')}")
        else:
            self._remember("mode", mode)

    def adopt(self, params: list[ParamInfo]) -> None:
        """Take the device's whole present configuration as "set by this host", so a
        reset re-applies all of it (for a long recording that must resume as it was)."""
        cal = {p.name: p.value for p in params if p.name in OUTPUT_CAL_NAMES}
        for p in params:
            if p.name in ("mode", "tele.rate_hz"):
                continue
            if p.readonly and p.name not in OUTPUT_CAL_NAMES:
                continue  # term.echo: set by a person's `echo on`, never by a host
            if p.name in OUTPUT_CAL_NAMES:
                # One `outcal` at the place of the first point; never four `set`s.
                if p.name == OUTPUT_CAL_NAMES[0] and len(cal) == len(OUTPUT_CAL_NAMES):
                    self._remember(_OUTCAL_KEY, _outcal_body(*(cal[n] for n in OUTPUT_CAL_NAMES)))
                elif len(cal) != len(OUTPUT_CAL_NAMES):
                    log.warning("adopt: only %d of the 4 out.cal_* given; not re-applied", len(cal))
                continue
            self._remember(p.name, f"set {p.name} {p.value}")
        mode = next((p.value for p in params if p.name == "mode"), None)
        if mode is not None:
            self._remember("mode", f"set mode {mode}")

    @property
    def history(self) -> list[str]:
        """What reapply would send, in order."""
        with self._history_lock:
            return list(self._history.values())

    # ------------------------------------------------------- reset handling ---
    def _on_event(self, event: Event) -> None:
        self.events.put(event)
        if event.kind == "boot":
            self._saw_boot(event.values.get("boot", ""), "banner")

    def _saw_boot(self, boot: str, how: str) -> None:
        with self._boot_seen:
            old = self.boot_id
            if boot == old or not boot:
                return
            self.boot_id = boot
            self._boot_seen.notify_all()
        if old is None:
            return
        reapply = self.reapply and bool(self._history)
        if reapply:  # counted before device_resets moves, so wait_reapplied() sees it
            with self._reapply_done:
                self._reapply_pending += 1
        self.device_resets += 1
        log.warning("device reset detected (%s): boot id %s -> %s", how, old, boot)
        if self.on_reset is not None:
            try:
                self.on_reset(self, old, boot)
            except Exception:
                log.exception("on_reset callback failed")
        if reapply:
            # Never from the reader thread: it must keep routing our replies.
            threading.Thread(target=self._reapply, name="meeso-reapply", daemon=True).start()

    def _reapply(self) -> None:
        try:
            with self._reapplying:
                self._reapply_all()
        finally:
            with self._reapply_done:
                self._reapply_pending -= 1
                self._reapply_done.notify_all()

    def _reapply_all(self) -> None:
        # a table upload is remembered as its lines, one entry (begin ... commit)
        bodies = [line for entry in self.history for line in entry.split("\n")]
        if self._host_timeout_armed_ms is not None:
            # the guard first: the reset device forgot it, and the law is coming back
            bodies = [f"set sup.host_timeout_ms {self._host_timeout_armed_ms}", *bodies]
        for body in bodies:
            try:
                self.request(body)
            except (DeviceError, ReplyTimeout, MalformedLine) as exc:
                self.reapply_errors.append(f"{body}: {exc}")
                log.warning("reapply of %r failed: %s", body, exc)
            except Exception as exc:  # the port is gone: nothing more to send
                self.reapply_errors.append(f"{body}: {exc}")
                return

    def wait_reapplied(self, timeout_s: float = 5.0) -> bool:
        """Block until every reapply started so far has finished (True) or timeout."""
        with self._reapply_done:
            return self._reapply_done.wait_for(lambda: self._reapply_pending == 0, timeout_s)

    # ----------------------------------------------------------- commands ---
    def identify(self) -> Identity:
        reply = self.request("id")
        proto = reply.values.get("proto", "?")
        if proto != str(PROTO_VERSION):
            raise ProtocolMismatchError(proto, PROTO_VERSION)
        ident = Identity(
            proto=PROTO_VERSION,
            fw=reply.values.get("fw", "?"),
            build=reply.values.get("build", "?"),
            boot=reply.text("boot"),
            board=reply.values.get("board", "?"),
            port=reply.values.get("port", "?"),
        )
        self.identity = ident
        self._saw_boot(ident.boot, "id reply")
        return ident

    def status(self) -> Status:
        r = self.request("status")
        return Status(
            mode=r.text("mode"),
            lock=r.text("lock"),
            theta_rad=r.get_float("theta_rad"),
            freq_hz=r.get_float("freq_hz"),
            v_cmd_v=r.get_float("v_cmd_v"),
            dac_code=r.get_int("dac_code"),
            faults=r.get_hex("faults"),
            latched=r.get_hex("latched"),
            overruns=r.get_int("overruns"),
            tele_drops=r.get_int("tele_drops"),
            rx_drops=r.get_int("rx_drops"),
            samples=r.get_int("samples"),
            tick=r.get_int("tick"),
            cal=r.values.get("cal", ""),
            cal_seq=r.get_int("cal_seq") if "cal_seq" in r.values else 0,
        )

    def off(self) -> Reply:
        reply = self.request("off")
        self._remember("mode", "off")
        return reply

    def dc(self, voltage_v: float) -> Reply:
        reply = self.request(f"dc {format_value(float(voltage_v))}")
        self._remember_mode_reply("dc", reply)
        return reply

    def _mode(self, mode: str, args: dict[str, float | int | None]) -> Reply:
        words = [mode] + [f"{k}={format_value(v)}" for k, v in args.items() if v is not None]
        reply = self.request(" ".join(words))
        self._remember_mode_reply(mode, reply)
        return reply

    def sine(
        self,
        amplitude_v: float | None = None,
        phase_deg: float | None = None,
        offset_v: float | None = None,
    ) -> Reply:
        return self._mode(
            "sine", {"amplitude_v": amplitude_v, "phase_deg": phase_deg, "offset_v": offset_v}
        )

    def square(
        self,
        amplitude_v: float | None = None,
        phase_deg: float | None = None,
        duty: float | None = None,
    ) -> Reply:
        return self._mode(
            "square", {"amplitude_v": amplitude_v, "phase_deg": phase_deg, "duty": duty}
        )

    def delay(self, samples: int | None = None, amplitude_v: float | None = None) -> Reply:
        return self._mode("delay", {"samples": samples, "amplitude_v": amplitude_v})

    def table(self, volts: Sequence[float], phase_deg: float | None = None) -> TableInfo:
        """Upload V(theta) as P = len(volts) points (1-64; point i at 360·i/P degrees of
        theta + phase, linear between points, wrapping; rounded to whole mV, each within
        ±3 V), check the device's CRC and readback, then switch to the TABLE law."""
        mv = check_table_mv([round(float(v) * 1000.0) for v in volts])
        info = self.upload_table(mv)
        self.table_law(phase_deg)
        return info

    def table_law(self, phase_deg: float | None = None) -> Reply:
        """Switch to the TABLE law (the table already on the device), phase left out: kept."""
        return self._mode("table", {"phase_deg": phase_deg})

    def upload_table(self, table_mv: Sequence[int]) -> TableInfo:
        """Upload and commit a table (mV) without switching the law; the readback must equal
        it, or TableMismatchError. A reset re-uploads it (history)."""
        mv = check_table_mv(table_mv)
        lines = upload_commands(mv)
        for line in lines:
            self.request(line)
        got = self.read_table()
        if got.table_mv != mv or got.crc != table_crc(mv):
            raise TableMismatchError(
                f"the device holds a table with CRC {got.crc:04X} ({len(got.table_mv)} points), "
                f"not the uploaded one (CRC {table_crc(mv):04X}, {len(mv)} points)"
            )
        self._remember("table", "\n".join(lines))
        return got

    def read_table(self) -> TableInfo:
        """The table as the device holds it (`table get`, 16 points a line)."""
        first = self.request("table get 0")
        points = first.get_int("points")
        crc = first.get_hex("crc")
        mv: list[int] = []
        reply = first
        while True:
            mv += [int(v) for v in reply.text("mv").split(",") if v]
            if len(mv) >= points:
                break
            reply = self.request(f"table get {len(mv)}")
        return TableInfo(points=points, crc=crc, table_mv=tuple(mv[:points]))

    def params(self) -> list[ParamInfo]:
        count = self.request("params").get_int("count")
        out = []
        for i in range(count):
            r = self.request(f"param {i}")
            ro = r.values.get("ro")
            out.append(
                ParamInfo(
                    index=r.get_int("index"),
                    name=r.text("name"),
                    type=r.text("type"),
                    unit=r.text("unit"),
                    min=r.text("min"),
                    max=r.text("max"),
                    value=r.text("value"),
                    default=r.values.get("default"),
                    readonly=None if ro is None else ro == "1",
                    meaning=r.values.get("meaning", ""),
                )
            )
        return out

    def get(self, name: str) -> Value:
        return parse_value(self.request(f"get {name}").text(name))

    def set(self, name: str, value: Value | bool) -> Value:
        """Set one parameter; returns the value the device applied (after quantisation).
        The out.cal_* points are written together by `output_calibration`."""
        if name in OUTPUT_CAL_NAMES:
            raise UsageError(
                f"{name} cannot be set alone (a half-written output calibration moves the 0 V "
                "code); write all four with Rig.output_calibration(code_a, volts_a, code_b, "
                "volts_b) or `meeso calibrate output`"
            )
        reply = self.request(f"set {name} {format_value(value)}")
        applied = reply.text(name)
        if name == "mode":
            self._remember("mode", f"set mode {applied}")
        elif name == "tele.rate_hz":
            self._remember("stream", None if applied == "0" else f"set {name} {applied}")
        else:
            self._remember(name, f"set {name} {applied}")
        return parse_value(applied)

    def output_calibration(
        self, code_a: int, volts_a: float, code_b: int, volts_b: float
    ) -> dict[str, Value]:
        """Write the two-point output calibration (DAC code -> measured volts) in one
        `outcal` command, so the device never runs on a half-written one. Returns the
        applied values by parameter name; a reset re-sends them the same way."""
        body = _outcal_body(int(code_a), float(volts_a), int(code_b), float(volts_b))
        reply = self.request(body)
        applied = {name: reply.text(name[len("out.") :]) for name in OUTPUT_CAL_NAMES}
        self._remember(_OUTCAL_KEY, "outcal " + " ".join(applied[n] for n in OUTPUT_CAL_NAMES))
        return {name: parse_value(text) for name, text in applied.items()}

    def save(self) -> int:
        """Store the calibration (cal.* and out.cal_*) in the board's flash, where the
        next boot loads it (docs/calibration.md); returns the record's sequence
        number. Only while the output is OFF: else CalSaveError (E_SAVE), and nothing
        is written; the same error when the board has no flash or the write failed."""
        return self.request("save").get_int("cal_seq")

    def stream(self, rate_hz: float, duration_s: float | None = None) -> TelemetryStream:
        """Telemetry frames at rate_hz (the device may apply less: see `.rate_hz`)."""
        return TelemetryStream(self, rate_hz, duration_s)

    def clear(self) -> int:
        return self.request("clear").get_hex("latched")

    def ping(self) -> int:
        return self.request("ping").get_int("tick")

    def help(self) -> list[str]:
        return list(self.request("help").words)

    def reset(self, timeout_s: float = 5.0) -> Identity:
        """Reboot the board and wait until it answers again. Settings go back to defaults,
        except the calibration a `save` stored in flash (this host forgets what it had
        set, so nothing is re-applied)."""
        with self._history_lock:
            self._history.clear()
        old = self.boot_id
        self.request("reset", retries=0)
        deadline = time.monotonic() + timeout_s
        while True:
            with self._boot_seen:  # the banner usually tells us first
                self._boot_seen.wait_for(lambda: self.boot_id != old, timeout=0.2)
            try:
                ident = self.identify()  # also notices a reboot whose banner was lost
            except ReplyTimeout:
                ident = None
            if ident is not None and ident.boot != old:
                return ident
            if time.monotonic() > deadline:
                raise ReplyTimeout("reset (waiting for a new boot id)", timeout_s, 1)

    # ---------------------------------------------------------- keepalive ---
    def start_keepalive(self, period_s: float = 0.2) -> None:
        """Ping every period_s from a background thread, so a device with
        sup.host_timeout_ms set keeps its output on while this host lives (and
        turns it off by itself when the host dies or hangs)."""
        self.stop_keepalive()
        stop = threading.Event()

        def beat() -> None:
            while not stop.wait(period_s):
                try:
                    self.ping()
                except Exception as exc:  # the supervisor will notice the silence
                    log.warning("keepalive ping failed: %s", exc)
                    if self.transport.lost is not None:
                        return

        self._keepalive_stop = stop
        threading.Thread(target=beat, name="meeso-keepalive", daemon=True).start()

    def stop_keepalive(self) -> None:
        if self._keepalive_stop is not None:
            self._keepalive_stop.set()
            self._keepalive_stop = None

    # ------------------------------------------------------ host loss guard ---
    def guard_host_loss(self, timeout_ms: int = 1000) -> None:
        """Make a vanished host (killed, hung, unplugged) switch the rig OFF: arm
        sup.host_timeout_ms for this session if the device has none, and ping from
        a background thread meanwhile. close() puts the old value back."""
        current = int(self.get("sup.host_timeout_ms"))
        if current == 0:
            # not in the history: it is this session's guard, not a setting the host chose
            self.request(f"set sup.host_timeout_ms {timeout_ms}")
            self._host_timeout_before = 0
            self._host_timeout_armed_ms = timeout_ms
            current = timeout_ms
        self.start_keepalive(min(0.2, current / 4000.0))

    def _leave_safe(self) -> None:
        """OFF, telemetry off, the armed host timeout undone; each step tried alone."""
        if self.transport.lost is not None:
            return  # nobody to tell; the armed host timeout switches the device OFF
        for body in ("off", "stream 0"):
            try:
                self.request(body)
            except Exception as exc:
                log.warning("on close, %r failed: %s", body, exc)
        if self._host_timeout_before is not None:
            try:
                self.request(f"set sup.host_timeout_ms {self._host_timeout_before}")
                self._host_timeout_before = None
                self._host_timeout_armed_ms = None
            except Exception as exc:
                log.warning("on close, restoring sup.host_timeout_ms failed: %s", exc)

    # ----------------------------------------------------------- lifetime ---
    def close(self) -> None:
        self.stop_keepalive()
        if self.safe_exit:
            self.safe_exit = False  # once, even if close() is called again
            self._leave_safe()
        self.transport.close()

    def __enter__(self) -> Rig:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
