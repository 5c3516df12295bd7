"""Calibration round trips through the host's own calibration code (meeso.tools.calibrate).

`calibrate sensor`: the ellipse fit of the streamed raw field, written as cal.*,
must recover the bench geometry's calibration (offset within 1 % of the field
amplitude; the whitened angle equal to the geometry's up to a constant within
1 deg) and make the firmware's theta turn with the magnet (theta - magnet angle
constant within 1.5 deg over a turn). On a rig: the same fit and the uniform
turn of theta, measured in the sensor stream.

`calibrate output`: a stage with 15 % more gain than nominal (so +3 V commanded
under the default calibration would put 3.45 V on the IPMC); the "voltmeter" is
the bench's amplifier model of the code on the DAC; after the round trip a DC
command lands within one code step at the IPMC and +-3 V commands stay within
3 V there.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from meeso.tools.calibrate import calibrate_output, calibrate_sensor

from .support.amplifier import Amplifier
from .support.dut import Dut, wrap_pi
from .support.phase import CAL_NAMES, device_calibration, field_angles_rad, reference


@pytest.mark.rig_magnet
def test_calibrate_sensor_recovers_the_geometry(dut: Dut) -> None:
    result = calibrate_sensor(dut.rig, revolutions=2.0, duration_s=2.5)
    assert result.revolutions >= 1.9
    assert result.residual_rms < 0.02
    cal = device_calibration(dut.rig)
    for name in CAL_NAMES[:6]:  # what was written is what the fit said
        assert cal[name] == pytest.approx(getattr(result, name), rel=1e-5, abs=1e-9)

    if dut.model is not None:
        truth = dut.model.calibration()
        angles = np.linspace(0.0, 2 * math.pi, 360, endpoint=False)
        b = np.asarray(dut.model.geometry.field_ut(angles))
        amplitude = float(np.ptp(b[:, 0]) / 2)
        assert abs(cal["offset_x_ut"] - truth.offset_x_ut) < 0.01 * amplitude
        assert abs(cal["offset_y_ut"] - truth.offset_y_ut) < 0.01 * amplitude
        # the two calibrations applied to field points on the true ellipse
        fitted = field_angles_rad(b[:, 0], b[:, 1], cal)
        truth_cal = {n: float(getattr(truth, n)) for n in CAL_NAMES}
        geometric = field_angles_rad(b[:, 0], b[:, 1], truth_cal)
        diff = np.degrees(np.angle(np.exp(1j * (fitted - geometric))))
        spread = float(np.ptp(np.unwrap(np.radians(diff))) * 180 / math.pi)
        print(f"\nfit vs geometry: whitened angle differs by a constant +-{spread / 2:.3f} deg")
        assert spread < 2.0

    # The firmware reads the magnet with the written calibration.
    rec = dut.record(1000, skip_ticks=300)
    locked = [f for f in rec.frames if f.lock == 2]
    assert len(locked) > 900, "no lock with the fitted calibration"
    angle_at = reference(dut, locked)
    err = np.unwrap([wrap_pi(f.theta_rad - angle_at(f.tick)) for f in locked])
    spread_deg = math.degrees(float(np.ptp(err)))
    print(f"theta - magnet angle: spread {spread_deg:.3f} deg over a turn")
    assert spread_deg < 1.5


@pytest.mark.rig_loopback
@pytest.mark.bench_only("output-calibration")
def test_calibrate_output_round_trip(dut: Dut) -> None:
    bench = dut.require_bench("output-calibration")
    amp = Amplifier(gain_scale=1.15)

    def dac_now() -> int:
        dut.wait_ticks(3)  # the code has reached the DAC edge
        return bench.state().dac_code

    def voltmeter(prompt: str) -> float:
        return float(amp.static_volts(dac_now()))

    dut.rig.dc(3.0)
    before = float(amp.static_volts(dac_now()))
    assert before > 3.3, "the test stage must over-drive under the default calibration"
    result = calibrate_output(dut.rig, ask=voltmeter)
    assert dut.rig.status().mode == "off"
    assert result.code_a != result.code_b
    for target_v in (2.0, -1.0, 3.0, -3.0):
        dut.rig.dc(target_v)
        at_ipmc = float(amp.static_volts(dac_now()))
        step_v = amp.gain_v_per_v * 2.2 / 4095
        print(f"\ndc {target_v:+.1f} V -> {at_ipmc:+.4f} V at the IPMC")
        if abs(target_v) < 3.0:
            assert at_ipmc == pytest.approx(target_v, abs=step_v)
        assert abs(at_ipmc) <= 3.0
    dut.rig.off()
