"""Field sources for the virtual bench: what the emulated MLX90393 sees.

A source has `field_at(t_s) -> (bx_ut, by_ut, bz_ut)` in the sensor's frame
and `magnet_angle_rad(t_s)`, the true angle turned by the actuation magnet
(positive in the drive sense), which tests compare the firmware against.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from ..errors import UsageError

FieldTuple = tuple[float, float, float]


@runtime_checkable
class FieldSource(Protocol):
    def field_at(self, t_s: float) -> FieldTuple: ...

    def magnet_angle_rad(self, t_s: float) -> float: ...


@dataclass
class RotatingDipole:
    """A point dipole turning at freq_hz, the sensor in its plane of rotation.

    In the plane, a dipole at angle theta gives (2k cos theta, -k sin theta)
    along/across the line to the sensor: an ellipse with axes 2:1 traversed
    against the magnet. The sensor's Y axis points across the line the other
    way, so the sensor sees (2k cos theta, +k sin theta): Y minus its midpoint
    is proportional to +sin(theta), the orientation the DELAY law's defaults
    (delay.axis = y) assume.
    """

    freq_hz: float = 1.0
    k_ut: float = 750.0
    offset_ut: FieldTuple = (40.0, -25.0, 180.0)  # earth field + sensor offset

    def magnet_angle_rad(self, t_s: float) -> float:
        return 2.0 * math.pi * self.freq_hz * t_s

    def field_at(self, t_s: float) -> FieldTuple:
        theta = self.magnet_angle_rad(t_s)
        ox, oy, oz = self.offset_ut
        return (2.0 * self.k_ut * math.cos(theta) + ox, self.k_ut * math.sin(theta) + oy, oz)

    def calibration_params(self) -> dict[str, float]:
        """The cal.* that make the firmware read this magnet's angle (from the geometry)."""
        ox, oy, _ = self.offset_ut
        return {
            "cal.offset_x_ut": ox,
            "cal.offset_y_ut": oy,
            "cal.w_xx": 1.0 / (2.0 * self.k_ut),
            "cal.w_xy": 0.0,
            "cal.w_yx": 0.0,
            "cal.w_yy": 1.0 / self.k_ut,
            "cal.zero_rad": 0.0,
        }


class CallableSource:
    """Wraps a bare `field_at(t_s)` callable (true angle unknown: NaN)."""

    def __init__(self, fn: Callable[[float], FieldTuple]) -> None:
        self._fn = fn

    def field_at(self, t_s: float) -> FieldTuple:
        bx, by, bz = self._fn(t_s)
        return (float(bx), float(by), float(bz))

    def magnet_angle_rad(self, t_s: float) -> float:
        return math.nan


def calibration_params(source: object) -> dict[str, float] | None:
    """The source's geometric calibration as cal.* parameters, if it knows one."""
    if isinstance(source, SteeredMagnet):
        source = source.source
    fn = getattr(source, "calibration_params", None)
    if callable(fn):
        return dict(fn())
    cal = getattr(source, "calibration", None)  # meeso_sim.bench_model.BenchModel
    if callable(cal):
        params = cal().as_params()
        return {str(k): float(v) for k, v in params.items()}
    return None


def as_source(obj: FieldSource | Callable[[float], FieldTuple] | None) -> FieldSource:
    if obj is None:
        return RotatingDipole()
    if isinstance(obj, FieldSource):
        return obj
    if callable(obj):
        return CallableSource(obj)
    raise UsageError(f"{obj!r} is not a field source (needs field_at(t_s))")


def load_source(name: str) -> FieldSource:
    """`dipole` (built in) or `sim` (meeso_sim.bench_model, the simulator's geometry)."""
    if name == "dipole":
        return RotatingDipole()
    if name == "sim":
        try:
            from meeso_sim import bench_model
        except ImportError as exc:
            raise UsageError(f"the simulator's bench model is not available ({exc})") from exc
        for attr in ("BenchModel", "default_model", "default"):
            factory = getattr(bench_model, attr, None)
            if factory is not None:
                return as_source(factory())
        return as_source(bench_model)  # a module with field_at/magnet_angle_rad
    raise UsageError(f"unknown field source {name!r}; use 'dipole' or 'sim'")


class SteeredMagnet:
    """A source whose magnet can be stopped, held at an angle or re-timed while the bench runs.

    The wrapped source turns at a constant base frequency (the bench's sources
    do: 1 Hz); its field at magnet angle a is its field at the time it reaches
    a. So the wrapper maps bench time t to the source's own time tau(t),
    piecewise linear: rate hz/base_hz, 0 while held. The true angle reported to
    tests stays the angle the sensor sees.
    """

    def __init__(self, source: FieldSource, *, hz: float | None = None) -> None:
        self.source = source
        a0 = source.magnet_angle_rad(0.0)
        self.base_hz = (source.magnet_angle_rad(1.0) - a0) / (2.0 * math.pi)
        if not math.isfinite(self.base_hz) or abs(self.base_hz) < 1e-9:
            raise UsageError("this field source's magnet does not turn; it cannot be steered")
        self._angle0_rad = a0
        self._segments: list[tuple[float, float, float]] = [(0.0, 0.0, 1.0)]  # t, tau, rate
        self.hz = self.base_hz
        if hz is not None:
            self.set(0.0, hz=hz)

    def _tau(self, t_s: float) -> float:
        t0, tau0, rate = self._segments[0]
        for seg in self._segments:
            if t_s >= seg[0]:
                t0, tau0, rate = seg
        return tau0 + (t_s - t0) * rate

    def set(self, t_s: float, *, hz: float | None = None, angle_deg: float | None = None) -> None:
        """From bench time t_s on: turn at hz (0 holds still), starting from angle_deg if given."""
        tau = self._tau(t_s)
        if angle_deg is not None:
            # the source time at which it reaches angle_deg (mod one turn, nearest ahead)
            tau = (math.radians(angle_deg) - self._angle0_rad) / (2.0 * math.pi * self.base_hz)
        if hz is not None:
            self.hz = hz
        self._segments = [s for s in self._segments if s[0] < t_s]
        self._segments.append((t_s, tau, self.hz / self.base_hz))

    def angle_deg(self, t_s: float) -> float:
        return math.degrees(self.magnet_angle_rad(t_s)) % 360.0

    def magnet_angle_rad(self, t_s: float) -> float:
        return self.source.magnet_angle_rad(self._tau(t_s))

    def field_at(self, t_s: float) -> FieldTuple:
        return self.source.field_at(self._tau(t_s))
