"""`meeso selftest`: step the output over +-3 V and check the read-back against the
output calibration (docs/firmware.md, "Output self-test").

For each level the host commands `dc V`, lets the chain settle, reads the averaged
read-back (`loopback`, blocks of 64 ticks that start after the settling) and the DAC
code. The output calibration (out.cal_*) says what volts that code should put on
the IPMC; a straight-line fit of the measured against those volts gives the gain
(1 = the calibration is right), the offset, and the linearity (the largest
residual from the fit). The output is OFF when the test ends, also on an error or
Ctrl-C. Stepping to +-3 V moves the robot: run it with the IPMC disconnected or a
dummy load.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from .. import contract
from ..device.rig import Rig
from ..errors import MeesoError, UnknownNameError
from .csvlog import OutputCalibration

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    pass


class SelftestError(MeesoError):
    """The self-test could not measure (no read-back, a fault held the output at 0 V)."""


@dataclass(frozen=True)
class SelftestLimits:
    """Pass limits. Their reasoning (docs/firmware.md, "Output self-test"): a gain 10 %
    off puts 3.3 V on the IPMC at a commanded 3 V and must fail; the read-back itself,
    built with 0.1 % resistors, is good to about +-0.2 % in gain and +-14 mV in zero,
    plus the 3.3 V rail's error in gain; the ADC's noise averages to about 1 mV."""

    gain_tol: float = 0.03  # |gain - 1|
    offset_v: float = 0.05  # |offset|, volts at the IPMC
    linearity_v: float = 0.03  # largest residual from the straight-line fit


@dataclass(frozen=True)
class SelftestPoint:
    commanded_v: float
    dac_code: int
    expected_v: float  # what the output calibration says the code puts on the IPMC
    measured_v: float  # the read-back, averaged
    residual_v: float  # measured - (gain * expected + offset)


@dataclass(frozen=True)
class SelftestResult:
    points: tuple[SelftestPoint, ...]
    gain: float
    offset_v: float
    linearity_v: float
    limits: SelftestLimits = field(default_factory=SelftestLimits)

    @property
    def failures(self) -> list[str]:
        out: list[str] = []
        lim = self.limits
        if not abs(self.gain - 1.0) <= lim.gain_tol:
            out.append(f"gain {self.gain:.4f} is outside 1 +- {lim.gain_tol:g}")
        if not abs(self.offset_v) <= lim.offset_v:
            out.append(f"offset {self.offset_v:+.4f} V is outside +-{lim.offset_v:g} V")
        if not self.linearity_v <= lim.linearity_v:
            out.append(f"linearity {self.linearity_v:.4f} V is above {lim.linearity_v:g} V")
        return out

    @property
    def passed(self) -> bool:
        return not self.failures

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["passed"] = self.passed
        d["failures"] = self.failures
        return d


def levels_v(steps: int, span_v: float) -> list[float]:
    """`steps` levels evenly from -span_v to +span_v."""
    if steps < 3:
        raise ValueError("the self-test needs at least 3 levels to judge linearity")
    if not 0.0 < span_v <= contract.HARD_LIMIT_V:
        raise ValueError(f"span {span_v} V must be in (0, {contract.HARD_LIMIT_V}] V")
    return [-span_v + 2.0 * span_v * i / (steps - 1) for i in range(steps)]


def fit_line(x: list[float], y: list[float]) -> tuple[float, float]:
    """Least-squares y = gain * x + offset."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    if sxx == 0.0:
        raise SelftestError("every level gave the same DAC code: the output stage is clamped")
    gain = sum((a - mx) * (b - my) for a, b in zip(x, y, strict=True)) / sxx
    return gain, my - gain * mx


def _calibration(rig: Rig) -> OutputCalibration:
    """The board's output calibration now (each value read, so a missing one is an error)."""
    return OutputCalibration(
        code_a=int(rig.get("out.cal_code_a")),
        volts_a=float(rig.get("out.cal_volts_a")),
        code_b=int(rig.get("out.cal_code_b")),
        volts_b=float(rig.get("out.cal_volts_b")),
    )


def read_loopback(rig: Rig, *, after_tick: int, blocks: int = 2, timeout_s: float = 3.0) -> float:
    """The mean of `blocks` read-back blocks whose first reading is after `after_tick`."""
    deadline = time.monotonic() + timeout_s
    got: list[float] = []
    last_end: int | None = None
    while len(got) < blocks:
        try:
            r = rig.request("loopback")
        except UnknownNameError as exc:
            raise SelftestError(
                "this firmware has no `loopback` command (no output read-back): flash a "
                "firmware that has it (docs/firmware.md, output self-test)"
            ) from exc
        n = r.get_int("n")
        if n > 0:
            end = r.get_int("tick")
            if end - n + 1 > after_tick and end != last_end:
                got.append(r.get_float("volts"))
                last_end = end
                continue
        if time.monotonic() > deadline:
            raise SelftestError(
                "no fresh read-back block within "
                f"{timeout_s:g} s (n={n}): is the board's read-back running?"
            )
        time.sleep(0.01)
    return sum(got) / len(got)


def selftest(
    rig: Rig,
    *,
    steps: int = 13,
    span_v: float = 3.0,
    blocks: int = 2,
    settle_ticks: int = 20,
    limits: SelftestLimits | None = None,
    progress: Progress = _quiet,
) -> SelftestResult:
    """Step `dc` over `steps` levels in [-span_v, span_v] and fit the read-back against
    the output calibration. Leaves the output OFF. Drives up to 3 V: the IPMC must be
    disconnected or replaced by a dummy load."""
    levels = levels_v(steps, span_v)
    cal = _calibration(rig)
    points: list[tuple[float, int, float, float]] = []
    try:
        for i, v in enumerate(levels):
            rig.dc(v)
            start = rig.ping()
            measured = read_loopback(rig, after_tick=start + settle_ticks, blocks=blocks)
            st = rig.status()
            if st.faults & contract.SENSOR_FAULT_MASK:
                raise SelftestError(
                    f"sensor fault 0x{st.faults:x}: the firmware holds 0 V while a sensor "
                    "fault is active; connect the sensor (`meeso status`) and run it again"
                )
            if st.mode != "dc":
                raise SelftestError(f"the device left DC (mode {st.mode}): host timeout?")
            points.append((v, st.dac_code, cal.volts(st.dac_code), measured))
            progress(f"level {i + 1}/{steps}: dc {v:+.2f} V -> read back {measured:+.4f} V")
    finally:
        rig.off()
    expected = [p[2] for p in points]
    measured_v = [p[3] for p in points]
    gain, offset = fit_line(expected, measured_v)
    pts = tuple(SelftestPoint(v, code, e, m, m - (gain * e + offset)) for v, code, e, m in points)
    linearity = max(abs(p.residual_v) for p in pts)
    if not all(math.isfinite(x) for x in (gain, offset, linearity)):
        raise SelftestError("the read-back gave non-finite volts")
    return SelftestResult(pts, gain, offset, linearity, limits or SelftestLimits())
