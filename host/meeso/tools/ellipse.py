"""Least-squares ellipse fit of a rotating field, and the whitening map it gives.

The field at the sensor traces an ellipse as the magnet turns. Fitting the
general conic a x^2 + b xy + c y^2 + d x + e y + f = 0 (smallest singular
vector of the design matrix, on centred and scaled data for conditioning)
gives its centre (the offset) and a symmetric W with |W (B - offset)| = 1 on
the ellipse, so atan2 of the whitened field turns uniformly with the magnet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import MeesoError

MAX_RESIDUAL = 0.05  # RMS radial error of the whitened field: 5 % of the unit circle
MIN_POINTS = 50


class CalibrationError(MeesoError):
    pass


@dataclass(frozen=True)
class EllipseFit:
    offset_x_ut: float
    offset_y_ut: float
    w: tuple[tuple[float, float], tuple[float, float]]  # 1/uT
    residual_rms: float  # of |W (B - offset)| - 1
    revolutions: float  # turns seen in the data (unsigned)
    sense: int  # +1 if the whitened angle increased over the data, else -1
    points: int

    def whitened_angle_rad(self, bx_ut: float, by_ut: float) -> float:
        (wxx, wxy), (wyx, wyy) = self.w
        dx, dy = bx_ut - self.offset_x_ut, by_ut - self.offset_y_ut
        return math.atan2(wyx * dx + wyy * dy, wxx * dx + wxy * dy)


def _whiten(
    w: npt.NDArray[np.float64],
    c: npt.NDArray[np.float64],
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    out: npt.NDArray[np.float64] = w @ np.vstack([x - c[0], y - c[1]])
    return out


def fit_ellipse(bx_ut: npt.ArrayLike, by_ut: npt.ArrayLike, *, outlier: float = 0.25) -> EllipseFit:
    """Fit, then refit without the points whose whitened radius is off by more than
    `outlier` (glitches, a sample taken while the sensor re-initialised)."""
    x = np.asarray(bx_ut, dtype=np.float64)
    y = np.asarray(by_ut, dtype=np.float64)
    fit = _fit_once(x, y)
    (wxx, wxy), (wyx, wyy) = fit.w
    dx, dy = x - fit.offset_x_ut, y - fit.offset_y_ut
    radius = np.hypot(wxx * dx + wxy * dy, wyx * dx + wyy * dy)
    keep = np.abs(radius - 1.0) <= outlier
    if keep.all() or keep.sum() < MIN_POINTS:
        return fit
    return _fit_once(x[keep], y[keep])


def _fit_once(x: npt.NDArray[np.float64], y: npt.NDArray[np.float64]) -> EllipseFit:
    if x.shape != y.shape or x.ndim != 1 or x.size < MIN_POINTS:
        raise CalibrationError(
            f"need at least {MIN_POINTS} field samples for the fit, got {x.size}; "
            "stream longer (more revolutions)"
        )
    mx, my = float(x.mean()), float(y.mean())
    scale = float(np.hypot(x - mx, y - my).mean())
    if not math.isfinite(scale) or scale < 1e-6:
        raise CalibrationError(
            "the field did not change during the recording: is the magnet turning, "
            "and the sensor connected?"
        )
    xs, ys = (x - mx) / scale, (y - my) / scale
    design = np.column_stack([xs * xs, xs * ys, ys * ys, xs, ys, np.ones_like(xs)])
    _, _, vt = np.linalg.svd(design, full_matrices=False)
    a, b, c, d, e, f = vt[-1]
    if b * b - 4.0 * a * c >= 0.0:
        raise CalibrationError(
            "the field samples do not lie on an ellipse (too little of a turn, or the sensor "
            "saturated); record at least one full revolution"
        )
    centre_s = np.linalg.solve(np.array([[2 * a, b], [b, 2 * c]]), np.array([-d, -e]))
    value_at_centre = f + 0.5 * (d * centre_s[0] + e * centre_s[1])
    quad = np.array([[a, b / 2], [b / 2, c]]) / -value_at_centre
    evals, evecs = np.linalg.eigh(quad)
    if np.any(evals <= 0):
        raise CalibrationError("the fitted conic is not a real ellipse; record again")
    w_s = evecs @ np.diag(np.sqrt(evals)) @ evecs.T
    centre = np.array([mx, my]) + scale * centre_s
    w = w_s / scale
    v = _whiten(w, centre, x, y)
    radius = np.hypot(v[0], v[1])
    residual = float(np.sqrt(np.mean((radius - 1.0) ** 2)))
    phi = np.unwrap(np.arctan2(v[1], v[0]))
    turned = float(phi[-1] - phi[0])
    return EllipseFit(
        offset_x_ut=float(centre[0]),
        offset_y_ut=float(centre[1]),
        w=((float(w[0, 0]), float(w[0, 1])), (float(w[1, 0]), float(w[1, 1]))),
        residual_rms=residual,
        revolutions=abs(turned) / (2 * math.pi),
        sense=1 if turned >= 0 else -1,
        points=int(x.size),
    )


def oriented(fit: EllipseFit, magnet_sense: int = 1) -> EllipseFit:
    """Flip W's second row if needed so the whitened angle turns with the magnet
    (magnet_sense +1: the magnet turns in the positive, drive sense)."""
    if fit.sense == magnet_sense:
        return fit
    (wxx, wxy), (wyx, wyy) = fit.w
    return EllipseFit(
        fit.offset_x_ut,
        fit.offset_y_ut,
        ((wxx, wxy), (-wyx, -wyy)),
        fit.residual_rms,
        fit.revolutions,
        magnet_sense,
        fit.points,
    )


def check_fit(fit: EllipseFit, min_revolutions: float = 1.0) -> None:
    if fit.revolutions < min_revolutions * 0.95:
        raise CalibrationError(
            f"only {fit.revolutions:.2f} revolution(s) recorded, need {min_revolutions:g}; "
            "record longer (--duration) or check that the magnet turns"
        )
    if fit.residual_rms > MAX_RESIDUAL:
        raise CalibrationError(
            f"bad ellipse fit: RMS residual {fit.residual_rms:.3f} of the radius (limit "
            f"{MAX_RESIDUAL}); keep metal and other magnets away and record again"
        )
    for row in fit.w:
        for value in row:
            if abs(value) > 1.0:
                raise CalibrationError(
                    f"whitening entry {value:.3g} 1/uT is outside the firmware's [-1, 1]: the "
                    "field is under ~1 uT, far too weak; move the sensor closer to the magnet"
                )


def zero_for(fit: EllipseFit, bx_ut: float, by_ut: float) -> float:
    """cal.zero_rad that makes the field (bx, by) read as angle 0."""
    return -fit.whitened_angle_rad(bx_ut, by_ut)


class RevolutionCounter:
    """Rough live count of turns (for progress), before any fit exists: angle of
    the field about the running box centre, normalised by the running half-widths."""

    def __init__(self) -> None:
        self.turned_rad = 0.0
        self._prev: float | None = None
        self._lo = [math.inf, math.inf]
        self._hi = [-math.inf, -math.inf]

    def add(self, bx: float, by: float) -> float:
        for i, v in enumerate((bx, by)):
            self._lo[i] = min(self._lo[i], v)
            self._hi[i] = max(self._hi[i], v)
        hx = (self._hi[0] - self._lo[0]) / 2 or 1.0
        hy = (self._hi[1] - self._lo[1]) / 2 or 1.0
        ang = math.atan2(
            (by - (self._hi[1] + self._lo[1]) / 2) / hy, (bx - (self._hi[0] + self._lo[0]) / 2) / hx
        )
        if self._prev is not None:
            d = (ang - self._prev + math.pi) % (2 * math.pi) - math.pi
            self.turned_rad += d
        self._prev = ang
        return self.revolutions

    @property
    def revolutions(self) -> float:
        return abs(self.turned_rad) / (2 * math.pi)
