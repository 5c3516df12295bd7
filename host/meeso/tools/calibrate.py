"""`calibrate sensor` (ellipse fit -> cal.*) and `calibrate output` (two-point out.cal_*)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from .. import contract
from ..device.rig import Rig, Value
from ..errors import DeviceError, UsageError
from .ellipse import CalibrationError, RevolutionCounter, check_fit, fit_ellipse, oriented, zero_for

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    pass


@dataclass(frozen=True)
class SensorCalibration:
    offset_x_ut: float
    offset_y_ut: float
    w_xx: float
    w_xy: float
    w_yx: float
    w_yy: float
    zero_rad: float | None
    residual_rms: float
    revolutions: float
    points: int
    applied: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def calibrate_sensor(
    rig: Rig,
    *,
    duration_s: float = 3.0,
    revolutions: float | None = None,
    magnet_sense: int = 1,
    zero_now: bool = False,
    rate_hz: float = 1000.0,
    write: bool = True,
    progress: Progress = _quiet,
) -> SensorCalibration:
    """Record the raw field over >= 1 revolution, fit, and write cal.* to the device.

    With `revolutions`, recording stops after that many turns (or at 10x the
    duration, whichever comes first); else after duration_s.
    """
    if magnet_sense not in (1, -1):
        raise UsageError("magnet_sense must be +1 or -1")
    bx: list[float] = []
    by: list[float] = []
    counter = RevolutionCounter()
    limit_s = duration_s if revolutions is None else max(duration_s, 1.0) * 10.0
    shown = -1.0
    with rig.stream(rate_hz, duration_s=limit_s) as frames:
        for frame in frames:
            if frame.faults & 0x1F:
                raise CalibrationError(
                    f"sensor fault 0x{frame.faults:x} while recording; check the sensor wiring "
                    "(`meeso status`)"
                )
            if frame.bx_ut == 0.0 and frame.by_ut == 0.0:
                continue  # no sample yet (right after boot): not a field reading
            bx.append(frame.bx_ut)
            by.append(frame.by_ut)
            turns = counter.add(frame.bx_ut, frame.by_ut)
            if turns - shown >= 0.1:
                shown = turns
                progress(f"recording: {turns:.1f} revolution(s), {len(bx)} samples")
            if revolutions is not None and turns >= revolutions:
                break
    fit = oriented(fit_ellipse(bx, by), magnet_sense)
    check_fit(fit, 1.0 if revolutions is None else min(1.0, revolutions))
    progress(f"fit: {fit.revolutions:.2f} revolution(s), RMS residual {fit.residual_rms:.4f}")
    zero = zero_for(fit, bx[-1], by[-1]) if zero_now else None
    if zero is not None:
        zero = math.remainder(zero, 2 * math.pi)
    (wxx, wxy), (wyx, wyy) = fit.w
    values: dict[str, float] = {
        "cal.offset_x_ut": fit.offset_x_ut,
        "cal.offset_y_ut": fit.offset_y_ut,
        "cal.w_xx": wxx,
        "cal.w_xy": wxy,
        "cal.w_yx": wyx,
        "cal.w_yy": wyy,
    }
    if zero is not None:
        values["cal.zero_rad"] = zero
    applied: dict[str, Any] = {}
    if write:
        for name, value in values.items():
            applied[name] = rig.set(name, value)
    return SensorCalibration(
        offset_x_ut=fit.offset_x_ut,
        offset_y_ut=fit.offset_y_ut,
        w_xx=wxx,
        w_xy=wxy,
        w_yx=wyx,
        w_yy=wyy,
        zero_rad=zero,
        residual_rms=fit.residual_rms,
        revolutions=fit.revolutions,
        points=fit.points,
        applied=applied,
    )


def _settled_code(rig: Rig, volts: float, timeout_s: float = 1.0) -> int:
    """The DAC code once the commanded volts reached the output stage (the
    tick adopts a change a little after the reply; a fault holds it at 0 V)."""
    deadline = time.monotonic() + timeout_s
    while True:
        st = rig.status()
        if abs(st.v_cmd_v - volts) < 0.01:
            return st.dac_code
        if time.monotonic() > deadline:
            raise CalibrationError(
                f"the output did not reach {volts:+.2f} V (it commands {st.v_cmd_v:+.4f} V, "
                f"faults 0x{st.faults:x}); check `meeso status`"
            )
        time.sleep(0.01)


@dataclass(frozen=True)
class OutputCalibrationResult:
    code_a: int
    volts_a: float
    code_b: int
    volts_b: float
    applied: dict[str, Value]

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def calibrate_output(
    rig: Rig,
    *,
    ask: Callable[[str], float] | None = None,
    measured: tuple[float, float] | None = None,
    points_v: tuple[float, float] = (-2.0, 2.0),
    progress: Progress = _quiet,
) -> OutputCalibrationResult:
    """Two-point DAC -> amplifier calibration. For each point: command `dc V`
    under the present calibration, note the DAC code, take the voltmeter reading
    (from `measured` or `ask`), then write out.cal_* in one `outcal` and leave the
    output OFF."""
    if measured is None and ask is None:
        raise UsageError("give the measured volts (--measured=V1,V2) or run interactively")
    codes: list[int] = []
    volts: list[float] = []
    try:
        for i, v in enumerate(points_v):
            rig.dc(v)
            code = _settled_code(rig, v)
            codes.append(code)
            if measured is not None:
                reading = measured[i]
            else:
                assert ask is not None
                reading = ask(f"output set to {v:+.2f} V nominal (DAC code {code}); measured volts")
            if not math.isfinite(reading) or abs(reading) > 20.0:
                raise UsageError(f"measured {reading} V is outside [-20, 20] V: check the meter")
            volts.append(float(reading))
            progress(f"point {i + 1}: code {code} -> {reading:+.4f} V")
    finally:
        rig.off()  # the calibration changes under a live output otherwise
    if codes[0] == codes[1]:
        raise CalibrationError("both points gave the same DAC code; the output stage is clamped")
    try:
        # One command for all four: the device never runs on a half-written
        # calibration (whose 0 V code could be volts on the real stage).
        applied = rig.output_calibration(codes[0], volts[0], codes[1], volts[1])
    except DeviceError as exc:
        if exc.code != contract.E_RANGE:
            raise
        raise CalibrationError(
            f"the device refused the output calibration: {exc}; check the meter readings "
            "(both points the same sign, or a slope outside 0.1-100 mV/code?)"
        ) from exc
    return OutputCalibrationResult(codes[0], volts[0], codes[1], volts[1], applied)


@dataclass(frozen=True)
class ZeroCalibration:
    zero_rad: float
    bx_ut: float
    by_ut: float
    samples: int
    applied: Any

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def calibrate_zero(
    rig: Rig,
    *,
    magnet_angle_deg: float = 0.0,
    duration_s: float = 0.3,
    write: bool = True,
) -> ZeroCalibration:
    """With the magnet held still at a known angle (its 0 mark by default), set
    cal.zero_rad so the device reads that angle. Uses the device's own cal.offset_*
    and cal.w_*, so run `calibrate sensor` first."""
    names = ("cal.offset_x_ut", "cal.offset_y_ut", "cal.w_xx", "cal.w_xy", "cal.w_yx", "cal.w_yy")
    cx, cy, wxx, wxy, wyx, wyy = (float(rig.get(n)) for n in names)
    bx: list[float] = []
    by: list[float] = []
    with rig.stream(200.0, duration_s=duration_s) as frames:
        for frame in frames:
            if frame.faults & 0x1F:
                raise CalibrationError(
                    f"sensor fault 0x{frame.faults:x}; check the sensor wiring (`meeso status`)"
                )
            if frame.bx_ut == 0.0 and frame.by_ut == 0.0:
                continue  # no sample yet
            bx.append(frame.bx_ut)
            by.append(frame.by_ut)
    if len(bx) < 5:
        raise CalibrationError("too few field samples; is the sensor streaming? (`meeso status`)")
    mx, my = sum(bx) / len(bx), sum(by) / len(by)
    spread = max(max(bx) - min(bx), max(by) - min(by))
    dx, dy = mx - cx, my - cy
    radius = math.hypot(wxx * dx + wxy * dy, wyx * dx + wyy * dy)
    # A calibrated field sits on the unit circle; a turning magnet smears it.
    if not 0.5 < radius < 1.5:
        raise CalibrationError(
            f"the field is {radius:.2f} of the calibrated radius: run `meeso calibrate sensor` "
            "first, with the magnet turning"
        )
    if spread * math.hypot(wxx, wyy) > 0.2:
        raise CalibrationError("the field moved while recording: hold the magnet still at its mark")
    whitened = math.atan2(wyx * dx + wyy * dy, wxx * dx + wxy * dy)
    zero = math.remainder(math.radians(magnet_angle_deg) - whitened, 2 * math.pi)
    applied = rig.set("cal.zero_rad", zero) if write else None
    return ZeroCalibration(zero, mx, my, len(bx), applied)
