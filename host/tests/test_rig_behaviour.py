"""Rig behaviour: reset detection and reapply, faults, and the clear errors for
no board / several boards / busy port / timeout / protocol mismatch / lost port."""

from __future__ import annotations

import math
import os
import pty
import threading
import time
import tty
from collections.abc import Iterator
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import meeso
import pytest
from meeso.device import ports as ports_mod
from meeso.device.protocol import with_crc
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


def _wait(cond: Any, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.01)
    return False


def test_connect_example_of_the_brief(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.square(amplitude_v=3.0, phase_deg=270)
        assert rig.get("mode") == "square"
        assert rig.get("square.amplitude_v") == 3


def test_reset_is_detected_by_the_banner(bench: VirtualBench) -> None:
    seen: list[tuple[str | None, str]] = []
    with meeso.connect(bench.port, on_reset=lambda r, old, new: seen.append((old, new))) as rig:
        boot = rig.boot_id
        bench.reset_device()
        assert _wait(lambda: rig.device_resets == 1)
        assert seen and seen[0][0] == boot and seen[0][1] != boot
        assert rig.boot_id == seen[0][1]
        # identify agrees and does not count it twice
        assert rig.identify().boot == rig.boot_id
        assert rig.device_resets == 1


def test_reset_without_reapply_leaves_defaults(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.sine(amplitude_v=1.5, phase_deg=30)
        bench.reset_device()
        assert _wait(lambda: rig.device_resets == 1)
        assert rig.get("mode") == "off"
        assert rig.get("sine.amplitude_v") == 3


def test_reset_with_reapply_restores_everything_in_order(bench: VirtualBench) -> None:
    with meeso.connect(bench.port, reapply=True) as rig:
        rig.set("sine.phase_deg", 10)
        rig.sine(amplitude_v=1.5, offset_v=0.25)
        rig.set("delay.axis", "x")
        rig.set("cal.w_xx", 0.0005)
        before = {
            name: rig.get(name)
            for name in (
                "mode",
                "sine.amplitude_v",
                "sine.phase_deg",
                "sine.offset_v",
                "delay.axis",
                "cal.w_xx",
            )
        }
        assert before["mode"] == "sine"
        assert rig.history[-2:] == ["set delay.axis x", "set cal.w_xx 0.0005"]
        bench.reset_device()
        assert _wait(lambda: rig.device_resets == 1)
        assert rig.wait_reapplied(5.0)
        after = {name: rig.get(name) for name in before}
        assert after == before
        assert rig.reapply_errors == []


def test_reset_detected_by_id_when_the_banner_was_missed(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.transport.event_callbacks.clear()  # as if the banner got lost on the wire
        bench.reset_device()
        time.sleep(0.05)
        assert rig.device_resets == 0
        rig.identify()
        assert rig.device_resets == 1


def test_fault_events_and_status(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.dc(2.0)
        assert _wait(lambda: abs(rig.status().v_cmd_v - 2.0) < 0.01)
        bench.inject_fault("unplug", True)
        assert _wait(lambda: rig.status().faults & 0x01)
        st = rig.status()
        assert abs(st.v_cmd_v) < 0.002  # a sensor fault forces 0 V (the code nearest 0 V)
        events = []
        while not rig.events.empty():
            events.append(rig.events.get())
        assert any(e.kind == "fault" and "raised" in e.values for e in events)
        bench.inject_fault("unplug", False)
        assert _wait(lambda: rig.status().faults == 0)
        assert rig.clear() & 0x01


def test_stream_counts_device_drops_as_gaps(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        with rig.stream(1000, duration_s=1.0) as s:
            frames = []
            for frame in s:
                frames.append(frame)
                if len(frames) == 100:
                    # the host stops reading for a while: the device's link fills and it
                    # drops frames, which the seq numbers must show
                    bench.call(lambda: bench.fw.set_link(0, False))
                    time.sleep(0.2)
                    bench.call(lambda: bench.fw.set_link(0, True))
        assert s.gaps > 0
        seqs = [f.seq for f in frames]
        assert s.gaps == seqs[-1] - seqs[0] + 1 - len(frames)
        assert rig.status().tele_drops >= s.gaps


# --------------------------------------------------------- clear errors ---
def _info(vid: int, pid: int, device: str) -> SimpleNamespace:
    return SimpleNamespace(
        device=device,
        vid=vid,
        pid=pid,
        serial_number="X" + device[-1],
        location=None,
        description="Arduino Due",
    )


def test_no_board(monkeypatch: pytest.MonkeyPatch, cli_nobench: Cli) -> None:
    monkeypatch.setattr(
        ports_mod._serial_ports, "comports", lambda: [_info(0x0403, 0x6001, "/dev/ttyUSB0")]
    )
    with pytest.raises(meeso.NoBoardError, match=r"2341:003E/003D.*--port"):
        meeso.connect("auto")
    r = cli_nobench("info", port=False)
    assert r.code == 3 and "no Arduino Due found" in r.err


def test_several_boards(monkeypatch: pytest.MonkeyPatch, cli_nobench: Cli) -> None:
    monkeypatch.setattr(
        ports_mod._serial_ports,
        "comports",
        lambda: [_info(0x2341, 0x003E, "/dev/ttyACM0"), _info(0x2A03, 0x003E, "/dev/ttyACM1")],
    )
    with pytest.raises(meeso.SeveralBoardsError) as exc:
        meeso.connect("auto")
    assert "/dev/ttyACM0" in str(exc.value) and "/dev/ttyACM1" in str(exc.value)
    r = cli_nobench("status", port=False)
    assert r.code == 3 and "pass --port" in r.err


def test_auto_prefers_the_native_port(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(
        ports_mod._serial_ports,
        "comports",
        lambda: [_info(0x2341, 0x003D, "/dev/ttyACM0"), _info(0x2341, 0x003E, "/dev/ttyACM1")],
    )
    assert ports_mod.resolve_port("auto") == "/dev/ttyACM1"
    assert [p.kind for p in meeso.list_ports()] == ["native", "programming"]
    monkeypatch.setattr(
        ports_mod._serial_ports, "comports", lambda: [_info(0x2341, 0x003D, "/dev/ttyACM0")]
    )
    assert ports_mod.resolve_port("auto") == "/dev/ttyACM0"


@pytest.fixture
def silent_pty() -> Iterator[str]:
    master, slave = pty.openpty()
    tty.setraw(slave)
    try:
        yield os.ttyname(slave)
    finally:
        os.close(master)
        os.close(slave)


def test_timeout(silent_pty: str, cli_nobench: Cli) -> None:
    with pytest.raises(meeso.ReplyTimeout, match="meeso firmware running") as exc:
        meeso.connect(silent_pty, timeout_s=0.2, retries=1)
    assert exc.value.attempts == 2 and exc.value.request == "id"
    r = cli_nobench("info", "--timeout", "0.2", "--port", silent_pty, port=False)
    assert r.code == 3 and "no reply" in r.err


def test_busy_port(bench: VirtualBench) -> None:
    with meeso.connect(bench.port), pytest.raises(meeso.PortBusyError, match="busy"):
        meeso.connect(bench.port)


class FakeDevice:
    """Answers `id` with another protocol version: a board with old firmware."""

    def __init__(self, proto: str, noise: bytes = b"") -> None:
        self.noise = noise
        self.master, self.slave = pty.openpty()
        tty.setraw(self.slave)
        self.port = os.ttyname(self.slave)
        self.proto = proto
        self._stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        buf = b""
        while not self._stop:
            try:
                buf += os.read(self.master, 1024)
            except OSError:
                return
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                req_id = line.split(b" ", 1)[0].decode()
                reply = with_crc(
                    f"{req_id} ok id proto={self.proto} fw=9.9 build=x boot=1 board=due"
                )
                os.write(self.master, self.noise + (reply + "\r\n").encode())

    def close(self) -> None:
        self._stop = True
        os.close(self.master)
        os.close(self.slave)


def test_protocol_mismatch(cli_nobench: Cli) -> None:
    dev = FakeDevice("2")
    try:
        with pytest.raises(meeso.ProtocolMismatchError, match="meeso flash"):
            meeso.connect(dev.port)
        r = cli_nobench("info", "--port", dev.port, port=False)
    finally:
        dev.close()
    assert r.code == 3 and "protocol 2" in r.err


def test_garbage_on_the_wire_costs_only_its_own_lines() -> None:
    noise = (
        b"\x00\xff garbage\r\n"  # not ASCII
        + b"ok ping tick=1*0000\r\n"  # bad CRC
        + with_crc("T 1 2 x y").encode()
        + b"\r\n"  # good CRC, bad fields
        + b"half a line without end "  # glued to the real reply: that line is lost too
        + b"\r\n"
    )
    dev = FakeDevice("1", noise=noise)
    try:
        # keep_running: this fake answers `id` only (no get/set for the safe-exit guard)
        with meeso.connect(dev.port, timeout_s=0.5, keep_running=True) as rig:
            assert rig.identify().fw == "9.9"
            assert rig.transport.malformed >= 4
            assert isinstance(rig.transport.last_malformed, meeso.MalformedLine)
    finally:
        dev.close()


def test_vanished_port_gives_a_clear_error(native_lib: str) -> None:
    bench = VirtualBench(seed=2).start()
    rig = meeso.connect(bench.port, timeout_s=0.3)
    try:
        bench.stop()  # the "USB cable" is gone: the pty's other end closes
        with pytest.raises((meeso.ConnectionLost, meeso.ReplyTimeout)) as exc:
            for _ in range(20):
                rig.ping()
                time.sleep(0.05)
        assert isinstance(exc.value, meeso.ConnectionLost), exc.value
        assert "went away" in str(exc.value)
    finally:
        rig.close()


def test_never_1200_baud() -> None:
    from meeso.device.transport import open_serial

    with pytest.raises(meeso.UsageError, match="erases"):
        open_serial("loop://", baudrate=1200)


@pytest.mark.parametrize("source", ["dipole", "sim"])
def test_calibrated_bench_reads_the_true_magnet_angle(source: str, native_lib: str) -> None:
    from meeso.vbench.field_sources import load_source

    bench = VirtualBench(load_source(source), seed=6)
    assert bench.calibrate_from_source()
    bench.start()

    def angle_errors(rig: meeso.Rig) -> list[float]:
        assert _wait(lambda: rig.status().lock == "locked", 6.0)
        errs = []
        for _ in range(5):
            st = rig.status()
            truth = bench.magnet_angle_at_tick(st.tick + 1)  # theta is for the next edge
            errs.append(abs(math.remainder(st.theta_rad - truth, 2 * math.pi)))
        return errs

    try:
        with meeso.connect(bench.port, reapply=True) as rig:
            assert max(angle_errors(rig)) < 0.06
            # after a reset (the device's tick restarts) the re-applied calibration
            # reads the same magnet again
            rig.adopt(rig.params())
            bench.reset_device()
            assert _wait(lambda: rig.device_resets == 1)
            assert rig.wait_reapplied()
            assert rig.reapply_errors == []
            assert max(angle_errors(rig)) < 0.06
            # the frequency estimate settles on the magnet's 1 Hz within a turn or two
            assert _wait(lambda: abs(rig.status().freq_hz - 1.0) < 0.01, 4.0)
    finally:
        bench.stop()


def test_refused_stream_rate_leaves_telemetry_off(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        with pytest.raises(meeso.DeviceError) as exc:
            rig.stream(5000)
        assert exc.value.name == "E_RANGE" and exc.value.code == 3
        assert "allowed" in str(exc.value)
        assert not rig.transport.telemetry_enabled.is_set()
        assert rig.get("tele.rate_hz") == 0


def test_keepalive_holds_off_the_host_timeout(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.set("sup.host_timeout_ms", 300)
        rig.start_keepalive(0.05)
        rig.dc(1.0)
        time.sleep(0.6)  # twice the timeout: only the keepalive's pings feed it
        st = rig.status()
        assert st.mode == "dc" and not st.latched & 0x20
        rig.stop_keepalive()
        # silence: the device's supervisor turns the output off by itself
        bench_state = lambda: bench.state()  # noqa: E731 - reads without talking to the device
        assert _wait(lambda: bench_state().faults_latched & 0x20, 5.0)
        st = rig.status()
        assert abs(st.v_cmd_v) < 0.002 and st.latched & 0x20


def test_every_reset_is_counted_and_the_callback_gets_the_rig(bench: VirtualBench) -> None:
    calls: list[tuple[object, str | None, str]] = []
    with meeso.connect(bench.port, on_reset=lambda r, old, new: calls.append((r, old, new))) as rig:
        for n in (1, 2):
            bench.reset_device()
            assert _wait(lambda n=n: rig.device_resets == n), f"reset {n} not seen"
        assert [c[0] for c in calls] == [rig, rig]
        assert calls[1][1] == calls[0][2]  # the second reset starts from the first one's boot id
        assert rig.boot_id == calls[1][2]


def test_booleans_are_written_as_0_and_1(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.set("delay.invert", True)
        assert int(rig.get("delay.invert")) == 1
        rig.set("delay.invert", False)
        assert int(rig.get("delay.invert")) == 0
