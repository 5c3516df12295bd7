"""What the real-time virtual bench (meeso.vbench) needs: the field at the sensor for the
default geometry and a frequency schedule, and the true magnet angle, cheap per call
(plain floats, no arrays: called once per ms)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from .magnet import FrequencySchedule
from .params import DEFAULT, MU0, SimParams
from .sensor import CHIP_AXES, Calibration, SensorGeometry, default_calibration


class BenchModel:
    def __init__(
        self,
        frequency_hz: Sequence[Sequence[float]] | float = 1.0,
        params: SimParams = DEFAULT,
        *,
        angle_offset_rad: float = 0.0,
    ) -> None:
        self.schedule = FrequencySchedule(frequency_hz)
        self.geometry = SensorGeometry(params.sensor, params.actuator.moment_am2)
        self.angle_offset_rad = angle_offset_rad
        rx, ry, rz = (float(v) for v in self.geometry.position_m)
        r2 = rx * rx + ry * ry + rz * rz
        self._r = (rx, ry, rz)
        self._r2 = r2
        self._k = MU0 / (4 * math.pi) * params.actuator.moment_am2 / (r2 * r2 * math.sqrt(r2))
        self._axes = [tuple(float(v) for v in row) for row in CHIP_AXES]
        self._bg = tuple(float(v) for v in params.sensor.background_ut)
        # the schedule is piecewise constant: keep its segments as floats for a cheap lookup
        self._t = [float(v) for v in self.schedule.t_s]
        self._f = [float(v) for v in self.schedule.f_hz]
        self._a = [float(v) for v in self.schedule.angle_rad(self.schedule.t_s)]

    def magnet_angle_rad(self, t_s: float) -> float:
        """True magnet angle (rad, unwrapped, drive sense) at t_s."""
        i = 0
        for j, tj in enumerate(self._t):
            if t_s >= tj:
                i = j
        return self._a[i] + (t_s - self._t[i]) * self._f[i] * 2 * math.pi + self.angle_offset_rad

    def frequency_hz(self, t_s: float) -> float:
        i = 0
        for j, tj in enumerate(self._t):
            if t_s >= tj:
                i = j
        return self._f[i]

    def field_at(self, t_s: float) -> tuple[float, float, float]:
        """True field at the sensor (µT) in the chip's X/Y/Z frame at t_s."""
        a = self.magnet_angle_rad(t_s)
        mx, my, mz = math.cos(a), 0.0, -math.sin(a)
        rx, ry, rz = self._r
        mr = mx * rx + my * ry + mz * rz
        bw = (
            self._k * (3 * mr * rx - mx * self._r2),
            self._k * (3 * mr * ry - my * self._r2),
            self._k * (3 * mr * rz - mz * self._r2),
        )
        out = []
        for axis, bg in zip(self._axes, self._bg, strict=True):
            out.append(1e6 * (axis[0] * bw[0] + axis[1] * bw[1] + axis[2] * bw[2]) + bg)
        return out[0], out[1], out[2]

    def calibration(self) -> Calibration:
        """The cal.* values that make the firmware read this magnet's angle."""
        return default_calibration(self.geometry)

    def calibration_params(self) -> dict[str, float]:
        """The same as {"cal.offset_x_ut": ...}, the form meeso.vbench applies."""
        return self.calibration().as_params()


_DEFAULT: BenchModel | None = None


def default_model() -> BenchModel:
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = BenchModel()
    return _DEFAULT


def field_at(t_s: float) -> tuple[float, float, float]:
    """Default geometry, 1 Hz: the callable meeso.vbench accepts as its field source."""
    return default_model().field_at(t_s)


def magnet_angle_rad(t_s: float) -> float:
    return default_model().magnet_angle_rad(t_s)
