"""Host disconnect mid-stream: the firmware keeps its safety rules and its loop.

The host streams 1 kHz telemetry with the output energised, then goes away
without a word (port closed; on the bench the virtual USB link also stops
carrying bytes, as on a Due whose host vanished). Meanwhile: ticks keep
counting, no tick overruns, telemetry is dropped and counted, a sensor fault
still forces 0 V (bench), and with `sup.host_timeout_ms` the output goes OFF
within the timeout + 2 ticks. After reconnecting, commands work again.
Time base: the bench's per-tick state (`VirtualBench.state()`, polled on the
bench thread while no host is connected); on a rig, `status` after reconnecting.
"""

from __future__ import annotations

import time

import meeso
import pytest
from meeso.native import NativeState

from .support.dut import Dut
from .support.faults import inject

ABSENT_TICKS = 1500


def _go_away(dut: Dut) -> None:
    """Vanish mid-stream: no `stream 0`, no goodbye."""
    if dut.bench is not None:
        bench = dut.bench
        bench.call(lambda: bench.fw.set_link(0, host_reading=False))
    dut.rig.transport.close()


def _come_back(dut: Dut) -> meeso.Rig:
    if dut.bench is not None:
        bench = dut.bench
        bench.call(lambda: bench.fw.set_link(0, host_reading=True))
        port = bench.port
    else:
        port = dut.rig.transport.port
    rig = meeso.connect(port, timeout_s=1.0, keep_running=True)
    # the host is back and stays alive: on a loaded machine two commands can be further
    # apart than a short sup.host_timeout_ms, which would switch OFF again mid-test
    rig.start_keepalive(0.05)
    dut.replace_rig(rig)  # the teardown closes (and on a rig restores) this one
    return rig


def _poll_until(dut: Dut, tick: int) -> list[NativeState]:
    """Bench states (every ~5 ms) until the firmware reaches `tick`."""
    assert dut.bench is not None
    states = [dut.bench.state()]
    deadline = time.monotonic() + 10.0 + tick / 1000.0
    while states[-1].tick < tick and time.monotonic() < deadline:
        time.sleep(0.005)
        states.append(dut.bench.state())
    return states


def test_host_vanishes_mid_stream_firmware_keeps_time_and_safety(dut: Dut) -> None:
    dut.rig.dc(2.0)
    before = dut.rig.status()
    dut.rig.request("stream 1000")
    dut.wait_ticks(100)
    _go_away(dut)
    if dut.bench is not None:
        bench = dut.bench
        states = _poll_until(dut, before.tick + ABSENT_TICKS // 2)
        assert all(abs(s.v_cmd_v - 2.0) < 0.002 for s in states[1:]), "DC changed without a host"
        first = inject(bench, "nak")  # a safety rule still holds with nobody listening
        states = _poll_until(dut, first + 50)
        assert all(s.dac_code == 2048 for s in states if s.tick >= first + 2)
        assert all(s.faults_active & 0x01 for s in states if s.tick >= first + 2)
        inject(bench, "nak", active=False)
        states = _poll_until(dut, before.tick + ABSENT_TICKS)
        ticks = [s.tick for s in states]
        assert ticks == sorted(ticks) and ticks[-1] >= before.tick + ABSENT_TICKS
        assert states[-1].overruns == 0
        assert states[-1].tele_drops > before.tele_drops, "dropped frames were not counted"
    else:
        time.sleep(ABSENT_TICKS / 1000.0)
    rig = _come_back(dut)
    after = rig.status()
    rig.request("stream 0")
    assert after.tick >= before.tick + ABSENT_TICKS, "the loop stopped without its host"
    assert after.overruns == before.overruns == 0
    assert after.tele_drops > before.tele_drops, "telemetry must be dropped and counted"
    assert rig.ping() >= after.tick  # commands work again
    rig.dc(-1.0)
    dut.wait_ticks(2)
    assert rig.status().v_cmd_v == pytest.approx(-1.0, abs=0.002)
    with rig.stream(1000, duration_s=5.0) as stream:
        frames = [f for _, f in zip(range(300), stream, strict=False)]
    assert len(frames) == 300 and stream.gaps == 0, "the stream did not come back whole"


def test_host_timeout_switches_off_within_the_timeout(dut: Dut) -> None:
    timeout_ms = 200
    assert dut.rig.set("sup.host_timeout_ms", timeout_ms) == timeout_ms
    dut.rig.dc(2.0)
    last_contact = dut.rig.status().tick  # the last line the device hears
    _go_away(dut)
    if dut.bench is not None:
        states = _poll_until(dut, last_contact + timeout_ms + 100)
        # The line is heard by tick T (its status tick), so silence exceeds the
        # timeout from tick T + timeout + 1; that tick computes 0 V, which is on
        # the DAC once tick T + timeout + 2 has run: state.tick >= T + timeout + 3
        # (state.tick counts ticks run; its dac_code is the code at the last edge).
        on_time = [s for s in states if s.tick <= last_contact + timeout_ms - 2]
        late = [s for s in states if s.tick >= last_contact + timeout_ms + 3]
        assert all(abs(s.v_cmd_v - 2.0) < 0.002 for s in on_time), "switched off too early"
        assert late, "no state after the timeout"
        assert all(s.mode == 0 and s.dac_code == 2048 for s in late), (
            f"not OFF at 0 V within {timeout_ms} ms + 2 ticks of the host's last line"
        )
        assert late[-1].faults_latched & 0x20
    else:
        time.sleep(2 * timeout_ms / 1000.0)
    rig = _come_back(dut)
    st = rig.status()
    assert st.mode == "off", "the host timeout must leave the mode OFF"
    assert abs(st.v_cmd_v) < 0.002
    assert st.latched & 0x20, "host_timeout (0x20) must be latched"
    rig.dc(1.0)  # a new command re-energises: the host is back
    dut.wait_ticks(2)  # the change has reached the tick (mailbox)
    assert rig.status().v_cmd_v == pytest.approx(1.0, abs=0.002)
    rig.set("sup.host_timeout_ms", 0)
