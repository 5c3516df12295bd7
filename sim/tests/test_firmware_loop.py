"""The native firmware in the loop: configured through the protocol, the DELAY law's phase."""

from __future__ import annotations

import numpy as np
import pytest
from meeso.errors import OutOfRangeError
from meeso_sim.controllers import LawSpec, run_firmware, run_ideal
from meeso_sim.magnet import FrequencySchedule
from meeso_sim.sensor import SensorGeometry

T = np.arange(0.0, 6.0, 0.001)
SCHED = FrequencySchedule(1.0)
GEO = SensorGeometry()


def _field(tt: np.ndarray) -> np.ndarray:
    return GEO.field_ut(SCHED.angle_rad(tt))[None]


def _eq11_phi_3pi2(t: np.ndarray) -> np.ndarray:
    """Eq. 11 with phi = 3π/2, computed here from the paper, not from the code under test."""
    return 1.5 * (np.where(np.sin(2 * np.pi * t + 1.5 * np.pi) >= 0, 1.0, -1.0) + 1.0)


def _edge_errors(v: np.ndarray, ref: np.ndarray, after_tick: int) -> list[int]:
    e = np.nonzero(np.diff((v > 1.5).astype(int)))[0] + 1
    er = np.nonzero(np.diff((ref > 1.5).astype(int)))[0] + 1
    er = er[er > after_tick]
    assert len(er) >= 10 and len(e) >= len(er)
    return [int(e[np.argmin(np.abs(e - x))] - x) for x in er]


def test_ideal_delay_law_on_the_default_sensor_is_eq11_at_3pi_over_2() -> None:
    tr = run_ideal(LawSpec("delay"), T, SCHED, SCHED.angle_rad(T)[None])
    errs = _edge_errors(tr.v_act_v[0], _eq11_phi_3pi2(T), 300)
    assert max(abs(d) for d in errs) <= 1, errs


def test_firmware_delay_law_is_eq11_at_3pi_over_2(native_firmware_available: bool) -> None:
    tr = run_firmware(LawSpec("delay"), T, _field, [11])
    errs = _edge_errors(tr.v_act_v[0], _eq11_phi_3pi2(T), 300)
    # At exactly 1 Hz from angle 0 every Eq. 11 edge falls exactly on a tick: a tie, so the
    # DAC may switch on that tick or the next, |error| <= 1 (the acceptance line).
    assert max(abs(d) for d in errs) <= 1, errs
    levels = set(np.round(tr.v_act_v[0, 300:], 1))
    assert levels <= {0.0, 3.0}, levels


def test_firmware_delay_law_edges_are_on_time_between_ticks(
    native_firmware_available: bool,
) -> None:
    """Half a tick away from a tie, every edge must land on the first tick after Eq. 11's:
    a systematic 1 ms skew anywhere (sensor timing, DAC edge, trace alignment) fails it."""
    offset_s = 0.0005

    def field(tt: np.ndarray) -> np.ndarray:
        return GEO.field_ut(SCHED.angle_rad(tt + offset_s))[None]

    for seed in (11, 12):
        tr = run_firmware(LawSpec("delay"), T, field, [seed])
        errs = _edge_errors(tr.v_act_v[0], _eq11_phi_3pi2(T + offset_s), 300)
        assert set(errs) == {0}, errs


def test_firmware_dc_goes_through_dac_and_stage(native_firmware_available: bool) -> None:
    tr = run_firmware(LawSpec("dc", dc_voltage_v=2.0), T[:500], _field, [5])
    assert tr.dac_code is not None
    np.testing.assert_allclose(tr.v_act_v[0, 10:], 2.0, atol=2e-3)
    assert abs(tr.v_act_v[0, 0]) < 2e-3  # OFF until the command has reached the tick


def test_firmware_sine_follows_the_magnet_angle(native_firmware_available: bool) -> None:
    tr = run_firmware(LawSpec("sine", amplitude_v=3.0, phase_deg=0.0), T, _field, [6])
    expected = 3.0 * np.sin(SCHED.angle_rad(T))
    err = tr.v_act_v[0, 1000:] - expected[1000:]
    assert np.sqrt(np.mean(err**2)) < 0.2  # ~3 deg of phase at 3 V


def test_bad_configuration_is_refused_with_the_devices_error(
    native_firmware_available: bool,
) -> None:
    with pytest.raises(OutOfRangeError, match="E_RANGE"):
        run_firmware(LawSpec("dc", dc_voltage_v=5.0), T[:100], _field, [1])
