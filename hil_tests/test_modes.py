"""Every mode: set, read back (`get`), and seen in telemetry (the commanded volts)."""

from __future__ import annotations

import pytest

from .support.dut import Dut, Recording
from .support.phase import analyse_sine, analyse_square, reference

ZERO_V_TOL = 0.002  # half a DAC code of the default calibration is 0.73 mV


def _phase_limit_deg(dut: Dut, rec: Recording) -> float:
    """3 deg, plus the lag of a rig's sensor-stream reference at the speed it turns."""
    f_hz = abs(rec.frames[-1].freq_hz)
    return 3.0 + dut.reference_slack_ticks * 360.0 * f_hz / 1000.0


def _levels(values: list[float], tol: float = 0.002) -> list[float]:
    out: list[float] = []
    for v in sorted(values):
        if not out or v - out[-1] > tol:
            out.append(v)
    return out


def test_off_reads_back_and_streams_zero_volts(dut: Dut) -> None:
    dut.rig.dc(1.0)
    dut.rig.off()
    assert dut.rig.get("mode") == "off"
    rec = dut.record(200)
    assert rec.frames, "no telemetry"
    assert max(abs(f.v_cmd_v) for f in rec.frames) < ZERO_V_TOL


@pytest.mark.parametrize("voltage_v", [-3.0, -1.25, 0.5, 3.0])
def test_dc_set_read_back_and_streamed(dut: Dut, voltage_v: float) -> None:
    reply = dut.rig.dc(voltage_v)
    assert float(reply.text("voltage_v")) == pytest.approx(voltage_v, abs=1e-6)
    assert dut.rig.get("mode") == "dc"
    assert dut.rig.get("dc.voltage_v") == pytest.approx(voltage_v, abs=1e-6)
    rec = dut.record(100, skip_ticks=5)
    volts = [f.v_cmd_v for f in rec.frames]
    # the applied volts are those of the nearest DAC code: within one code step
    assert all(abs(v - voltage_v) <= 6.0 / 4095 for v in volts), (min(volts), max(volts))


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_sine_set_read_back_and_streamed(dut: Dut) -> None:
    dut.apply_geometry_calibration()
    dut.rig.sine(amplitude_v=2.0, phase_deg=90.0, offset_v=0.5)
    assert dut.rig.get("mode") == "sine"
    assert dut.rig.get("sine.amplitude_v") == pytest.approx(2.0)
    assert dut.rig.get("sine.phase_deg") == pytest.approx(90.0)
    assert dut.rig.get("sine.offset_v") == pytest.approx(0.5)
    rec = dut.record(1200, skip_ticks=1500)  # lock first (<= 1.5 turns at 1 Hz)
    locked = [f.v_cmd_v for f in rec.frames if f.lock == 2]
    assert len(locked) > 1000, "the tracker did not lock"
    # a sine from offset - A to offset + A: both extremes reached, none exceeded
    assert max(locked) == pytest.approx(2.5, abs=0.02)
    assert min(locked) == pytest.approx(-1.5, abs=0.02)
    assert len(_levels(locked)) > 50
    # ...and in phase: it rises through the offset where theta + 90 deg = 0 (Eq. 10)
    report = analyse_sine(rec.frames, reference(dut, rec.frames), 90.0, 0.5)
    assert len(report.edge_errors_deg) >= 2, "no zero crossings"
    assert report.edge_rms_deg <= _phase_limit_deg(dut, rec), report.edge_errors_deg


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_square_set_read_back_and_streamed(dut: Dut) -> None:
    dut.apply_geometry_calibration()
    dut.rig.square(amplitude_v=2.5, phase_deg=270.0, duty=0.25)
    assert dut.rig.get("mode") == "square"
    assert dut.rig.get("square.amplitude_v") == pytest.approx(2.5)
    assert dut.rig.get("square.phase_deg") == pytest.approx(270.0)
    assert dut.rig.get("square.duty") == pytest.approx(0.25)
    rec = dut.record(2000, skip_ticks=1500)
    locked = [f.v_cmd_v for f in rec.frames if f.lock == 2]
    assert len(locked) > 1800, "the tracker did not lock"
    levels = _levels(locked)
    assert len(levels) == 2 and levels[0] == pytest.approx(0.0, abs=ZERO_V_TOL)
    assert levels[1] == pytest.approx(2.5, abs=6.0 / 4095)
    high = sum(1 for v in locked if v > 1.0) / len(locked)
    assert high == pytest.approx(0.25, abs=0.02)  # the duty, over two whole turns
    report = analyse_square(rec.frames, reference(dut, rec.frames), 270.0, 0.25)
    assert len(report.edge_errors_deg) >= 3, "too few edges"
    assert report.edge_rms_deg <= _phase_limit_deg(dut, rec), report.edge_errors_deg


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_delay_set_read_back_and_streamed(dut: Dut) -> None:
    dut.apply_geometry_calibration()
    dut.rig.delay(samples=300, amplitude_v=2.0)
    assert dut.rig.get("mode") == "delay"
    assert dut.rig.get("delay.samples") == 300
    assert dut.rig.get("delay.amplitude_v") == pytest.approx(2.0)
    rec = dut.record(2000, skip_ticks=400)  # the delay line fills in 300 ticks
    volts = [f.v_cmd_v for f in rec.frames]
    levels = _levels(volts)
    assert len(levels) == 2, levels
    assert levels[0] == pytest.approx(0.0, abs=ZERO_V_TOL)
    assert levels[1] == pytest.approx(2.0, abs=6.0 / 4095)
    high = sum(1 for v in volts if v > 1.0) / len(volts)
    assert high == pytest.approx(0.5, abs=0.03)


def test_mode_command_keeps_the_keys_left_out(dut: Dut) -> None:
    dut.rig.square(amplitude_v=1.5, phase_deg=90.0, duty=0.4)
    dut.rig.off()
    dut.rig.square(phase_deg=180.0)
    assert dut.rig.get("square.amplitude_v") == pytest.approx(1.5)
    assert dut.rig.get("square.duty") == pytest.approx(0.4)
    assert dut.rig.get("square.phase_deg") == pytest.approx(180.0)


def test_mode_parameter_switches_the_law(dut: Dut) -> None:
    dut.rig.set("dc.voltage_v", -2.0)
    assert dut.rig.set("mode", "dc") == "dc"
    rec = dut.record(50, skip_ticks=3)
    assert all(abs(f.v_cmd_v + 2.0) <= 6.0 / 4095 for f in rec.frames)
    assert dut.rig.set("mode", "off") == "off"
    assert dut.rig.status().mode == "off"
