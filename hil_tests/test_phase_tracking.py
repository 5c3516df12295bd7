"""Output phase against the magnet angle: several constant speeds and frequency steps.

SQUARE (Eq. 11, phi = 270 deg) after lock: theta within 3 deg RMS of the magnet
angle at the DAC edge, every output edge within 3 deg RMS of where Eq. 11 puts
it, and lock within 1.5 revolutions. Reference angle: the bench's true angle;
on a rig, the angle in the sensor stream (support/phase.py). Time base:
1 kHz telemetry, one frame per device tick.
"""

from __future__ import annotations

import pytest
from meeso import TelemetryFrame
from meeso_sim.bench_model import BenchModel

from .conftest import DutFactory
from .support.phase import analyse_square, first_locked_tick, reference

PHASE_DEG = 270.0
SPEEDS_HZ = [0.25, 0.5, 1.0, 2.0, 4.0]
RMS_LIMIT_DEG = 3.0


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "magnet_hz" in metafunc.fixturenames:
        on_rig = metafunc.config.getoption("--port") is not None
        # On a rig the magnet turns as its motor is set: one run at that speed.
        metafunc.parametrize("magnet_hz", [None] if on_rig else SPEEDS_HZ)


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_square_phase_at_constant_speed(dut_factory: DutFactory, magnet_hz: float | None) -> None:
    dut = dut_factory(BenchModel(magnet_hz) if magnet_hz is not None else None)
    dut.apply_geometry_calibration()  # resets the tracker: lock is timed from here
    dut.rig.square(amplitude_v=3.0, phase_deg=PHASE_DEG, duty=0.5)
    turn_ticks = round(1000 / magnet_hz) if magnet_hz else 1000
    settle_ticks = turn_ticks // 4
    measure_ticks = max(turn_ticks * 3 // 2, 1000)  # three output edges at least

    def enough(frames: list[TelemetryFrame]) -> bool:
        lock = first_locked_tick(frames)
        return lock is not None and frames[-1].tick >= lock + settle_ticks + measure_ticks

    rec = dut.record(int(1.5 * turn_ticks) + settle_ticks + measure_ticks, until=enough)
    assert rec.seq_gaps == 0 and rec.host_drops == 0, "telemetry lost frames"
    lock_tick = first_locked_tick(rec.frames)
    assert lock_tick is not None, "never locked"
    assert lock_tick - rec.frames[0].tick <= 1.5 * turn_ticks, "lock took over 1.5 turns"
    settled = [f for f in rec.frames if f.tick >= lock_tick + settle_ticks]
    report = analyse_square(settled, reference(dut, settled), PHASE_DEG)
    print(
        f"\n{magnet_hz or 'rig'} Hz: lock after {lock_tick - rec.frames[0].tick} ticks, "
        f"theta RMS {report.theta_rms_deg:.2f} deg (max {report.theta_max_deg:.2f}), "
        f"{len(report.edge_errors_deg)} edges RMS {report.edge_rms_deg:.2f} deg"
    )
    assert report.locked_frames == len(settled), "lost lock at a constant speed"
    f_hz = magnet_hz or abs(sorted(f.freq_hz for f in settled)[len(settled) // 2])
    limit = RMS_LIMIT_DEG + dut.reference_slack_ticks * 360.0 * f_hz / 1000.0
    assert report.theta_rms_deg <= limit
    assert len(report.edge_errors_deg) >= 3, "too few output edges"
    assert report.edge_rms_deg <= limit


@pytest.mark.rig_magnet
@pytest.mark.bench_only("frequency-steps")
def test_square_phase_across_frequency_steps(dut_factory: DutFactory) -> None:
    """1 Hz -> 3 Hz -> 1.5 Hz: re-locked and back within 3 deg within 1.5 turns
    of the new speed after each step (on angle, not time, unlike DELAY)."""
    steps = [(0.0, 1.0), (3.0, 3.0), (5.0, 1.5)]
    model = BenchModel([list(s) for s in steps])
    dut = dut_factory(model)
    dut.apply_geometry_calibration()
    dut.rig.square(amplitude_v=3.0, phase_deg=PHASE_DEG)
    rec = dut.record(7500 - dut.device_tick())
    assert rec.seq_gaps == 0 and rec.host_drops == 0
    angle_at = reference(dut, rec.frames)
    bounds = [*(t for t, _ in steps[1:]), rec.frames[-1].tick / 1000.0]
    for (t_step, f_hz), t_end in zip(steps, bounds, strict=True):
        settle = t_step + 1.5 / f_hz
        window = [f for f in rec.frames if settle * 1000 <= f.tick < t_end * 1000 - 2]
        report = analyse_square(window, angle_at, PHASE_DEG)
        print(
            f"\nstep to {f_hz} Hz at {t_step} s: theta RMS {report.theta_rms_deg:.2f} deg, "
            f"{len(report.edge_errors_deg)} edges RMS {report.edge_rms_deg:.2f} deg"
        )
        assert len(window) > 300
        assert report.locked_frames == len(window), f"not locked 1.5 turns after {f_hz} Hz"
        assert report.theta_rms_deg <= RMS_LIMIT_DEG
        assert report.edge_errors_deg, "no output edges"
        assert report.edge_rms_deg <= RMS_LIMIT_DEG
