"""The actuation magnet: a point dipole turning about the lateral (y) axis.

Frame: x along the trough (the robot travels to +x), y lateral, z up, origin on the trough
centreline under the magnet at the height of the feet's axes. The dipole starts along +x and
turns in the paper's drive sense (clockwise in the side view, x right / z up): at angle a the
unit moment is (cos a, 0, -sin a). `magnet_angle_rad` is that angle, unwrapped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .params import DEFAULT, ActuatorParams, NoiseParams

Array = npt.NDArray[np.float64]


class FrequencySchedule:
    """Piecewise-constant frequency [[t_s, f_hz], ...]; before the first entry, its frequency."""

    def __init__(self, schedule: Sequence[Sequence[float]] | float = 1.0) -> None:
        rows = [[0.0, float(schedule)]] if isinstance(schedule, int | float) else schedule
        pts = sorted((float(t), float(f)) for t, f in rows)
        if not pts:
            raise ValueError("frequency schedule is empty; give [[t_s, f_hz], ...]")
        self.t_s = np.array([p[0] for p in pts])
        self.f_hz = np.array([p[1] for p in pts])
        # angle turned (rad) at each breakpoint, measured from t = 0
        seg = np.diff(self.t_s) * self.f_hz[:-1] * 2 * np.pi
        acc = np.concatenate([[0.0], np.cumsum(seg)])
        self._angle_at_bp = acc - self._raw_angle_before(0.0, acc)

    def _raw_angle_before(self, t: float, acc: Array) -> float:
        i = max(int(np.searchsorted(self.t_s, t, side="right")) - 1, 0)
        return float(acc[i] + (t - self.t_s[i]) * self.f_hz[i] * 2 * np.pi)

    def angle_rad(self, t_s: npt.ArrayLike) -> Array:
        """Nominal angle turned since t = 0 (rad, unwrapped; negative before 0)."""
        t = np.asarray(t_s, dtype=float)
        i = np.clip(np.searchsorted(self.t_s, t, side="right") - 1, 0, len(self.t_s) - 1)
        return self._angle_at_bp[i] + (t - self.t_s[i]) * self.f_hz[i] * 2 * np.pi

    def frequency_hz(self, t_s: npt.ArrayLike) -> Array:
        t = np.asarray(t_s, dtype=float)
        i = np.clip(np.searchsorted(self.t_s, t, side="right") - 1, 0, len(self.t_s) - 1)
        return self.f_hz[i]


@dataclass(frozen=True)
class MagnetTrials:
    """Per-trial draws of the actuator's pose error (the paper's 2 mm / 2 deg noise)."""

    position_m: Array  # (n, 3) actuator centre
    phase_rad: Array  # (n,) angle offset added to the schedule
    tilt_rad: Array  # (n,) tilt of the rotation axis about z (dipole leaves the x-z plane)
    jitter_pos_m: float  # sd of per-step position jitter (0 = off)
    jitter_angle_rad: float


def draw_trials(
    n: int,
    rng: np.random.Generator,
    actuator: ActuatorParams = DEFAULT.actuator,
    noise: NoiseParams = DEFAULT.noise,
    *,
    robot_axis_z_m: float = 0.0,
) -> MagnetTrials:
    sd_p = noise.position_mm * 1e-3
    sd_a = np.deg2rad(noise.angle_deg)
    centre = np.array([actuator.x_m, 0.0, robot_axis_z_m + actuator.height_m])
    return MagnetTrials(
        position_m=centre + rng.normal(0.0, sd_p, (n, 3)) * (sd_p > 0),
        phase_rad=rng.normal(0.0, sd_a, n) * (sd_a > 0),
        tilt_rad=rng.normal(0.0, sd_a, n) * (sd_a > 0),
        jitter_pos_m=sd_p if noise.per_step_jitter else 0.0,
        jitter_angle_rad=float(sd_a) if noise.per_step_jitter else 0.0,
    )


def dipole_direction(angle_rad: npt.ArrayLike, tilt_rad: npt.ArrayLike = 0.0) -> Array:
    """Unit moment for magnet angle a (drive sense) and an axis tilt about z: shape (..., 3)."""
    a = np.asarray(angle_rad, dtype=float)
    tl = np.asarray(tilt_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    ct, st = np.cos(tl), np.sin(tl)
    # the in-plane direction (cos a, 0, -sin a), then rotated about z by the tilt
    return np.stack(np.broadcast_arrays(c * ct, c * st, -s), axis=-1)
