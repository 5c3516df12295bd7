"""Sensor faults: NAK, stuck bus, unplug (and stale data) while the output is
energised (DC 2 V, so only the supervisor stands between the fault and the IPMC).

Each must put the 0 V code on the DAC within 2 ticks, report the fault (the bit
in telemetry and status, a `! fault raised` event, latched until `clear`) and
recover by itself when the sensor is back. Time base: 1 kHz telemetry, every
frame checked. Frame n carries the code tick n computed, which the DAC takes at
the edge that starts tick n + 1. F is the first tick that runs with the fault in
place (support/faults.py); "on the DAC within 2 ticks" = at the edge starting
tick F + 1, so frames F onwards must carry the 0 V code.
On a rig these are manual steps (docs/testing.md); the bench's emulated bus
and sensor inject them.
"""

from __future__ import annotations

import pytest
from meeso import TelemetryFrame
from meeso.vbench import VirtualBench

from .support.dut import Dut
from .support.faults import inject

DC_V = 2.0
# fault -> (telemetry bit, ticks allowed until the 0 V code, step in docs/testing.md)
CASES = {
    "nak": (0x01, 2),
    "stuck_bus": (0x02, 2),
    "unplug": (0x01, 2),
    # by definition only after sup.stale_limit_ms (20) without a fresh sample, +2
    # ticks; the last fresh sample may come up to 2 ticks after the data froze
    # (the conversion in flight and the sample period)
    "stale": (0x04, 20 + 2 + 2),
}
RECOVERY_TICKS = 500


def _frames_until(it: object, last_tick: int) -> list[TelemetryFrame]:
    out: list[TelemetryFrame] = []
    for frame in it:  # type: ignore[attr-defined]
        out.append(frame)
        if frame.tick >= last_tick:
            break
    return out


def _amp_line(bench: VirtualBench, last_tick: int) -> list[tuple[int, int]]:
    """(tick, amp_enabled) as often as the bench lets us look, up to last_tick
    (the bench runs ticks in small batches, so most ticks are seen)."""
    seen: list[tuple[int, int]] = []
    while not seen or seen[-1][0] < last_tick:
        st = bench.state()
        seen.append((st.tick, st.amp_enabled))
    return seen


def _manual_step(fault: str) -> str:
    return "stuck-bus" if fault == "stuck_bus" else "sensor-nak"


@pytest.mark.parametrize(
    "fault", [pytest.param(f, marks=pytest.mark.bench_only(_manual_step(f))) for f in CASES]
)
def test_sensor_fault_zero_volts_reported_and_recovered(dut: Dut, fault: str) -> None:
    bench = dut.require_bench(_manual_step(fault))
    bit, deadline = CASES[fault]
    dut.rig.off()
    zero_code = dut.rig.status().dac_code
    dut.rig.dc(DC_V)
    with dut.rig.stream(1000, duration_s=10.0) as stream:
        it = iter(stream)
        warm = _frames_until(it, dut.device_tick() + 20)
        assert all(abs(f.v_cmd_v - DC_V) < 0.002 for f in warm[-5:]), "not energised"
        assert bench.state().amp_enabled == 1, "amplifier not enabled while energised"
        first = inject(bench, fault)
        amp = _amp_line(bench, first + deadline + 20)
        during = _frames_until(it, first + 200)
        t_clear = inject(bench, fault, active=False)
        after = _frames_until(it, t_clear + RECOVERY_TICKS)
        gaps = stream.gaps
    assert gaps == 0, "telemetry frames lost: the check needs every tick"

    late = [f for f in during if f.tick >= first + deadline - 2 and f.tick < t_clear]
    assert late, "no frames after the fault"
    energised = [(f.tick - first, f.dac_code, f.v_cmd_v) for f in late if f.dac_code != zero_code]
    assert not energised, (
        f"{fault}: output not at the 0 V code (code {zero_code}) within {deadline} ticks; "
        f"(ticks after fault, code, volts): {energised[:5]}"
    )
    assert all(f.faults & bit for f in late), f"{fault}: fault bit 0x{bit:x} not reported"
    amp_late = [(t - first, on) for t, on in amp if t >= first + deadline]
    assert amp_late, "no look at the amplifier-enable line after the deadline"
    assert not any(on for _, on in amp_late), (
        f"{fault}: amplifier still enabled {deadline} ticks after the fault "
        f"(ticks after fault, amp_enabled): {amp_late[:5]}"
    )

    st_events = []
    while not dut.rig.events.empty():
        st_events.append(dut.rig.events.get())
    raised = [e for e in st_events if e.kind == "fault" and "raised" in e.values]
    assert any(int(e.values["raised"], 16) & bit for e in raised), st_events

    zero_from = min(f.tick for f in during if f.dac_code == zero_code) - first
    back = [f for f in after if f.faults == 0 and abs(f.v_cmd_v - DC_V) < 0.002]
    assert back, f"{fault}: no recovery within {RECOVERY_TICKS} ticks of the sensor's return"
    print(
        f"\n{fault}: 0 V code from frame F+{zero_from} (allowed F+{deadline - 2}), "
        f"recovered {back[0].tick - t_clear} ticks "
        "after the sensor came back"
    )
    status = dut.rig.status()
    assert status.faults == 0 and status.latched & bit, "the fault must stay latched"
    assert status.mode == "dc", "a sensor fault must keep the mode"
    assert dut.rig.clear() & bit
    dut.wait_ticks(2)  # `clear` reaches the tick through the mailbox
    assert dut.rig.status().latched == 0


@pytest.mark.bench_only("sensor-nak")
def test_mode_commands_still_answer_during_a_sensor_fault(dut: Dut) -> None:
    bench = dut.require_bench("sensor-nak")
    dut.rig.dc(1.0)
    inject(bench, "unplug")
    dut.wait_ticks(10)
    dut.rig.dc(2.5)  # accepted (the mode is kept) but not energised while faulted
    st = dut.rig.status()
    assert st.faults & 0x01 and abs(st.v_cmd_v) < 0.002
    inject(bench, "unplug", active=False)
    deadline = dut.device_tick() + RECOVERY_TICKS
    while dut.device_tick() < deadline and abs(dut.rig.status().v_cmd_v - 2.5) > 0.002:
        dut.wait_ticks(10)
    assert dut.rig.status().v_cmd_v == pytest.approx(2.5, abs=0.002)
