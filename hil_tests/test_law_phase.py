"""SINE and SQUARE follow the commanded phase: zero crossings and edges against Eq. 10 / 11.

For each phase of the paper's sweeps (0, 90, 180, 270 deg) the output is commanded, and
every SINE zero crossing (around its offset) and every SQUARE edge is compared with where
the equation puts it on the magnet angle: Eq. 10 rises through the offset at
wrap(theta + phi) = 0 and falls at pi, Eq. 11 rises at 0 and falls at duty * 2 pi. A wrong
phase convention (theta - phi) is 180 deg off at 90 and 270 deg.

Two references, two twins of one test: on the bench, the bench's true magnet angle; on a
rig, the sensor's calibrated angle (the device's cal.* applied on the host to the raw field
in the stream, fitted by a straight line: support/phase.py), which lags the magnet by the
age of the latest sample (`reference_slack_ticks`). Each twin skips, saying why, where its
reference does not exist. Time base: 1 kHz telemetry, one frame per tick.
"""

from __future__ import annotations

import pytest

from .support.dut import Dut
from .support.manual import manual_reason
from .support.phase import (
    PhaseReport,
    analyse_sine,
    analyse_square,
    first_locked_tick,
    reference,
)

PHASES_DEG = [0.0, 90.0, 180.0, 270.0]
RMS_LIMIT_DEG = 3.0
MAX_LIMIT_DEG = 6.0
AMPLITUDE_V = 2.0
SINE_OFFSET_V = 0.5
SQUARE_DUTY = 0.25  # unequal halves: a falling edge at the wrong angle cannot pass as a rising one
RIG_ONLY_REASON = (
    "the sensor's calibrated angle is the reference on a real rig only (run with --port and "
    "--rig-fixtures magnet,ipmc after `meeso calibrate sensor --zero-now`); on the bench the "
    "twin [bench-true-angle] checks the same crossings against the true magnet angle"
)


def _reference_for(dut: Dut, angle_ref: str) -> None:
    if angle_ref == "bench-true-angle" and not dut.is_bench:
        pytest.skip(manual_reason("true-angle"))
    if angle_ref == "rig-sensor-angle" and dut.is_bench:
        pytest.skip(RIG_ONLY_REASON)


def _turn_ticks(dut: Dut) -> int:
    """One magnet turn in ticks: the bench's 1 Hz, or the speed the rig's tracker sees."""
    if dut.model is not None:
        return round(1000 / dut.model.frequency_hz(0.0))
    f_hz = abs(dut.rig.status().freq_hz)
    assert f_hz > 0.05, f"the magnet does not turn ({f_hz:.3f} Hz): start the rig's motor"
    return round(1000 / f_hz)


def _wait_for_lock(dut: Dut, turn_ticks: int) -> None:
    rec = dut.record(2 * turn_ticks, until=lambda fr: first_locked_tick(fr) is not None)
    assert first_locked_tick(rec.frames) is not None, "the tracker did not lock in two turns"


def _check(report: PhaseReport, what: str, slack_deg: float, min_crossings: int) -> None:
    errs = report.edge_errors_deg
    print(
        f"\n{what}: {len(errs)} crossings, RMS {report.edge_rms_deg:.2f} deg, "
        f"max {max((abs(e) for e in errs), default=float('nan')):.2f} deg, "
        f"theta RMS {report.theta_rms_deg:.2f} deg"
    )
    assert len(errs) >= min_crossings, f"{what}: {len(errs)} crossings, want {min_crossings}"
    assert report.edge_rms_deg <= RMS_LIMIT_DEG + slack_deg, f"{what}: errors {errs}"
    assert max(abs(e) for e in errs) <= MAX_LIMIT_DEG + slack_deg, f"{what}: errors {errs}"


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
@pytest.mark.parametrize("angle_ref", ["bench-true-angle", "rig-sensor-angle"])
@pytest.mark.parametrize("law", ["sine", "square"])
def test_crossings_follow_the_commanded_phase(dut: Dut, law: str, angle_ref: str) -> None:
    _reference_for(dut, angle_ref)
    dut.apply_geometry_calibration()
    turn = _turn_ticks(dut)
    slack_deg = dut.reference_slack_ticks * 360.0 / turn
    for phase_deg in PHASES_DEG:
        if law == "sine":
            dut.rig.sine(amplitude_v=AMPLITUDE_V, phase_deg=phase_deg, offset_v=SINE_OFFSET_V)
        else:
            dut.rig.square(amplitude_v=AMPLITUDE_V, phase_deg=phase_deg, duty=SQUARE_DUTY)
        if phase_deg == PHASES_DEG[0]:
            _wait_for_lock(dut, turn)
        rec = dut.record(2 * turn, skip_ticks=5)
        assert rec.seq_gaps == 0 and rec.host_drops == 0, "telemetry lost frames"
        assert all(f.lock == 2 for f in rec.frames), "lost lock at a constant speed"
        angle_at = reference(dut, rec.frames)
        if law == "sine":
            report = analyse_sine(rec.frames, angle_at, phase_deg, SINE_OFFSET_V)
        else:
            report = analyse_square(rec.frames, angle_at, phase_deg, SQUARE_DUTY)
        _check(report, f"{law} phi={phase_deg:g} deg ({angle_ref})", slack_deg, 3)
