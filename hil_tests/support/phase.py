"""Phase analysis of a telemetry recording against a reference magnet angle.

The reference is the true angle on the bench, and on a rig the angle seen in
the sensor stream itself (the device's calibration applied on the host to the
raw field, unwrapped and fitted by a straight line over the window: a
constant-speed magnet turns linearly; the line's residual is reported).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from meeso import Rig, TelemetryFrame

from .dut import Dut, rms, wrap_pi

AngleAt = Callable[[int], float]  # frame tick -> magnet angle at that frame's DAC edge

CAL_NAMES = ("offset_x_ut", "offset_y_ut", "w_xx", "w_xy", "w_yx", "w_yy", "zero_rad")


def device_calibration(rig: Rig) -> dict[str, float]:
    return {name: float(rig.get(f"cal.{name}")) for name in CAL_NAMES}


def field_angles_rad(
    bx_ut: npt.ArrayLike, by_ut: npt.ArrayLike, cal: dict[str, float]
) -> npt.NDArray[np.float64]:
    """theta = zero + atan2(W (B - offset)), the firmware's formula, on the host."""
    dx = np.asarray(bx_ut, dtype=np.float64) - cal["offset_x_ut"]
    dy = np.asarray(by_ut, dtype=np.float64) - cal["offset_y_ut"]
    vx = cal["w_xx"] * dx + cal["w_xy"] * dy
    vy = cal["w_yx"] * dx + cal["w_yy"] * dy
    return np.asarray(cal["zero_rad"] + np.arctan2(vy, vx))


def reference(dut: Dut, frames: Sequence[TelemetryFrame]) -> AngleAt:
    """The magnet angle at each frame's DAC edge."""
    if dut.model is not None:
        offset = dut.tick_offset()
        return lambda tick: dut.true_angle_rad(dut.edge_time_s(tick, offset))
    cal = device_calibration(dut.rig)
    ticks = np.array([f.tick for f in frames], dtype=np.float64)
    bx = [f.bx_ut for f in frames]
    by = [f.by_ut for f in frames]
    angles = np.unwrap(field_angles_rad(bx, by, cal))
    slope, icept = np.polyfit(ticks, angles, 1)
    return lambda tick: float(slope * (tick + 2) + icept)


@dataclass(frozen=True)
class PhaseReport:
    theta_rms_deg: float
    theta_max_deg: float
    edge_errors_deg: list[float]
    locked_frames: int

    @property
    def edge_rms_deg(self) -> float:
        return rms(self.edge_errors_deg)


def analyse_square(
    frames: Sequence[TelemetryFrame], angle_at: AngleAt, phase_deg: float, duty: float = 0.5
) -> PhaseReport:
    """theta error and the error of every output edge, in degrees of magnet angle.

    Eq. 11 (with duty): the output is high while wrap(theta + phi) < duty * 2 pi,
    so a rising edge belongs at wrap(theta + phi) = 0 and a falling one at
    duty * 2 pi. An edge is seen at the first frame of the new level; the true
    crossing lies within the tick before it, so the error is measured half a
    tick earlier (at 4 Hz a tick is 1.44 degrees)."""
    phi = math.radians(phase_deg)
    locked = [f for f in frames if f.lock == 2]
    theta_err = [math.degrees(wrap_pi(f.theta_rad - angle_at(f.tick))) for f in locked]
    edges: list[float] = []
    for prev, f in itertools.pairwise(locked):
        if f.tick != prev.tick + 1:
            continue  # a gap: the edge's tick is unknown
        rising = prev.v_cmd_v < 0.5 * f.v_cmd_v
        falling = f.v_cmd_v < 0.5 * prev.v_cmd_v
        if not (rising or falling):
            continue
        a = 0.5 * (angle_at(prev.tick) + angle_at(f.tick)) + phi
        target = 0.0 if rising else duty * 2.0 * math.pi
        edges.append(math.degrees(wrap_pi(a - target)))
    return PhaseReport(
        theta_rms_deg=rms(theta_err),
        theta_max_deg=max((abs(e) for e in theta_err), default=math.nan),
        edge_errors_deg=edges,
        locked_frames=len(locked),
    )


def analyse_sine(
    frames: Sequence[TelemetryFrame], angle_at: AngleAt, phase_deg: float, offset_v: float = 0.0
) -> PhaseReport:
    """theta error and the error of every zero crossing of the sine around its offset, in
    degrees of magnet angle.

    Eq. 10: V = offset + A sin(theta + phi), so V rises through the offset where
    wrap(theta + phi) = 0 and falls through it at pi. A crossing is seen at the first
    frame past the offset; the true crossing lies within the tick before it, so the
    error is measured half a tick earlier, as for the square's edges."""
    phi = math.radians(phase_deg)
    locked = [f for f in frames if f.lock == 2]
    theta_err = [math.degrees(wrap_pi(f.theta_rad - angle_at(f.tick))) for f in locked]
    crossings: list[float] = []
    for prev, f in itertools.pairwise(locked):
        if f.tick != prev.tick + 1:
            continue
        above_prev, above = prev.v_cmd_v >= offset_v, f.v_cmd_v >= offset_v
        if above_prev == above:
            continue
        a = 0.5 * (angle_at(prev.tick) + angle_at(f.tick)) + phi
        target = 0.0 if above else math.pi
        crossings.append(math.degrees(wrap_pi(a - target)))
    return PhaseReport(
        theta_rms_deg=rms(theta_err),
        theta_max_deg=max((abs(e) for e in theta_err), default=math.nan),
        edge_errors_deg=crossings,
        locked_frames=len(locked),
    )


def first_locked_tick(frames: Sequence[TelemetryFrame]) -> int | None:
    for f in frames:
        if f.lock == 2:
            return f.tick
    return None
