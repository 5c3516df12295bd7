"""The MLX90393 beside the actuation magnet: the true field it sees, in its own X/Y/Z frame.

Placement (default, docs/simulation.md): on the magnet's rotation axis (world y), `distance_m`
from the magnet's centre, shifted `x_offset_m` along world x so that the field is an ellipse,
not a circle (the calibration must do real work). The chip is mounted on the motor bracket
(so the magnet's pose noise does not move it) with chip X along world -x, chip Y along world
+z and chip Z along world +y. At points of the plane x-y (z = 0) the world-z field of a dipole
(cos a, 0, -sin a) is exactly proportional to +sin a, so chip Y minus its midpoint is ∝ +sin a.
That is what makes the firmware's DELAY law (delay.axis = y, k = 250) reproduce Eq. 11 with
phi = 3π/2 at 1 Hz, the paper's experiment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .magnet import dipole_direction
from .magnetics import dipole_field
from .params import DEFAULT, SensorParams

Array = npt.NDArray[np.float64]

# rows: chip X, Y, Z axes expressed in world coordinates
CHIP_AXES = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class SensorGeometry:
    params: SensorParams = DEFAULT.sensor
    magnet_moment_am2: float = DEFAULT.actuator.moment_am2

    @property
    def position_m(self) -> Array:
        """Chip position relative to the magnet centre (world frame)."""
        return np.array([self.params.x_offset_m, self.params.distance_m, 0.0])

    def field_ut(self, magnet_angle_rad: npt.ArrayLike) -> Array:
        """True field (µT) in the chip frame for magnet angles of any shape -> (..., 3)."""
        a = np.asarray(magnet_angle_rad, dtype=float)
        m = self.magnet_moment_am2 * dipole_direction(a)
        b_world = dipole_field(m, np.zeros(3), self.position_m)
        b_chip = np.einsum("ij,...j->...i", CHIP_AXES, b_world) * 1e6
        return b_chip + np.asarray(self.params.background_ut)


@dataclass(frozen=True)
class Calibration:
    """The firmware's cal.* parameters (docs/protocol.md)."""

    offset_x_ut: float
    offset_y_ut: float
    w_xx: float
    w_xy: float
    w_yx: float
    w_yy: float
    zero_rad: float

    def as_params(self) -> dict[str, float]:
        return {f"cal.{k}": float(v) for k, v in self.__dict__.items()}

    def angle_rad(self, bx_ut: npt.ArrayLike, by_ut: npt.ArrayLike) -> Array:
        """theta = zero + atan2(v_y, v_x), v = W (B - offset), wrapped to [0, 2π)."""
        dx = np.asarray(bx_ut) - self.offset_x_ut
        dy = np.asarray(by_ut) - self.offset_y_ut
        vx = self.w_xx * dx + self.w_xy * dy
        vy = self.w_yx * dx + self.w_yy * dy
        return np.mod(self.zero_rad + np.arctan2(vy, vx), 2 * np.pi)


def calibration_from_samples(bxy_ut: Array, magnet_angle_rad: Array) -> Calibration:
    """Moment fit over whole revolutions: mean = centre, cov = M Mᵀ / 2, W = (M Mᵀ)^(-1/2).

    The sense is fixed so that the whitened angle grows with the magnet angle; zero_rad makes
    the whitened angle read the magnet angle.
    """
    centre = bxy_ut.mean(axis=0)
    d = bxy_ut - centre
    cov = d.T @ d / len(d)
    evals, evecs = np.linalg.eigh(2.0 * cov)
    w = evecs @ np.diag(evals**-0.5) @ evecs.T
    v = d @ w.T
    turn = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    if (turn[-1] - turn[0]) * (magnet_angle_rad[-1] - magnet_angle_rad[0]) < 0:
        w[1] = -w[1]
        v = d @ w.T
    raw = np.arctan2(v[:, 1], v[:, 0])
    zero = float(np.angle(np.mean(np.exp(1j * (magnet_angle_rad - raw)))))
    return Calibration(
        offset_x_ut=float(centre[0]),
        offset_y_ut=float(centre[1]),
        w_xx=float(w[0, 0]),
        w_xy=float(w[0, 1]),
        w_yx=float(w[1, 0]),
        w_yy=float(w[1, 1]),
        zero_rad=zero,
    )


def default_calibration(geometry: SensorGeometry | None = None) -> Calibration:
    """cal.* for the default placement, from one noiseless revolution (720 samples)."""
    geo = geometry or SensorGeometry()
    angles = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    b = geo.field_ut(angles)
    return calibration_from_samples(b[:, :2], angles)
