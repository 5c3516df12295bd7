"""Sensor placement: range, the DELAY-law sign condition, and the default calibration."""

from __future__ import annotations

import numpy as np
from meeso_sim.sensor import SensorGeometry, calibration_from_samples, default_calibration

ANGLES = np.linspace(0, 2 * np.pi, 1000, endpoint=False)


def test_field_is_inside_the_range_and_well_above_noise() -> None:
    geo = SensorGeometry()
    b = geo.field_ut(ANGLES)
    assert np.abs(b).max() < 0.8 * geo.params.range_ut
    for axis in (0, 1):
        amplitude = np.ptp(b[:, axis]) / 2
        assert 500 <= amplitude <= 3000, amplitude


def test_chip_y_minus_midpoint_is_proportional_to_plus_sin_angle() -> None:
    b = SensorGeometry().field_ut(ANGLES)
    y = b[:, 1] - 0.5 * (b[:, 1].max() + b[:, 1].min())
    gain = np.dot(y, np.sin(ANGLES)) / np.dot(np.sin(ANGLES), np.sin(ANGLES))
    assert gain > 0
    np.testing.assert_allclose(y, gain * np.sin(ANGLES), atol=1e-6 * abs(gain))


def test_default_calibration_reads_the_magnet_angle() -> None:
    geo = SensorGeometry()
    cal = default_calibration(geo)
    a = np.linspace(-7.0, 7.0, 333)
    b = geo.field_ut(a)
    err = np.angle(np.exp(1j * (cal.angle_rad(b[:, 0], b[:, 1]) - a)))
    assert np.abs(err).max() < 1e-6
    assert all(-1 <= v <= 1 for k, v in cal.as_params().items() if k.startswith("cal.w_"))


def test_moment_fit_recovers_a_hand_made_ellipse() -> None:
    centre = np.array([120.0, -40.0])
    m = np.array([[900.0, 200.0], [-150.0, 1400.0]])
    a = np.linspace(0, 4 * np.pi, 800, endpoint=False)
    b = centre + (m @ np.stack([np.cos(a), np.sin(a)])).T
    cal = calibration_from_samples(b, a)
    np.testing.assert_allclose([cal.offset_x_ut, cal.offset_y_ut], centre, atol=1e-9)
    w = np.array([[cal.w_xx, cal.w_xy], [cal.w_yx, cal.w_yy]])
    q = w @ m  # whitening makes the ellipse a unit circle: W M is orthogonal
    np.testing.assert_allclose(q @ q.T, np.eye(2), atol=1e-9)
    err = np.angle(np.exp(1j * (cal.angle_rad(b[:, 0], b[:, 1]) - a)))
    assert np.abs(err).max() < 1e-9
